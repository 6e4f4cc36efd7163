// Triangle meshes: STL reading (binary and ASCII, errors with file and line), placement, closest points against a
// brute-force search, a sphere's contacts, one per convex patch (flat surfaces over shared edges and vertices, a
// box's faces, edges and corners, a concave corner), and the built-in shapes (box, auger) against their closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "pavedem/core/rng.hpp"
#include "pavedem/geometry/mesh.hpp"
#include "pavedem/geometry/shapes.hpp"

namespace {

using namespace pavedem;

std::string expect_error(const std::string& bytes) {
  try {
    parse_stl(bytes, "tool.stl");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

/// The square [0, a] x [0, a] at z = 0 cut into n x n cells of two triangles each, normals +z.
TriangleMesh square_grid(double a, int n) {
  TriangleMesh m = rectangle_mesh(a, a, n, n);
  m.transform(1.0, Vec3::Zero(), Vec3(0.5 * a, 0.5 * a, 0.0));
  return m;
}

/// The cube [0, 1]^3, two triangles a face, normals outwards: the built-in box moved to the first octant.
TriangleMesh unit_cube() {
  TriangleMesh m = box_mesh(1.0, 1.0, 1.0);
  m.transform(1.0, Vec3::Zero(), Vec3(0.5, 0.5, 0.5));
  return m;
}

std::vector<int> all(const TriangleMesh& m) {
  std::vector<int> t(m.triangles.size());
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = static_cast<int>(k);
  return t;
}

const char* kSquareAscii =
    "solid square\n"
    "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n      vertex 1 1 0\n"
    "    endloop\n  endfacet\n"
    "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 1 0\n      vertex 0 1 0\n"
    "    endloop\n  endfacet\n"
    "endsolid square\n";

TEST(Mesh, AsciiAndBinaryStlGiveTheSameMeshWithSharedVerticesMerged) {
  const TriangleMesh a = parse_stl(kSquareAscii, "square.stl");
  ASSERT_EQ(a.triangles.size(), 2u);
  EXPECT_EQ(a.vertices.size(), 4u);  // the diagonal's two points are stored once
  EXPECT_EQ(a.edges.size(), 5u);
  int shared = 0;
  for (const auto& e : a.edges) shared += e.faces.size() == 2;
  EXPECT_EQ(shared, 1);
  for (const Vec3& n : a.normals) EXPECT_NEAR((n - Vec3::UnitZ()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(a.surface_area(), 1.0, 1e-15);
  ASSERT_EQ(a.vertex_faces[0].size(), 2u);
  // The binary form of the same mesh (a header that begins with "solid", as some exporters write) reads back alike.
  const std::string bin = binary_stl(a, "solid but binary");
  EXPECT_EQ(bin.size(), 84u + 50u * 2u);
  const TriangleMesh b = parse_stl(bin, "square_bin.stl");
  ASSERT_EQ(b.vertices.size(), a.vertices.size());
  for (std::size_t k = 0; k < a.vertices.size(); ++k) EXPECT_EQ(b.vertices[k], a.vertices[k]);
  EXPECT_EQ(b.triangles, a.triangles);
}

TEST(Mesh, BadStlFilesAreRefusedWithFileLineAndReason) {
  std::string text = kSquareAscii;
  text.replace(text.find("vertex 1 0 0"), 12, "vertex 1 0");
  EXPECT_EQ(expect_error(text), "tool.stl:5: expected 'vertex x y z'");
  text = kSquareAscii;
  text.replace(text.find("endsolid square\n"), 16, "");
  EXPECT_EQ(expect_error(text), "tool.stl:15: the file ends before 'endsolid'");
  EXPECT_EQ(expect_error("solid empty\nendsolid empty\n"), "tool.stl: the STL file holds no triangle");
  text = kSquareAscii;
  text.replace(text.find("vertex 1 1 0"), 12, "vertex 2 0 0");  // on the line through the first two
  EXPECT_EQ(expect_error(text), "tool.stl: triangle 0 has no area (its vertices are on one line)");
  EXPECT_EQ(expect_error("hello"), "tool.stl: not an STL file (5 bytes)");
  EXPECT_NE(expect_error(std::string(90, 'x')).find("neither an ASCII STL"), std::string::npos);
  text = kSquareAscii;
  text.replace(text.find("outer loop"), 10, "inner loop");
  EXPECT_EQ(expect_error(text), "tool.stl:3: expected 'outer loop'");
  try {
    read_stl("/nonexistent/tool.stl");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/tool.stl: cannot open the STL file");
  }
}

TEST(Mesh, TransformScalesThenRotatesAboutXThenYThenZThenMoves) {
  TriangleMesh m = parse_stl(kSquareAscii, "square.stl");
  m.transform(2.0, Vec3(90.0, 0.0, 90.0), Vec3(1.0, 2.0, 3.0));
  // (1, 0, 0) x 2 -> about x: (2, 0, 0) -> about z: (0, 2, 0) -> + offset. (0, 1, 0) x 2 -> (0, 0, 2) -> (0, 0, 2).
  EXPECT_NEAR((m.vertices[1] - Vec3(1.0, 4.0, 3.0)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((m.vertices[3] - Vec3(1.0, 2.0, 5.0)).norm(), 0.0, 1e-14);
  EXPECT_NEAR(m.surface_area(), 4.0, 1e-14);
  // The normal +z: about x by 90 -> -y; about z by 90 -> +x.
  EXPECT_NEAR((m.normals[0] - Vec3::UnitX()).norm(), 0.0, 1e-14);
}

TEST(Mesh, ClosestPointOfATriangleAgreesWithABruteForceSearch) {
  // Random triangles and points; the brute force: the nearest of a fine barycentric grid of the triangle (spacing
  // h = 1/400 of its edges), which lies at most h x the longest edge farther than the true closest point.
  Rng rng(7);
  auto u = [&] { return 2.0 * rng.uniform() - 1.0; };
  int faces = 0, edges = 0, vertices = 0;
  for (int trial = 0; trial < 200; ++trial) {
    TriangleMesh m;
    for (int k = 0; k < 3; ++k) m.vertices.emplace_back(u(), u(), u());
    m.triangles.push_back({0, 1, 2});
    m.build_topology();
    const Vec3 x(1.5 * u(), 1.5 * u(), 1.5 * u());
    const ClosestPoint c = closest_point(m, 0, x);
    const Vec3 &a = m.vertices[0], &b = m.vertices[1], &d = m.vertices[2];
    const int n = 400;
    double best = INFINITY;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) best = std::min(best, (a + (b - a) * i / n + (d - a) * j / n - x).norm());
    const double longest = std::max({(b - a).norm(), (d - a).norm(), (d - b).norm()});
    EXPECT_LE(c.distance, best + 1e-12) << trial;
    EXPECT_GE(c.distance, best - longest / n) << trial;
    EXPECT_NEAR((c.point - x).norm(), c.distance, 1e-12);
    // The feature: the face when x projects inside; an edge or vertex the point lies on otherwise.
    const Vec3 nrm = m.normals[0];
    const Vec3 p = x - nrm * nrm.dot(x - a);
    auto side = [&](const Vec3& s, const Vec3& e) { return (e - s).cross(p - s).dot(nrm); };
    const bool inside = side(a, b) > 0 && side(b, d) > 0 && side(d, a) > 0;
    EXPECT_EQ(c.feature == MeshFeature::Face, inside) << trial;
    if (c.feature == MeshFeature::Vertex) {
      EXPECT_EQ(c.point, m.vertices[c.index]);
    } else if (c.feature == MeshFeature::Edge) {
      const auto& e = m.edges[c.index];
      const Vec3 s = m.vertices[e.v0], t = m.vertices[e.v1];
      EXPECT_NEAR((t - s).cross(c.point - s).norm(), 0.0, 1e-12) << "on its edge's line";
    }
    faces += c.feature == MeshFeature::Face;
    edges += c.feature == MeshFeature::Edge;
    vertices += c.feature == MeshFeature::Vertex;
  }
  EXPECT_GT(faces, 10);
  EXPECT_GT(edges, 10);
  EXPECT_GT(vertices, 10);
}

TEST(Mesh, ASphereOnAFlatMeshHasOneContactWhereverItLies) {
  // A 4 x 4 grid of 32 triangles, whose shared edges and vertices (six triangles meet at some) lie everywhere under
  // the sphere: one contact, as on an analytic plane: the normal straight down, the overlap r - z.
  const TriangleMesh m = square_grid(1.0, 4);
  const double r = 0.1;
  std::vector<Vec3> at = {{0.25, 0.25, 0.09},
                          {0.25, 0.3, 0.09},
                          {0.3, 0.3, 0.09},  // a vertex, an edge, a diagonal
                          {0.5, 0.5, 0.05},
                          {0.375, 0.4, 0.1}};
  Rng rng(3);
  for (int k = 0; k < 300; ++k) {  // anywhere, or snapped onto a grid line (an edge), or onto both (a vertex)
    Vec3 x(0.15 + 0.7 * rng.uniform(), 0.15 + 0.7 * rng.uniform(), 0.02 + 0.07 * rng.uniform());
    if (k % 3 >= 1) x.x() = 0.25 * std::round(x.x() / 0.25);
    if (k % 3 == 2 && k % 2) x.y() = 0.25 * std::round(x.y() / 0.25);
    at.push_back(x);
  }
  for (std::size_t k = 0; k < at.size(); ++k) {
    const Vec3& x = at[k];
    std::vector<MeshContact> c;
    sphere_mesh_contacts(m, all(m), x, r, k % 2 ? 0.05 : 0.0, c);  // also with a reach beyond the surface
    ASSERT_EQ(c.size(), 1u) << x.transpose();
    EXPECT_NEAR((c[0].normal + Vec3::UnitZ()).norm(), 0.0, 1e-12) << x.transpose();
    EXPECT_NEAR(c[0].overlap, r - x.z(), 1e-12);
    EXPECT_NEAR((c[0].point - Vec3(x.x(), x.y(), 0.0)).norm(), 0.0, 1e-12);
  }
  // Beyond reach, none; within reach, the gap as a negative overlap.
  std::vector<MeshContact> c;
  sphere_mesh_contacts(m, all(m), Vec3(0.5, 0.5, 0.12), r, 0.0, c);
  EXPECT_TRUE(c.empty());
  sphere_mesh_contacts(m, all(m), Vec3(0.5, 0.5, 0.12), r, 0.05, c);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap, -0.02, 1e-12);
}

TEST(Mesh, ASphereAtABoxsFaceEdgeOrCornerHasOneContactTowardsItsNearestPoint) {
  const TriangleMesh m = unit_cube();
  const double r = 0.1;
  struct Case {
    Vec3 x, nearest;
    MeshFeature feature;
  };
  const double s = 0.05 / std::sqrt(2.0), t = 0.05 / std::sqrt(3.0);
  const std::vector<Case> cases = {
      {{0.5, 0.5, 1.05}, {0.5, 0.5, 1.0}, MeshFeature::Edge},               // over the top face's diagonal
      {{0.3, 0.6, 1.05}, {0.3, 0.6, 1.0}, MeshFeature::Face},               // over the top face
      {{0.5, 1.0 + s, 1.0 + s}, {0.5, 1.0, 1.0}, MeshFeature::Edge},        // at the edge between top and back
      {{1.0 + t, 1.0 + t, 1.0 + t}, {1.0, 1.0, 1.0}, MeshFeature::Vertex},  // at a corner
      {{-t, -t, -t}, {0.0, 0.0, 0.0}, MeshFeature::Vertex}};
  for (const Case& k : cases) {
    std::vector<MeshContact> c;
    sphere_mesh_contacts(m, all(m), k.x, r, 0.0, c);
    ASSERT_EQ(c.size(), 1u) << k.x.transpose();
    EXPECT_EQ(c[0].feature, k.feature) << k.x.transpose();
    EXPECT_NEAR((c[0].point - k.nearest).norm(), 0.0, 1e-12) << k.x.transpose();
    EXPECT_NEAR(c[0].overlap, 0.05, 1e-12) << k.x.transpose();
    EXPECT_NEAR((c[0].normal - (k.nearest - k.x).normalized()).norm(), 0.0, 1e-12) << k.x.transpose();
  }
}

TEST(Mesh, ASphereInAConcaveCornerHasAContactWithEachFace) {
  // A floor (z = 0) and a wall (x = 0) meeting along the y axis; the sphere touches both.
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {0, 1, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 5}, {0, 5, 4}};
  m.build_topology();
  std::vector<MeshContact> c;
  sphere_mesh_contacts(m, all(m), Vec3(0.08, 0.5, 0.09), 0.1, 0.0, c);
  ASSERT_EQ(c.size(), 2u);
  const MeshContact& floor = c[0].normal.z() < -0.5 ? c[0] : c[1];
  const MeshContact& wall = c[0].normal.z() < -0.5 ? c[1] : c[0];
  EXPECT_NEAR((floor.normal + Vec3::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(floor.overlap, 0.01, 1e-12);
  EXPECT_NEAR((wall.normal + Vec3::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(wall.overlap, 0.02, 1e-12);
}

/// Volume enclosed by a closed mesh, by the divergence theorem: sum of v0 . (v1 x v2) / 6 (positive when the
/// normals point outwards).
double enclosed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles) v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  return v;
}

TEST(Shapes, ABoxIsClosedWithOutwardNormalsItsAreaAndVolume) {
  const TriangleMesh b = box_mesh(0.3, 0.2, 0.05);
  ASSERT_EQ(b.triangles.size(), 12u);
  for (const auto& e : b.edges) EXPECT_EQ(e.faces.size(), 2u);  // closed
  EXPECT_NEAR(enclosed_volume(b), 0.3 * 0.2 * 0.05, 1e-15);
  EXPECT_NEAR(b.surface_area(), 2.0 * (0.3 * 0.2 + 0.2 * 0.05 + 0.3 * 0.05), 1e-15);
  for (std::size_t t = 0; t < b.triangles.size(); ++t) {  // each normal points away from the centre
    const Vec3 mid =
        (b.vertices[b.triangles[t][0]] + b.vertices[b.triangles[t][1]] + b.vertices[b.triangles[t][2]]) / 3;
    EXPECT_GT(b.normals[t].dot(mid), 0.0) << t;
  }
  // A sphere on its top face meets it as it would an analytic plane.
  std::vector<MeshContact> c;
  sphere_mesh_contacts(b, all(b), Vec3(0.01, -0.02, 0.025 + 0.009), 0.01, 0.0, c);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].overlap, 0.001, 1e-15);
  EXPECT_NEAR((c[0].normal + Vec3::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_THROW(box_mesh(0.3, 0.0, 0.05), InputError);
}

TEST(Shapes, AnAugersFlightConvergesToTheHelicoidAndItsShaftIsAClosedTube) {
  // Two and a half turns of a 0.2 m flight round a 0.05 m shaft at a 0.3 m pitch: the mesh's area against the
  // helicoid's closed form plus the polygonal tube's own (its sides and caps, exact for the polygon), the error
  // falling as the square of the segments per turn; the shaft encloses the polygon's area x its length.
  const double r0 = 0.05, r1 = 0.2, pitch = 0.3, length = 0.75;
  double before = 0.0;
  for (int n : {24, 48, 96}) {
    const TriangleMesh a = auger_mesh(r0, r1, pitch, length, n);
    const double tube = n * 2.0 * r0 * std::sin(kPi / n) * length + n * r0 * r0 * std::sin(2.0 * kPi / n);
    const double flight = helicoid_turn_area(r0, r1, pitch) * length / pitch;
    const double error = std::abs(a.surface_area() - tube - flight) / flight;
    std::printf("%d segments a turn: flight area error %.3g\n", n, error);
    EXPECT_LT(error, 10.0 / (n * n));
    if (before > 0.0) {
      EXPECT_LT(error, before / 3.0) << n;
    }
    before = error;
    // The shaft is closed (its edges shared by two triangles) and encloses the polygon's area x the length; the
    // flight's outer and inner rims are open.
    TriangleMesh shaft;
    shaft.vertices = a.vertices;
    shaft.triangles.assign(a.triangles.end() - 4 * n, a.triangles.end());
    shaft.build_topology();
    for (const auto& e : shaft.edges) EXPECT_EQ(e.faces.size(), 2u);
    EXPECT_NEAR(enclosed_volume(shaft), 0.5 * n * r0 * r0 * std::sin(2.0 * kPi / n) * length, 1e-14);
  }
  // A point of the flight: at angle theta the helix is at x = pitch theta / (2 pi), right-handed about +x.
  const TriangleMesh a = auger_mesh(r0, r1, pitch, length, 48);
  auto nearest = [&](const Vec3& p) {
    double d = INFINITY;
    for (const Vec3& v : a.vertices) d = std::min(d, (v - p).norm());
    return d;
  };
  EXPECT_LT(nearest(Vec3(0.0, r1, 0.0)), 1e-15);          // the rim at the start
  EXPECT_LT(nearest(Vec3(pitch / 4.0, 0.0, r1)), 1e-15);  // a quarter turn on (12 of 48 steps)
  EXPECT_GT(nearest(Vec3(pitch / 4.0, 0.0, -r1)), 0.1);   // not the left-handed one
  EXPECT_THROW(auger_mesh(0.2, 0.1, pitch, length), InputError);
  EXPECT_THROW(auger_mesh(r0, r1, pitch, length, 4), InputError);
}

}  // namespace
