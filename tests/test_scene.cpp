// The scene loader (io/scene.cpp, io/section.cpp): every documented key of docs/config.md is honoured, and every
// input error is an InputError naming file, line and key path. Scenes are written to a temporary folder per test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "pavedem/contact/hertz_mindlin.hpp"
#include "pavedem/contact/linear.hpp"
#include "pavedem/io/scene.hpp"
#include "util.hpp"

namespace {

namespace fs = std::filesystem;
using pavedem::InputError;
using pavedem::kPi;
using pavedem::Vec3;
using pavedem::io::load_scene;
using pavedem::io::Scene;

using pavedem::test::scene_text;

// Two materials (a stone for the particles, a steel for the walls) and the two interactions they need, one moving
// sphere and a floor: parts of scenes in tests/data/scenes/parts/.
const std::string kMaterials = scene_text("parts/stone") + scene_text("parts/steel");
const std::string kStone = scene_text("parts/stone");  // the stone and its interaction alone

const std::string kSimulation = R"([simulation]
duration = 0.01
seed = 7
)";

const std::string kSphere = scene_text("parts/moving_stone_sphere");
const std::string kFloor = scene_text("parts/steel_floor");

/// 1-based number of the line of `text` holding the `occurrence`-th match of `needle` (0 when absent).
int line_of(const std::string& text, const std::string& needle, int occurrence = 1) {
  int line = 1, seen = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    if (text.substr(start, end - start).find(needle) != std::string::npos && ++seen == occurrence) return line;
    start = end + 1;
    ++line;
  }
  return 0;
}

class SceneTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = pavedem::test::fresh_test_folder("pavedem_scene"); }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string write(const std::string& name, const std::string& text) {
    return pavedem::test::write_file(dir_, name, text);
  }
  Scene load(const std::string& text, const std::vector<std::string>& overrides = {}) {
    path_ = write("scene.toml", text);
    return load_scene(path_, overrides);
  }
  /// The message of the InputError that loading `text` raises ("" and a failure when it loads).
  std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
    path_ = write("scene.toml", text);
    try {
      load_scene(path_, overrides);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "the scene loaded, but an InputError was expected:\n" << text;
    return {};
  }
  /// "FILE:LINE: key 'KEY'" as the loader writes it.
  std::string where(int line, const std::string& key) const { return fmt::format("{}:{}: key '{}'", path_, line, key); }

  fs::path dir_;
  std::string path_;
};

#define EXPECT_HAS(haystack, needle)                                                                         \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "missing \"" << (needle) << "\" in:\n" \
                                                                   << (haystack)

// ---- a valid scene ------------------------------------------------------------------------------------------------

TEST_F(SceneTest, ValidSceneBuildsMaterialsInteractionsParticlesAndWalls) {
  const Scene s = load(kSimulation + kMaterials + kSphere + kFloor);
  const auto& w = s.world;
  ASSERT_EQ(w.materials.size(), 2u);
  EXPECT_EQ(w.materials[0].name, "stone");
  EXPECT_DOUBLE_EQ(w.materials[0].density, 2650.0);
  EXPECT_DOUBLE_EQ(w.materials[0].youngs_modulus, 5.0e7);
  EXPECT_DOUBLE_EQ(w.materials[0].poisson_ratio, 0.25);
  EXPECT_EQ(w.materials[1].name, "steel");
  EXPECT_DOUBLE_EQ(w.materials[1].poisson_ratio, 0.3);

  // Interactions: stone-stone Hertz-Mindlin from the two materials' moduli, stone-steel linear with its keys.
  const auto* hm = dynamic_cast<const pavedem::HertzMindlinLaw*>(w.interactions.get(0, 0));
  ASSERT_NE(hm, nullptr);
  EXPECT_DOUBLE_EQ(hm->params().youngs_eff, pavedem::effective_youngs(w.materials[0], w.materials[0]));
  EXPECT_DOUBLE_EQ(hm->params().shear_eff, pavedem::effective_shear(w.materials[0], w.materials[0]));
  EXPECT_DOUBLE_EQ(hm->params().restitution, 0.5);
  EXPECT_DOUBLE_EQ(hm->params().friction, 0.5);
  const auto* lin = dynamic_cast<const pavedem::LinearLaw*>(w.interactions.get(0, 1));
  ASSERT_NE(lin, nullptr);
  EXPECT_EQ(w.interactions.get(1, 0), w.interactions.get(0, 1));  // symmetric
  EXPECT_DOUBLE_EQ(lin->params().kn, 1.0e5);
  EXPECT_DOUBLE_EQ(lin->params().kt, 2.0 / 7.0 * 1.0e5);  // default tangential stiffness
  EXPECT_DOUBLE_EQ(lin->params().restitution, 0.6);
  EXPECT_DOUBLE_EQ(lin->params().friction, 0.4);
  EXPECT_EQ(w.interactions.get(1, 1), nullptr);  // steel never meets steel: no interaction needed

  // The sphere, with every key.
  ASSERT_EQ(w.particles.size(), 1u);
  EXPECT_DOUBLE_EQ(w.particles.radius[0], 0.005);
  EXPECT_DOUBLE_EQ(w.particles.mass[0], 2650.0 * 4.0 / 3.0 * kPi * 0.005 * 0.005 * 0.005);
  EXPECT_EQ(w.particles.material[0], 0);
  EXPECT_EQ(w.particles.id[0], 0);
  EXPECT_EQ(w.particles.x[0], Vec3(0.0, 0.0, 0.01));
  EXPECT_EQ(w.particles.v[0], Vec3(0.1, 0.0, -0.2));
  EXPECT_EQ(w.particles.omega[0], Vec3(0.0, 3.0, 0.0));

  // The wall.
  ASSERT_EQ(w.walls.size(), 1u);
  EXPECT_EQ(w.walls[0].name, "floor");
  EXPECT_EQ(w.walls[0].shape, pavedem::WallShape::Plane);
  EXPECT_EQ(w.walls[0].material, 1);
  EXPECT_EQ(w.walls[0].point0, Vec3::Zero());
  EXPECT_EQ(w.walls[0].axis0, Vec3::UnitZ());
  EXPECT_TRUE(w.walls[0].motion.components.empty());

  // Simulation defaults.
  EXPECT_EQ(s.file, path_);
  EXPECT_DOUBLE_EQ(s.duration, 0.01);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_TRUE(s.dt_auto);
  EXPECT_DOUBLE_EQ(s.dt_safety, 0.2);
  const double m = w.particles.mass[0];
  const double crit = std::min(pavedem::rayleigh_time(w.materials[0], 0.005), std::sqrt(m / 1.0e5));
  EXPECT_NEAR(s.dt_critical, crit, 1e-12 * crit);
  EXPECT_DOUBLE_EQ(s.dt, 0.2 * s.dt_critical);
  EXPECT_EQ(s.steps(), static_cast<std::size_t>(std::ceil(s.duration / s.dt - 1e-9)));
  EXPECT_EQ(w.settings.gravity, Vec3(0.0, 0.0, -9.81));
  EXPECT_EQ(w.settings.local_damping, 0.0);
  EXPECT_EQ(w.settings.viscous_damping, 0.0);
  EXPECT_EQ(w.settings.skin, 0.0);
  EXPECT_EQ(w.settings.neighbor, pavedem::NeighborMethod::Cells);
  // Output defaults.
  EXPECT_DOUBLE_EQ(s.output.every, 0.01 / 100.0);
  EXPECT_EQ(s.output.vtk_every, 0.0);
  EXPECT_TRUE(s.output.particles);
  EXPECT_FALSE(s.output.progress.has_value());
  EXPECT_TRUE(s.output.particle_ids.empty());
}

TEST_F(SceneTest, InteractionKeysOfEachModel) {
  // The two materials with interactions of the other models and more keys.
  const std::string text =
      kSimulation +
      scene_text("parts/stone", {{"model = \"hertz_mindlin\"\nrestitution = 0.5\nfriction = 0.5\n",
                                  "model = \"linear\"\nnormal_stiffness = 2.0e5\ntangential_stiffness = 3.0e4\n"
                                  "restitution = 0.7\nfriction = 0.0\nrestitution_model = \"formula\"\n"}}) +
      scene_text("parts/steel", {{"materials = [\"stone\", \"steel\"]\nmodel = \"linear\"\nnormal_stiffness = 1.0e5\n"
                                  "restitution = 0.6\nfriction = 0.4\n",
                                  "materials = [\"steel\", \"stone\"]\nmodel = \"hertz_mindlin\"\nrestitution = 0.9\n"
                                  "friction = 0.2\nrestitution_model = \"formula\"\n"}}) +
      kSphere + kFloor;
  const Scene s = load(text);
  const auto* lin = dynamic_cast<const pavedem::LinearLaw*>(s.world.interactions.get(0, 0));
  ASSERT_NE(lin, nullptr);
  EXPECT_DOUBLE_EQ(lin->params().kn, 2.0e5);
  EXPECT_DOUBLE_EQ(lin->params().kt, 3.0e4);
  EXPECT_EQ(lin->params().restitution_model, pavedem::RestitutionModel::Formula);
  const auto* hm = dynamic_cast<const pavedem::HertzMindlinLaw*>(s.world.interactions.get(0, 1));
  ASSERT_NE(hm, nullptr);
  EXPECT_DOUBLE_EQ(hm->params().youngs_eff, pavedem::effective_youngs(s.world.materials[0], s.world.materials[1]));
  EXPECT_DOUBLE_EQ(hm->params().restitution, 0.9);
  EXPECT_EQ(hm->params().restitution_model, pavedem::RestitutionModel::Formula);
  // The default model is "exact".
  const Scene d = load(kSimulation + kMaterials + kSphere);
  EXPECT_EQ(dynamic_cast<const pavedem::HertzMindlinLaw*>(d.world.interactions.get(0, 0))->params().restitution_model,
            pavedem::RestitutionModel::Exact);
  std::string bad = text;
  bad.replace(bad.find("restitution_model = \"formula\""), 29, "restitution_model = \"exakt\"");
  EXPECT_HAS(error_of(bad), where(line_of(bad, "\"exakt\""), "interaction[0].restitution_model") +
                                ": \"exakt\" is not one of \"exact\", \"formula\" (did you mean \"exact\"?)");
}

TEST_F(SceneTest, SimulationAndOutputKeysAreHonoured) {
  const Scene s = load(R"([simulation]
duration = 0.02
dt = 1.0e-6
dt_safety = 0.3
gravity = [0.0, -9.0, 0.0]
seed = 42
local_damping = 0.7
viscous_damping = 3.5
skin = 0.0004
neighbor = "brute"

[output]
every = 0.001
vtk_every = 0.005
particle_ids = [1, 0]
particles = false
progress = true
)" + kMaterials + kSphere +
                       kSphere);
  EXPECT_DOUBLE_EQ(s.duration, 0.02);
  EXPECT_FALSE(s.dt_auto);
  EXPECT_DOUBLE_EQ(s.dt, 1.0e-6);
  EXPECT_DOUBLE_EQ(s.dt_safety, 0.3);
  EXPECT_EQ(s.steps(), 20000u);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.world.settings.gravity, Vec3(0.0, -9.0, 0.0));
  EXPECT_DOUBLE_EQ(s.world.settings.local_damping, 0.7);
  EXPECT_DOUBLE_EQ(s.world.settings.viscous_damping, 3.5);
  EXPECT_DOUBLE_EQ(s.world.settings.skin, 0.0004);
  EXPECT_EQ(s.world.settings.neighbor, pavedem::NeighborMethod::Brute);
  EXPECT_DOUBLE_EQ(s.output.every, 0.001);
  EXPECT_DOUBLE_EQ(s.output.vtk_every, 0.005);
  EXPECT_EQ(s.output.particle_ids, (std::vector<std::int64_t>{1, 0}));
  EXPECT_FALSE(s.output.particles);
  ASSERT_TRUE(s.output.progress.has_value());
  EXPECT_TRUE(*s.output.progress);
}

TEST_F(SceneTest, DtAutoUsesTheSafetyFactor) {
  const Scene s = load("[simulation]\nduration = 0.01\ndt = \"auto\"\ndt_safety = 0.1\n" + kMaterials + kSphere);
  EXPECT_TRUE(s.dt_auto);
  EXPECT_GT(s.dt_critical, 0.0);
  EXPECT_DOUBLE_EQ(s.dt, 0.1 * s.dt_critical);
  // A fixed dt at or below the critical one is taken as given.
  const Scene f =
      load(fmt::format("[simulation]\nduration = 0.01\ndt = {:.17g}\n", s.dt_critical) + kMaterials + kSphere);
  EXPECT_FALSE(f.dt_auto);
  EXPECT_DOUBLE_EQ(f.dt, s.dt_critical);
}

TEST_F(SceneTest, DescribeMentionsParticleCountAndTimeStep) {
  const Scene s = load(kSimulation + kMaterials + kSphere + kSphere + kSphere + kFloor);
  const std::string d = pavedem::io::describe(s);
  EXPECT_HAS(d, path_);
  EXPECT_HAS(d, "particles   3");
  EXPECT_HAS(d, fmt::format("time step   {:.6g} s", s.dt));
  EXPECT_HAS(d, fmt::format("critical {:.6g} s", s.dt_critical));
  EXPECT_HAS(d, fmt::format("{} steps", s.steps()));
  EXPECT_HAS(d, "stone");
  EXPECT_HAS(d, "hertz_mindlin");
  EXPECT_HAS(d, "floor");
}

// ---- spheres from a file --------------------------------------------------------------------------------------------

TEST_F(SceneTest, SpheresFromFileWithAndWithoutRadiusColumnAndRelativePath) {
  // Relative paths are taken from the scene file's folder, not the working directory.
  write("data/four.txt", "# x y z radius\n0.0 0.0 0.01 0.004\n\n0.02 0.0 0.01 0.003  # a comment\n");
  write("data/three.txt", "0.0 0.02 0.01\n0.02 0.02 0.01\n0.04 0.02 0.01\n");
  const std::string abs = write("elsewhere/abs.txt", "0.1 0.1 0.1 0.002\n");
  const Scene s = load(kSimulation + kMaterials + R"(
[[spheres_from_file]]
path = "data/four.txt"
material = "stone"

[[spheres_from_file]]
path = "data/three.txt"
material = "stone"
radius = 0.006
velocity = [0.0, 0.0, -1.0]

[[spheres_from_file]]
path = ")" + abs + R"("
material = "stone"
radius = 0.009
)");
  const auto& P = s.world.particles;
  ASSERT_EQ(P.size(), 6u);
  EXPECT_EQ(P.x[0], Vec3(0.0, 0.0, 0.01));
  EXPECT_DOUBLE_EQ(P.radius[0], 0.004);
  EXPECT_EQ(P.x[1], Vec3(0.02, 0.0, 0.01));
  EXPECT_DOUBLE_EQ(P.radius[1], 0.003);
  EXPECT_EQ(P.v[1], Vec3::Zero());
  for (int k = 2; k < 5; ++k) {
    EXPECT_DOUBLE_EQ(P.radius[k], 0.006);
    EXPECT_EQ(P.v[k], Vec3(0.0, 0.0, -1.0));
  }
  EXPECT_EQ(P.x[4], Vec3(0.04, 0.02, 0.01));
  EXPECT_DOUBLE_EQ(P.radius[5], 0.002);  // the file's column wins over the `radius` key
  for (std::size_t k = 0; k < P.size(); ++k) EXPECT_EQ(P.id[k], static_cast<std::int64_t>(k));
}

TEST_F(SceneTest, SpheresFromFileReportsBadLinesAndMissingFiles) {
  const std::string data = write("bad.txt", "0 0 0.01\n0 0 0.02 0.003\n1 2\n0 0 x 0.003\n0 0 0.05 -0.001\n");
  const std::string text = kSimulation + kMaterials + R"(
[[spheres_from_file]]
path = "bad.txt"
material = "stone"

[[spheres_from_file]]
path = "missing.txt"
material = "stone"
radius = 0.004
)";
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, data + ":1: no radius on the line and no `radius` key");
  EXPECT_HAS(msg, data + ":3: expected 3 or 4 numbers, got 2");
  EXPECT_HAS(msg, data + ":4: a value is not a finite number");
  EXPECT_HAS(msg, data + ":5: radius must be positive");
  EXPECT_EQ(msg.find(data + ":2:"), std::string::npos) << msg;
  EXPECT_HAS(msg, where(line_of(text, "missing.txt"), "spheres_from_file[1].path"));
  EXPECT_HAS(msg, "cannot open");
  EXPECT_HAS(msg, (dir_ / "missing.txt").string());
}

// ---- walls and their motion -----------------------------------------------------------------------------------------

TEST_F(SceneTest, WallKindsPlaneDiscCylinderWithSide) {
  const Scene s = load(kSimulation + kMaterials + kSphere + scene_text("parts/walls_of_every_kind"));
  const auto& W = s.world.walls;
  ASSERT_EQ(W.size(), 5u);
  EXPECT_EQ(W[0].name, "0");  // unnamed: its index
  EXPECT_EQ(W[0].shape, pavedem::WallShape::Plane);
  EXPECT_EQ(W[0].axis0, Vec3::UnitZ());  // normalised
  EXPECT_EQ(W[0].area, 0.0);
  EXPECT_EQ(W[1].shape, pavedem::WallShape::Disc);
  EXPECT_EQ(W[1].point0, Vec3(0.0, 0.0, 0.1));
  EXPECT_EQ(W[1].axis0, Vec3(0.0, 0.0, -1.0));
  EXPECT_DOUBLE_EQ(W[1].radius, 0.05);
  EXPECT_DOUBLE_EQ(W[1].area, kPi * 0.05 * 0.05);
  EXPECT_EQ(W[2].shape, pavedem::WallShape::Cylinder);
  EXPECT_DOUBLE_EQ(W[2].radius, 0.05);
  EXPECT_DOUBLE_EQ(W[2].height, 0.12);
  EXPECT_FALSE(W[2].outer);  // default side: inner (a mould)
  EXPECT_DOUBLE_EQ(W[2].area, kPi * 0.05 * 0.05);
  EXPECT_TRUE(W[3].outer);
  EXPECT_EQ(W[3].axis0, Vec3::UnitX());
  EXPECT_EQ(W[3].point0, Vec3(1.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(W[3].area, 0.002);
  EXPECT_FALSE(W[4].outer);
  EXPECT_EQ(W[4].axis0, Vec3::UnitZ());  // default axis
  for (const auto& w : W) EXPECT_EQ(w.point, w.point0);
}

TEST_F(SceneTest, WallMotionComponents) {
  const Scene s = load(kSimulation + kMaterials + kSphere + scene_text("parts/walls_with_every_motion"));
  const auto& W = s.world.walls;
  ASSERT_EQ(W.size(), 4u);
  using K = pavedem::MotionComponent::Kind;
  const auto& m = W[0].motion.components;
  ASSERT_EQ(m.size(), 5u);
  EXPECT_EQ(m[0].kind, K::Velocity);
  EXPECT_EQ(m[0].velocity, Vec3(0.0, 0.0, -0.01));
  EXPECT_DOUBLE_EQ(m[0].start, 0.001);
  EXPECT_DOUBLE_EQ(m[0].end, 0.004);
  EXPECT_EQ(m[1].kind, K::Rotation);
  EXPECT_DOUBLE_EQ(m[1].angular_velocity, 30.0 * 2.0 * kPi / 60.0);  // rpm -> rad/s
  EXPECT_EQ(m[1].axis, Vec3::UnitZ());
  EXPECT_EQ(m[1].pivot, W[0].point0);  // default pivot: the wall's point
  EXPECT_EQ(m[1].start, 0.0);
  EXPECT_TRUE(std::isinf(m[1].end));
  EXPECT_DOUBLE_EQ(m[2].angular_velocity, 1.5);
  EXPECT_EQ(m[2].pivot, Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(m[2].axis, Vec3::UnitZ());  // default axis
  EXPECT_EQ(m[3].kind, K::Vibration);
  EXPECT_DOUBLE_EQ(m[3].amplitude, 0.0005);
  EXPECT_DOUBLE_EQ(m[3].frequency, 50.0);
  EXPECT_DOUBLE_EQ(m[3].phase, 1.0);
  EXPECT_EQ(m[3].direction, Vec3(0.0, 0.0, -1.0));  // default: the wall's normal
  EXPECT_EQ(m[4].kind, K::Servo);
  EXPECT_DOUBLE_EQ(m[4].target_force, 600000.0 * kPi * 0.05 * 0.05);  // pressure x the disc's area
  EXPECT_EQ(m[4].direction, Vec3(0.0, 0.0, -1.0));  // default: advance along the normal, into the particles
  EXPECT_DOUBLE_EQ(m[4].gain, 0.001);
  EXPECT_DOUBLE_EQ(m[4].alpha, 0.3);
  EXPECT_DOUBLE_EQ(m[4].max_velocity, 0.05);
  EXPECT_DOUBLE_EQ(m[4].ramp, 0.002);
  EXPECT_DOUBLE_EQ(m[4].start, 0.005);

  const auto& p = W[1].motion.components;
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[0].target_force, 1000.0 * 0.01);  // pressure x the given area
  EXPECT_EQ(p[0].direction, Vec3(0.0, 0.0, -1.0));     // normalised
  EXPECT_EQ(p[0].gain, 0.0);                           // defaults
  EXPECT_DOUBLE_EQ(p[0].alpha, 0.5);
  EXPECT_DOUBLE_EQ(p[0].max_velocity, 1.0);
  EXPECT_EQ(p[0].ramp, 0.0);
  EXPECT_EQ(p[1].direction, Vec3::UnitX());
  EXPECT_EQ(p[1].phase, 0.0);

  ASSERT_EQ(W[2].motion.components.size(), 1u);  // a single inline table is a list of one
  EXPECT_DOUBLE_EQ(W[2].motion.components[0].target_force, 25.0);
  EXPECT_EQ(W[2].motion.components[0].direction, Vec3::UnitX());

  ASSERT_EQ(W[3].motion.components.size(), 1u);  // a plate carried with a gyrating mould: the gyration's keys
  const auto& f = W[3].motion.components[0];
  EXPECT_EQ(f.kind, K::Follow);
  EXPECT_DOUBLE_EQ(f.angle, 0.02);
  EXPECT_DOUBLE_EQ(f.angular_velocity, 240.0 * 2.0 * kPi / 60.0);
  EXPECT_EQ(f.pivot, Vec3(0.0, 0.0, 0.06));
  EXPECT_EQ(f.axis, Vec3::UnitZ());
  EXPECT_DOUBLE_EQ(f.ramp, 0.25);
  EXPECT_DOUBLE_EQ(f.start, 0.1);
}

TEST_F(SceneTest, VibrationStartsWhereTheWallIsPlaced) {
  Scene s = load(kSimulation + kMaterials + kSphere + kFloor + R"(
[[wall.motion]]
type = "vibration"
amplitude = 0.002
frequency = 25.0
phase = 0.8
)");
  auto& w = s.world.walls[0];
  w.update_pose(0.0);
  EXPECT_NEAR((w.point - w.point0).norm(), 0.0, 1e-15);
  w.update_pose(0.01);  // a quarter period later
  const double expect = 0.002 * (std::sin(2.0 * kPi * 25.0 * 0.01 + 0.8) - std::sin(0.8));
  EXPECT_NEAR(w.point.z(), expect, 1e-15);
}

TEST_F(SceneTest, MotionErrors) {
  const std::string head = kSimulation + kMaterials + kSphere + kFloor;
  const std::string text = head + R"(
[[wall.motion]]
type = "rotation"
rpm = 10.0
angular_velocity = 1.0

[[wall.motion]]
type = "servo"
pressure = 1000.0

[[wall.motion]]
type = "servo"
gain = 0.1

[[wall.motion]]
type = "velocity"
velocity = [0.0, 0.0, 1.0]
start = 0.5
end = 0.2

[[wall.motion]]
type = "vibraton"

[[wall.motion]]
type = "vibration"
amplitude = -0.001
frequency = 10.0
direction = [0.0, 0.0, 0.0]
)";
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, where(line_of(text, "rpm = 10.0"), "wall[0].motion[0].rpm"));
  EXPECT_HAS(msg, "not both");
  EXPECT_HAS(msg, where(line_of(text, "pressure = 1000.0"), "wall[0].motion[1].pressure"));
  EXPECT_HAS(msg, "the wall has no area");
  EXPECT_HAS(msg, where(line_of(text, "gain = 0.1") - 2, "wall[0].motion[2].force"));
  EXPECT_HAS(msg, "missing; give force (N) or pressure (Pa)");
  EXPECT_HAS(msg, where(line_of(text, "end = 0.2"), "wall[0].motion[3].end"));
  EXPECT_HAS(msg, where(line_of(text, "\"vibraton\""), "wall[0].motion[4].type"));
  EXPECT_HAS(msg, "(did you mean \"vibration\"?)");
  EXPECT_HAS(msg, where(line_of(text, "amplitude = -0.001"), "wall[0].motion[5].amplitude"));
  EXPECT_HAS(msg, where(line_of(text, "direction = [0.0, 0.0, 0.0]"), "wall[0].motion[5].direction"));
  EXPECT_HAS(msg, "zero vector");
}

TEST_F(SceneTest, WallErrors) {
  const std::string text = kSimulation + kMaterials + kSphere + scene_text("parts/walls_with_errors");
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, where(line_of(text, "\"plan\""), "wall[0].kind"));
  EXPECT_HAS(msg, "(did you mean \"plane\"?)");
  EXPECT_HAS(msg, where(line_of(text, "[[wall]]", 2), "wall[1].radius"));
  EXPECT_HAS(msg, where(line_of(text, "\"middle\""), "wall[1].side"));
  EXPECT_HAS(msg, where(line_of(text, "[[wall]]", 3), "wall[2].point"));
  EXPECT_HAS(msg, where(line_of(text, "radius = -0.05"), "wall[2].radius") + ": expected a number > 0, got -0.05");
}

// ---- fill -----------------------------------------------------------------------------------------------------------

const std::string kFillHead = "[simulation]\nduration = 0.01\nseed = 3\n" + kMaterials;

TEST_F(SceneTest, FillBoxWithConstantRadius) {
  const Scene s = load(kFillHead + scene_text("parts/fill_box_of_constant_radius"));
  const auto& P = s.world.particles;
  ASSERT_EQ(P.size(), 40u);
  for (std::size_t i = 0; i < P.size(); ++i) {
    EXPECT_DOUBLE_EQ(P.radius[i], 0.004);
    EXPECT_EQ(P.v[i], Vec3(0.0, 0.0, -0.5));
    EXPECT_EQ(P.material[i], 0);
    EXPECT_GE(P.x[i].minCoeff() - 0.004, -1e-15);  // wholly inside the box
    EXPECT_LE(P.x[i].x() + 0.004, 0.05 + 1e-15);
    EXPECT_LE(P.x[i].y() + 0.004, 0.04 + 1e-15);
    EXPECT_LE(P.x[i].z() + 0.004, 0.06 + 1e-15);
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE((P.x[i] - P.x[j]).norm(), 0.008 - 1e-15);
  }
}

TEST_F(SceneTest, FillCylinderWithUniformRadiusAvoidsEarlierSpheres) {
  const Scene s = load(kFillHead + scene_text("parts/fill_cylinder_around_a_sphere"));
  const auto& P = s.world.particles;
  ASSERT_EQ(P.size(), 61u);
  double rmin = 1.0, rmax = 0.0;
  for (std::size_t i = 1; i < P.size(); ++i) {
    const double r = P.radius[i];
    rmin = std::min(rmin, r), rmax = std::max(rmax, r);
    EXPECT_GE(r, 0.002);
    EXPECT_LE(r, 0.005);
    EXPECT_LE(std::hypot(P.x[i].x(), P.x[i].y()) + r, 0.04 + 1e-12);
    EXPECT_GE(P.x[i].z() - r, -1e-12);
    EXPECT_LE(P.x[i].z() + r, 0.1 + 1e-12);
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE((P.x[i] - P.x[j]).norm(), r + P.radius[j] - 1e-12);
  }
  EXPECT_LT(rmin, rmax);  // really drawn, not constant
}

TEST_F(SceneTest, FillDiscreteRadiiByNumberAndByVolume) {
  const Scene s = load(kFillHead + scene_text("parts/fills_of_discrete_radii"));
  std::map<double, int> by_number, by_volume;
  for (std::size_t i = 0; i < s.world.particles.size(); ++i)
    ++(s.world.particles.x[i].x() < 0.15 ? by_number : by_volume)[s.world.particles.radius[i]];
  // By number 1 : 3 of 8 -> 2 and 6.
  EXPECT_EQ(by_number[0.004], 2);
  EXPECT_EQ(by_number[0.002], 6);
  // Equal volumes of r and r/2 need eight times as many small ones: 1 and 8 of 9.
  EXPECT_EQ(by_volume[0.004], 1);
  EXPECT_EQ(by_volume[0.002], 8);
}

TEST_F(SceneTest, FillIsReproducibleForASeedAndDiffersForAnother) {
  const std::string text = kFillHead + scene_text("parts/fill_box_of_uniform_radius");
  const Scene a = load(text), b = load(text), c = load(text, {"simulation.seed=4"});
  ASSERT_EQ(a.world.particles.size(), 30u);
  ASSERT_EQ(c.world.particles.size(), 30u);
  EXPECT_EQ(a.world.particles.x, b.world.particles.x);
  EXPECT_EQ(a.world.particles.radius, b.world.particles.radius);
  EXPECT_NE(a.world.particles.x, c.world.particles.x);
  EXPECT_NE(a.world.particles.radius, c.world.particles.radius);
}

TEST_F(SceneTest, FillThatCannotFitItsCountIsAnError) {
  const std::string text = kFillHead + scene_text("parts/fill_box_too_small");
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, where(line_of(text, "count = 60"), "fill[0].count"));
  EXPECT_HAS(msg, "could place only");
  EXPECT_HAS(msg, "of 60 spheres");

  // More than any packing holds (74 %): refused before placing, however many attempts were allowed.
  std::string full = text;
  full.replace(full.find("count = 60"), 10, "count = 100");
  const std::string m2 = error_of(full);
  EXPECT_HAS(m2,
             where(line_of(full, "count = 100"), "fill[0].count") +
                 ": 100 spheres of radius 0.005 m or more cannot fit in the region: they would fill at least 81.8 %");

  // A sphere larger than the region cannot be placed at all.
  const std::string big = kFillHead + scene_text("parts/fill_cylinder_narrower_than_its_sphere");
  EXPECT_HAS(error_of(big), "could place only 0 of 1 spheres");
}

TEST_F(SceneTest, FillErrors) {
  const std::string text = kFillHead + scene_text("parts/fills_with_errors");
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, where(line_of(text, "\"sphere\""), "fill[0].region"));
  EXPECT_HAS(msg, where(line_of(text, "count = 0"), "fill[0].count"));
  EXPECT_HAS(msg, "expected an integer in [1, 100000000], got 0");
  EXPECT_HAS(msg, where(line_of(text, "fractions = [1.0]"), "fill[0].radius.fractions"));
  EXPECT_HAS(msg, "one entry per value");
  EXPECT_HAS(msg, where(line_of(text, "max = [0.1, -0.1, 0.1]"), "fill[1].max"));
  EXPECT_HAS(msg, where(line_of(text, "count = 2.5"), "fill[1].count"));
  EXPECT_HAS(msg, "expected an integer, got a number");
  EXPECT_HAS(msg, "key 'fill[1].radius.max': must not be below min");
  EXPECT_HAS(msg, "key 'fill[2].radius.distribution': \"lognormal\" is not one of \"uniform\", \"discrete\"");
  // A cylinder's radius is `region_radius`: `radius` is the spheres'.
  EXPECT_HAS(msg, where(line_of(text, "[[fill]]", 4), "fill[3].region_radius") + ": missing");
}

// ---- errors: file, line and key -------------------------------------------------------------------------------------

TEST_F(SceneTest, WrongTypeNamesFileLineAndKey) {
  const std::string text = kSimulation + kMaterials + R"(
[[sphere]]
material = "stone"
radius = "big"
position = 3.0
velocity = [0.0, "fast", 0.0]
angular_velocity = [0.0, 1.0]
)";
  const std::string msg = error_of(text);
  EXPECT_HAS(msg,
             where(line_of(text, "radius = \"big\""), "sphere[0].radius") + ": expected a number > 0, got a string");
  EXPECT_HAS(msg, where(line_of(text, "position = 3.0"), "sphere[0].position") +
                      ": expected an array of three numbers [x, y, z], got a number");
  EXPECT_HAS(msg, where(line_of(text, "[0.0, 1.0]"), "sphere[0].angular_velocity") +
                      ": expected an array of three numbers [x, y, z], got an array of 2 elements");
  EXPECT_HAS(msg, where(line_of(text, "\"fast\""), "sphere[0].velocity") + ": element 1 is not a finite number");

  const std::string t2 = "[simulation]\nduration = \"long\"\nseed = -1\nneighbor = 3\n" + kMaterials + kSphere;
  const std::string m2 = error_of(t2);
  EXPECT_HAS(m2, where(2, "simulation.duration") + ": expected a number > 0, got a string");
  EXPECT_HAS(m2, where(3, "simulation.seed"));
  EXPECT_HAS(m2, where(4, "simulation.neighbor") + ": expected a string, got an integer");
}

TEST_F(SceneTest, MissingRequiredKeysNameTheirTable) {
  const std::string text =
      kSimulation + scene_text("parts/stone", {{"density = 2650.0\n", ""}, {"model = \"hertz_mindlin\"\n", ""}}) +
      R"(
[[sphere]]
material = "stone"
position = [0.0, 0.0, 0.0]

[[sphere]]
radius = 0.004
)";
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, where(line_of(text, "[[material]]"), "material[0].density") + ": missing");
  EXPECT_HAS(msg, where(line_of(text, "[[interaction]]"), "interaction[0].model") + ": missing");
  EXPECT_HAS(msg, where(line_of(text, "[[sphere]]"), "sphere[0].radius") + ": missing");
  EXPECT_HAS(msg, where(line_of(text, "[[sphere]]", 2), "sphere[1].material") + ": missing");
  EXPECT_HAS(msg, where(line_of(text, "[[sphere]]", 2), "sphere[1].position") + ": missing");

  // The interaction's own keys are required too.
  const std::string t2 =
      kSimulation +
      scene_text("parts/stone", {{"model = \"hertz_mindlin\"", "model = \"linear\""}, {"friction = 0.5\n", ""}}) +
      kSphere;
  const std::string m2 = error_of(t2);
  EXPECT_HAS(m2, where(line_of(t2, "[[interaction]]"), "interaction[0].normal_stiffness") + ": missing");
  EXPECT_HAS(m2, where(line_of(t2, "[[interaction]]"), "interaction[0].friction") + ": missing");

  // [simulation] that is not a table: one error saying so, not "missing".
  const std::string m4 = error_of("simulation = 3\n" + kMaterials + kSphere);
  EXPECT_HAS(m4, where(1, "simulation") + ": expected a table, got an integer");
  EXPECT_EQ(m4.find("missing [simulation]"), std::string::npos) << m4;

  // No [simulation] at all.
  const std::string m3 = error_of(kMaterials + kSphere);
  EXPECT_HAS(m3, fmt::format("{}:1: key 'simulation': missing [simulation]", path_));
}

TEST_F(SceneTest, OutOfRangeValues) {
  const std::string text = scene_text("values_out_of_range");
  const std::string msg = error_of(text);
  auto at = [&](const std::string& needle, const std::string& key, const std::string& range, int occ = 1) {
    EXPECT_HAS(msg, where(line_of(text, needle, occ), key) + ": expected " + range);
  };
  at("duration = -1.0", "simulation.duration", "a number > 0, got -1");
  at("dt_safety = 1.5", "simulation.dt_safety", "a number in (0, 1], got 1.5");
  at("local_damping = 1.0", "simulation.local_damping", "a number in [0, 1), got 1");
  at("density_scaling = 0.5", "simulation.density_scaling", "a number in [1, 1000000], got 0.5");
  at("density = -2650.0", "material[0].density", "a number > 0, got -2650");
  at("youngs_modulus = 0.0", "material[0].youngs_modulus", "a number > 0, got 0");
  at("poisson_ratio = 0.5", "material[0].poisson_ratio", "a number in (-1, 0.5), got 0.5");
  at("poisson_ratio = -1.0", "material[1].poisson_ratio", "a number in (-1, 0.5), got -1");
  at("restitution = 0.0", "interaction[0].restitution", "a number in (0, 1], got 0");
  at("friction = -0.1", "interaction[0].friction", "a number >= 0, got -0.1");
  at("normal_stiffness = -5.0", "interaction[1].normal_stiffness", "a number > 0, got -5");
  at("restitution = 1.2", "interaction[1].restitution", "a number in (0, 1], got 1.2");
  at("radius = -0.005", "sphere[0].radius", "a number > 0, got -0.005");
}

TEST_F(SceneTest, BoundaryValuesAreAccepted) {
  // restitution 1 (elastic), friction 0, Poisson ratio just inside (-1, 0.5).
  const Scene s = load(kSimulation +
                       scene_text("parts/stone", {{"poisson_ratio = 0.25", "poisson_ratio = 0.499"},
                                                  {"restitution = 0.5", "restitution = 1.0"},
                                                  {"friction = 0.5", "friction = 0.0"}}) +
                       kSphere);
  EXPECT_DOUBLE_EQ(s.world.materials[0].poisson_ratio, 0.499);
}

TEST_F(SceneTest, UnknownKeysSuggestTheNearestName) {
  const std::string text = "[simulation]\nduration = 0.01\ngravty = [0.0, 0.0, -9.81]\n" + kMaterials + R"(
[[sphere]]
material = "stone"
radius = 0.005
position = [0.0, 0.0, 0.0]
velocty = [1.0, 0.0, 0.0]
colour = "red"

[outptu]
every = 0.001
)";
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, where(3, "simulation.gravty") + ": unknown key (did you mean 'gravity'?)");
  EXPECT_HAS(msg, where(line_of(text, "velocty"), "sphere[0].velocty") + ": unknown key (did you mean 'velocity'?)");
  EXPECT_HAS(msg, where(line_of(text, "colour"), "sphere[0].colour") + ": unknown key");
  EXPECT_HAS(msg, "key 'outptu': unknown key (did you mean 'output'?)");
  EXPECT_HAS(msg, "4 errors in " + path_);

  // A key of the other contact law is unknown to this one.
  const std::string t2 = kSimulation + kStone + "normal_stiffness = 1.0e5\n" + kSphere;
  EXPECT_HAS(error_of(t2), where(line_of(t2, "normal_stiffness"), "interaction[0].normal_stiffness") + ": unknown key");

  const std::string t3 =
      kSimulation + scene_text("parts/stone", {{"\"hertz_mindlin\"", "\"hertz_mindlinn\""}}) + kSphere;
  const std::string m3 = error_of(t3);
  EXPECT_HAS(m3, where(line_of(t3, "hertz_mindlinn"), "interaction[0].model") + ": \"hertz_mindlinn\" is not one of ");
  EXPECT_HAS(m3, "\"linear\"");
  EXPECT_HAS(m3, "(did you mean \"hertz_mindlin\"?)");
}

TEST_F(SceneTest, UnknownMaterialName) {
  const std::string text = kSimulation + kMaterials + scene_text("parts/unknown_materials");
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, where(line_of(text, "\"ston\""), "sphere[0].material") +
                      ": no [[material]] named \"ston\" (did you mean \"stone\"?)");
  EXPECT_HAS(msg, where(line_of(text, "\"granite\""), "wall[0].material") + ": no [[material]] named \"granite\"");
  EXPECT_HAS(msg,
             where(line_of(text, "\"rubber\""), "interaction[2].materials") + ": no [[material]] named \"rubber\"");
}

TEST_F(SceneTest, MissingInteractionForPairsThatCanMeet) {
  // Particles of two materials and a wall of a third: every pair that can meet needs an [[interaction]].
  const std::string steel = scene_text("parts/steel");  // cut before its interaction: the steel alone
  const std::string text = kSimulation + kStone + steel.substr(0, steel.find("\n[[interaction]]")) + R"(
[[material]]
name = "binder"
density = 1000.0
youngs_modulus = 1.0e6
poisson_ratio = 0.4
)" + kSphere + R"(
[[sphere]]
material = "binder"
radius = 0.002
position = [0.1, 0.0, 0.0]
)" + kFloor;
  const std::string msg = error_of(text);
  // A whole-scene check, made once every table is read: it names the file and the key, and the pairs.
  EXPECT_HAS(msg, path_ + ": key 'interaction': no [[interaction]] for particles \"stone\" - particles \"binder\"");
  EXPECT_HAS(msg, "no [[interaction]] for particles \"binder\" - particles \"binder\"");
  EXPECT_HAS(msg, "no [[interaction]] for particles \"stone\" - wall \"floor\" (material \"steel\")");
  EXPECT_HAS(msg, "no [[interaction]] for particles \"binder\" - wall \"floor\" (material \"steel\")");
  EXPECT_EQ(msg.find("particles \"stone\" - particles \"stone\""), std::string::npos);
  EXPECT_EQ(msg.find("\"steel\" - particles"), std::string::npos);  // walls never meet walls
}

TEST_F(SceneTest, DuplicateMaterialAndInteraction) {
  const std::string text = kSimulation + kMaterials + R"(
[[material]]
name = "stone"
density = 2000.0
youngs_modulus = 1.0e7
poisson_ratio = 0.2

[[interaction]]
materials = ["steel", "stone"]
model = "hertz_mindlin"
restitution = 0.5
friction = 0.5
)" + kSphere;
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, where(line_of(text, "name = \"stone\"", 2), "material[2].name") +
                      ": a material named \"stone\" is already defined");
  EXPECT_HAS(msg, where(line_of(text, "[\"steel\", \"stone\"]"), "interaction[2].materials") +
                      ": the pair \"steel\" - \"stone\" already has an interaction");
}

TEST_F(SceneTest, FixedDtAboveTheCriticalOne) {
  const Scene ok = load(kSimulation + kMaterials + kSphere + kFloor);
  const std::string text = "[simulation]\nduration = 0.01\ndt = 0.001\n" + kMaterials + kSphere + kFloor;
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, where(3, "simulation.dt") + ": 0.001 s is above the critical time step");
  EXPECT_HAS(msg, fmt::format("{:.6g} s", ok.dt_critical));
  EXPECT_HAS(msg, fmt::format("at most {:.6g} s", 0.2 * ok.dt_critical));
  // Just above the critical value is refused as well.
  EXPECT_HAS(error_of(fmt::format("[simulation]\nduration = 0.01\ndt = {:.17g}\n", ok.dt_critical * 1.0001) +
                      kMaterials + kSphere + kFloor),
             "above the critical time step");
}

TEST_F(SceneTest, SeveralErrorsAreReportedTogether) {
  const std::string text =
      kSimulation +
      scene_text("parts/stone", {{"poisson_ratio = 0.25", "poisson_ratio = 0.7"},
                                 {"model = \"hertz_mindlin\"", "model = \"linear\"\nnormal_stiffness = 1.0e5"}}) +
      R"(
[[sphere]]
material = "stone"
radius = -1.0
position = [0.0, 0.0, 0.0]
spin = 3.0
)";
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, where(line_of(text, "poisson_ratio = 0.7"), "material[0].poisson_ratio"));
  EXPECT_HAS(msg, where(line_of(text, "radius = -1.0"), "sphere[0].radius"));
  EXPECT_HAS(msg, where(line_of(text, "spin = 3.0"), "sphere[0].spin") + ": unknown key");
  EXPECT_HAS(msg, "3 errors in " + path_);
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 3) << msg;  // one line per error, then the count
}

TEST_F(SceneTest, ParseErrorsAndMissingFiles) {
  const std::string text = kSimulation + "[[material]]\nname = \"stone\ndensity = 2650.0\n";
  const std::string msg = error_of(text);
  EXPECT_HAS(msg, fmt::format("{}:{}:", path_, line_of(text, "name = \"stone")));
  try {
    load_scene((dir_ / "nope.toml").string());
    ADD_FAILURE() << "a missing scene file loaded";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), (dir_ / "nope.toml").string() + ": cannot open the scene file");
  }
}

TEST_F(SceneTest, WholeSceneChecks) {
  const std::string msg = error_of(kSimulation + kMaterials);
  EXPECT_HAS(msg, path_ + ": the scene has no particles");
  const std::string text = kSimulation + "[output]\nparticle_ids = [0, 5]\n" + kMaterials + kSphere;
  EXPECT_HAS(error_of(text),
             where(line_of(text, "particle_ids"), "output.particle_ids") + ": no particle with id 5 (the scene has 1)");
  const std::string t2 = kSimulation + "[output]\nparticle_ids = [0.5]\n" + kMaterials + kSphere;
  EXPECT_HAS(error_of(t2), where(line_of(t2, "particle_ids"), "output.particle_ids") + ": ids are whole numbers");
}

// ---- --set overrides ------------------------------------------------------------------------------------------------

const std::string kOverrideScene = kSimulation + kMaterials + R"(
[[interaction]]
materials = ["steel", "steel"]
model = "linear"
normal_stiffness = 1.0e6
restitution = 0.5
friction = 0.5
)" + kSphere + kFloor;

TEST_F(SceneTest, OverridesSetNumbersStringsAndNewKeys) {
  const Scene s = load(kOverrideScene, {"simulation.duration=0.5", "sphere[0].radius=0.003", "sphere[0].material=steel",
                                        "wall[0].name=\"ground\"", "simulation.neighbor=brute", "output.vtk_every=0.01",
                                        "sphere[0].position=[0.1, 0.2, 0.3]", "simulation.dt=1e-7"});
  EXPECT_DOUBLE_EQ(s.duration, 0.5);
  EXPECT_DOUBLE_EQ(s.world.particles.radius[0], 0.003);
  EXPECT_EQ(s.world.particles.material[0], 1);
  EXPECT_DOUBLE_EQ(s.world.particles.mass[0], 7800.0 * 4.0 / 3.0 * kPi * 0.003 * 0.003 * 0.003);
  EXPECT_EQ(s.world.particles.x[0], Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(s.world.walls[0].name, "ground");
  EXPECT_EQ(s.world.settings.neighbor, pavedem::NeighborMethod::Brute);
  EXPECT_DOUBLE_EQ(s.output.vtk_every, 0.01);  // [output] did not exist: created
  EXPECT_FALSE(s.dt_auto);
  EXPECT_DOUBLE_EQ(s.dt, 1e-7);
  // A table given once may be named without an index.
  const Scene t = load(kOverrideScene, {"sphere.radius=0.004", "wall.normal=[0, 0, 2]"});
  EXPECT_DOUBLE_EQ(t.world.particles.radius[0], 0.004);
  EXPECT_EQ(t.world.walls[0].axis0, Vec3::UnitZ());
}

TEST_F(SceneTest, BadOverridesFailClearly) {
  auto err = [&](const std::string& o) { return error_of(kOverrideScene, {o}); };
  EXPECT_HAS(err("sphere[3].radius=0.1"), "--set 'sphere[3].radius=0.1': the scene has no sphere[3]");
  EXPECT_HAS(err("fill[0].count=3"), "the scene has no fill[0]");
  EXPECT_HAS(err("sphere[x].radius=0.1"), "'x' is not an index");
  EXPECT_HAS(err("sphere[0.radius=0.1"), "unclosed '['");
  EXPECT_HAS(err("simulation.duration"), "--set 'simulation.duration': expected key=value");
  EXPECT_HAS(err("=3"), "expected key=value");
  EXPECT_HAS(err("simulation.duration.x=1"), "'duration' is not a table");
  // A value of the wrong kind or range is reported like one in the file, under the same key.
  EXPECT_HAS(err("sphere[0].radius=-0.003"), "key 'sphere[0].radius': expected a number > 0, got -0.003");
  EXPECT_HAS(err("simulation.duration=soon"), "key 'simulation.duration': expected a number > 0, got a string");
  EXPECT_HAS(err("simulation.duraton=1"), "key 'simulation.duraton': unknown key (did you mean 'duration'?)");
  // Two spheres: an index is needed.
  const std::string two = kOverrideScene + kSphere;
  EXPECT_HAS(error_of(two, {"sphere.radius=0.004"}), "give an index");
}

}  // namespace
