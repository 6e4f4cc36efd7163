// Mesh walls in the engine against the analytic walls they stand for: a sphere that bounces, slides and rolls on a
// triangulated floor (over face centres, edges and vertices and across many triangle boundaries, with its tangential
// history carried), rests in a concave corner of a box, and rides a moving and turning floor moves as it does on
// the planes, with the same wall loads; a checkpoint of a run with a mesh goes on bit for bit; a scene places an STL
// file by scale, rotation and offset and refuses bad meshes naming the file and key; VTK shows the mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "pavedem/core/binary.hpp"
#include "pavedem/geometry/shapes.hpp"
#include "pavedem/io/scene.hpp"
#include "pavedem/output/output.hpp"
#include "util.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

constexpr double kR = 5e-3, kDt = 1e-5;

Wall mesh_wall(TriangleMesh m, const Vec3& point, int material = 1) {
  Wall w;
  w.shape = WallShape::Mesh;
  w.mesh = std::make_shared<const MeshWallShape>(std::move(m));
  w.point0 = w.point = point;
  w.material = material;
  return w;
}

/// A stone sphere among `walls` (of steel), Hertz-Mindlin (e 0.5, friction 0.4) everywhere, started at x with
/// velocity v and spin w.
World sphere_world(std::vector<Wall> walls, const Vec3& x, const Vec3& v, const Vec3& w, const Vec3& g) {
  World world;
  add_material(world, "stone", 2650, 1e8, 0.25);
  add_material(world, "steel", 7850, 2e11, 0.3);
  hertz_everywhere(world, 0.5, 0.4);
  world.settings.gravity = g;
  world.walls = std::move(walls);
  world.particles.add_sphere(x, kR, 2650, 0);
  world.particles.v[0] = v;
  world.particles.omega[0] = w;
  world.initialize(kDt);
  return world;
}

struct Gap {
  double x = 0.0, v = 0.0, omega = 0.0, force = 0.0;  // largest differences along the run
  int contact_steps = 0;                              // steps with the sphere touching
};

/// Runs both worlds `steps` steps and returns the largest differences of position, velocity, spin and the summed
/// wall force (the walls of `b` summed like those of `a`).
Gap compare(World& a, World& b, int steps) {
  Gap g;
  for (int s = 0; s < steps; ++s) {
    a.step();
    b.step();
    g.x = std::max(g.x, (a.particles.x[0] - b.particles.x[0]).norm());
    g.v = std::max(g.v, (a.particles.v[0] - b.particles.v[0]).norm());
    g.omega = std::max(g.omega, (a.particles.omega[0] - b.particles.omega[0]).norm());
    Vec3 fa = Vec3::Zero(), fb = Vec3::Zero();
    for (const Wall& w : a.walls) fa += w.force;
    for (const Wall& w : b.walls) fb += w.force;
    g.force = std::max(g.force, (fa - fb).norm());
    g.contact_steps += fa.norm() > 0.0;
  }
  return g;
}

const Vec3 kGravity(0, 0, -9.81);

}  // namespace

TEST(MeshWall, ASphereBouncesSlidesAndRollsOnATriangulatedFloorAsOnThePlane) {
  // A 0.1 m floor of 10 x 10 cells (1 cm, two triangles each) at z = 0. Drops that land on a face, on an edge and
  // on a vertex, spinning and moving sideways, then slide and roll across edges for 0.1 s.
  const double cell = 0.01;
  struct Case {
    const char* where;
    Vec3 at;
  };
  const Case cases[] = {{"face", Vec3(0.3 * cell, 0.6 * cell, 0)},
                        {"edge", Vec3(0.4 * cell, 0.0, 0)},
                        {"diagonal edge", Vec3(0.5 * cell, 0.5 * cell, 0)},
                        {"vertex", Vec3(0.0, 0.0, 0)}};
  for (const Case& c : cases) {
    const Vec3 x0 = c.at + Vec3(0, 0, kR + 1e-3);
    const Vec3 v0(0.15, -0.08, -0.3), w0(4.0, -3.0, 2.0);
    World plane_world = sphere_world({plane(Vec3::Zero(), Vec3::UnitZ(), 1)}, x0, v0, w0, kGravity);
    World mesh = sphere_world({mesh_wall(rectangle_mesh(0.1, 0.1, 10, 10), Vec3::Zero())}, x0, v0, w0, kGravity);
    const Gap g = compare(plane_world, mesh, 10000);
    std::printf("%s: |dx| %.3g m, |dv| %.3g m/s, |dw| %.3g rad/s, |dF| %.3g N over %d contact steps\n", c.where, g.x,
                g.v, g.omega, g.force, g.contact_steps);
    EXPECT_GT(g.contact_steps, 3000) << c.where;         // it bounced, then rolled on the floor
    EXPECT_LT(mesh.walls[0].force.z(), 0.0) << c.where;  // pressed down by the sphere
    EXPECT_LT(g.x, 1e-12) << c.where;
    EXPECT_LT(g.v, 1e-9) << c.where;
    EXPECT_LT(g.omega, 1e-6) << c.where;
    EXPECT_LT(g.force, 1e-6) << c.where;
    // The sphere crossed triangle boundaries while touching: more than a cell in x.
    EXPECT_GT(std::abs(mesh.particles.x[0].x() - x0.x()), cell) << c.where;
  }
}

TEST(MeshWall, ASphereRollingAcrossTrianglesKeepsItsTangentialSpring) {
  // A sphere on the floor under a tilted gravity (tilt 0.23, below the friction 0.4) rolls without slipping, held by
  // the static force of its tangential spring; its contact crosses about 40 cells of 2 mm (two triangles each) in
  // 0.3 s. A spring lost at a triangle boundary would have to build up again, and the sphere would fall behind the
  // plane's (by 3e-5 m with the history cleared every step).
  const Vec3 x0(0.0, 0.0, kR - 1e-7), g(2.0, 1.0, -9.81);
  World plane_world = sphere_world({plane(Vec3::Zero(), Vec3::UnitZ(), 1)}, x0, Vec3(0.05, 0.02, 0), Vec3::Zero(), g);
  World mesh = sphere_world({mesh_wall(rectangle_mesh(0.2, 0.2, 100, 100), Vec3::Zero())}, x0, Vec3(0.05, 0.02, 0),
                            Vec3::Zero(), g);
  const Gap gap = compare(plane_world, mesh, 30000);
  std::printf("sliding: |dx| %.3g m, |dv| %.3g, |dw| %.3g, moved %.4g m\n", gap.x, gap.v, gap.omega,
              (mesh.particles.x[0] - x0).norm());
  EXPECT_GT((mesh.particles.x[0] - x0).norm(), 0.004) << "it crossed cells";
  EXPECT_LT(gap.x, 1e-12);
  EXPECT_LT(gap.v, 1e-9);
  EXPECT_LT(gap.omega, 1e-6);
}

TEST(MeshWall, ASphereInAConcaveCornerOfABoxRestsAsAmongThreePlanes) {
  // Inside a closed box of 12 triangles, gravity towards one corner: three contacts, one per face, as the three
  // planes give; the box's edges and corner add none.
  const double h = 0.05;
  const Vec3 g(-3.0, -4.0, -9.81);
  const Vec3 x0(-h + kR + 1e-3, -h + kR + 2e-3, -h + kR + 3e-3), v0(0.1, 0.0, 0.0), w0(0.0, 5.0, 0.0);
  World planes = sphere_world({plane(Vec3(-h, 0, 0), Vec3::UnitX(), 1), plane(Vec3(0, -h, 0), Vec3::UnitY(), 1),
                               plane(Vec3(0, 0, -h), Vec3::UnitZ(), 1)},
                              x0, v0, w0, g);
  World box = sphere_world({mesh_wall(box_mesh(2 * h, 2 * h, 2 * h), Vec3::Zero())}, x0, v0, w0, g);
  const Gap gap = compare(planes, box, 20000);
  std::printf("corner: |dx| %.3g m, |dv| %.3g, |dw| %.3g, |dF| %.3g\n", gap.x, gap.v, gap.omega, gap.force);
  EXPECT_LT(gap.x, 1e-12);
  EXPECT_LT(gap.v, 1e-9);
  EXPECT_LT(gap.force, 1e-6);
  ASSERT_EQ(box.wall_contacts().size(), 1u);
  EXPECT_NEAR(box.walls[0].force.dot(g.normalized()), box.particles.mass[0] * g.norm(), 1e-3 * 0.0015)
      << "at rest the box carries the weight";
}

TEST(MeshWall, AMovingAndTurningFloorCarriesASphereAsThePlaneDoes) {
  // The floor vibrates vertically (0.3 mm at 20 Hz, 0.48 g: the sphere stays on it) and turns about the z axis at 3
  // rad/s; a sphere off the axis is carried round by friction. The mesh moves with the wall's pose (the analytic
  // plane's motion, the same components).
  auto moving = [](Wall w) {
    MotionComponent spin;
    spin.kind = MotionComponent::Kind::Rotation;
    spin.axis = Vec3::UnitZ();
    spin.pivot = Vec3::Zero();
    spin.angular_velocity = 3.0;
    MotionComponent shake;
    shake.kind = MotionComponent::Kind::Vibration;
    shake.amplitude = 3e-4;
    shake.frequency = 20.0;
    shake.direction = Vec3::UnitZ();
    w.motion.components = {shake, spin};
    return w;
  };
  const Vec3 x0(0.02, 0.01, kR + 5e-4);
  World plane_world =
      sphere_world({moving(plane(Vec3::Zero(), Vec3::UnitZ(), 1))}, x0, Vec3::Zero(), Vec3::Zero(), kGravity);
  World mesh = sphere_world({moving(mesh_wall(rectangle_mesh(0.1, 0.1, 10, 10), Vec3::Zero()))}, x0, Vec3::Zero(),
                            Vec3::Zero(), kGravity);
  const Gap g = compare(plane_world, mesh, 20000);
  std::printf("moving floor: |dx| %.3g m, |dv| %.3g, |dw| %.3g, |dF| %.3g; turned %.3g rad\n", g.x, g.v, g.omega,
              g.force, std::atan2(mesh.particles.x[0].y(), mesh.particles.x[0].x()) - std::atan2(0.01, 0.02));
  EXPECT_GT(g.contact_steps, 10000);
  EXPECT_LT(g.x, 1e-11);
  EXPECT_LT(g.v, 1e-8);
  EXPECT_LT(g.force, 1e-5);
  // The sphere went round with the floor (friction drags it): a visible angle about the axis.
  EXPECT_GT(std::abs(std::atan2(mesh.particles.x[0].y(), mesh.particles.x[0].x()) - std::atan2(0.01, 0.02)), 0.05);
}

TEST(MeshWall, ACheckpointOfARunWithAMeshGoesOnBitForBit) {
  const Vec3 x0(0.004, 0.0, kR + 1e-3), v0(0.2, 0.1, -0.2), w0(1, 2, 3);
  auto make = [&] {
    return sphere_world({mesh_wall(rectangle_mesh(0.1, 0.1, 10, 10), Vec3::Zero())}, x0, v0, w0, kGravity);
  };
  World straight = make(), first = make();
  for (int s = 0; s < 3000; ++s) straight.step(), first.step();
  BinaryWriter out;
  first.save_state(out);
  World second = make();
  BinaryReader in(out.data().data(), out.data().size());
  second.restore_state(in);
  for (int s = 0; s < 3000; ++s) straight.step(), second.step();
  EXPECT_EQ(std::memcmp(&straight.particles.x[0], &second.particles.x[0], sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(&straight.particles.omega[0], &second.particles.omega[0], sizeof(Vec3)), 0);
}

TEST(MeshWall, ASceneReadsAnStlPlacedByScaleRotationAndOffsetAndDrawsItInVtk) {
  const auto dir = fresh_test_folder("mesh_wall");
  // A 100 x 50 mm plate, in mm, turned 90 deg about z and lowered by 1 mm.
  write_file(dir, "plate.stl", binary_stl(rectangle_mesh(100.0, 50.0, 4, 2)));
  const std::string scene = write_file(dir, "scene.toml", R"([simulation]
dt = 1e-5
duration = 0.002
[[material]]
name = "stone"
density = 2650
youngs_modulus = 1e8
poisson_ratio = 0.25
[[interaction]]
materials = ["stone", "stone"]
model = "hertz_mindlin"
restitution = 0.5
friction = 0.4
[[sphere]]
material = "stone"
position = [0.0, 0.02, 0.004]
radius = 0.005
[[wall]]
name = "plate"
kind = "mesh"
path = "plate.stl"
material = "stone"
scale = 0.001
rotation = [0, 0, 90]
offset = [0, 0, -0.001]
)");
  io::Scene s = io::load_scene(scene);
  ASSERT_EQ(s.world.walls.size(), 1u);
  const Wall& w = s.world.walls[0];
  ASSERT_EQ(w.shape, WallShape::Mesh);
  EXPECT_EQ(w.mesh->mesh.triangles.size(), 16u);
  // Turned: the 100 mm side lies along y now; the reference point is the box's centre.
  EXPECT_NEAR(w.mesh->hi.y() - w.mesh->lo.y(), 0.1, 1e-9);
  EXPECT_NEAR(w.mesh->hi.x() - w.mesh->lo.x(), 0.05, 1e-9);
  EXPECT_NEAR(w.point0.z(), -0.001, 1e-12);
  double overlap;
  Vec3 n;
  ASSERT_TRUE(w.probe(Vec3(0.0, 0.02, 0.004), 0.005, 0.0, overlap, n));
  EXPECT_NEAR(overlap, 0.0, 1e-9);  // the sphere touches the lowered plate
  EXPECT_NEAR(n.z(), -1.0, 1e-12);
  output::write_walls_vtp((dir / "walls.vtp").string(), s.world, 0.1);
  std::ifstream in(dir / "walls.vtp");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("NumberOfPoints=\"15\""), std::string::npos) << "the plate's 15 vertices";
  EXPECT_NE(text.str().find("NumberOfPolys=\"16\""), std::string::npos) << "and its 16 triangles";
}

TEST(MeshWall, BadMeshesAreRefusedNamingTheFileAndKey) {
  const auto dir = fresh_test_folder("mesh_wall_bad");
  TriangleMesh inverted = rectangle_mesh(1.0, 1.0, 1, 1);
  std::swap(inverted.triangles[1][0], inverted.triangles[1][1]);
  inverted.build_topology();
  write_file(dir, "inverted.stl", binary_stl(inverted));
  write_file(dir, "flat.stl",
             "solid flat\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 2 0 0\n"
             "  endloop\n endfacet\nendsolid flat\n");
  auto error_of = [&](const std::string& wall) {
    const std::string scene = write_file(
        dir, "scene.toml",
        "[simulation]\nduration = 0.01\n[[material]]\nname = \"steel\"\ndensity = 7850\nyoungs_modulus = 2e11\n"
        "poisson_ratio = 0.3\n[[wall]]\nkind = \"mesh\"\nmaterial = \"steel\"\n" +
            wall);
    try {
      io::load_scene(scene);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    ADD_FAILURE() << "loaded " << wall;
    return std::string();
  };
  const std::string missing = error_of("path = \"nowhere.stl\"\n");
  EXPECT_NE(missing.find("scene.toml:11: key 'wall[0].path': "), std::string::npos) << missing;
  EXPECT_NE(missing.find("nowhere.stl: cannot open the STL file"), std::string::npos) << missing;
  const std::string inv = error_of("path = \"inverted.stl\"\n");
  EXPECT_NE(inv.find("inverted.stl: triangles 0 and 1 share an edge but face opposite ways"), std::string::npos) << inv;
  const std::string flat = error_of("path = \"flat.stl\"\n");
  EXPECT_NE(flat.find("has no area"), std::string::npos) << flat;
  const std::string none = error_of("scale = 2\n");
  EXPECT_NE(none.find("key 'wall[0].path': missing; expected the STL file"), std::string::npos) << none;
}
