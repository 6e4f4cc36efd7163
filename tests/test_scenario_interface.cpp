// A scenario and a component that live only in the tests, registered at run time: the scene reader, the run loop,
// the checkpoints, the outputs and `pavedem analyze` handle them as they handle the built-in ones, with no line of
// theirs naming them. The scenario drops a sphere on a floor, starts the floor's vibration (a motion component it
// made, found by its handle) at the first touchdown, writes probe.csv, ends after `bounces` touchdowns and has an
// analysis of its own; the component ([contact_clock]) counts the steps in which the sphere touches the floor.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pavedem/core/files.hpp"
#include "pavedem/io/analyze.hpp"
#include "pavedem/io/run.hpp"
#include "pavedem/io/scene.hpp"
#include "pavedem/scenarios/registry.hpp"
#include "util.hpp"

namespace fs = std::filesystem;
using namespace pavedem;
using pavedem::test::slurp;

namespace {

class Probe final : public Scenario {
 public:
  int material = 0, bounces = 1;
  double radius = 0.005, height = 0.02;
  // State (checkpointed): touchdowns so far, whether the sphere touches now, when the vibration started.
  int touchdowns = 0;
  bool touching = false;
  double vibration_start = -1.0;
  bool event = false;  // this step's hook counted a touchdown (for the recorder)
  MotionHandle vibration;

  const char* name() const override { return "probe"; }
  void build(World& w, std::uint64_t) override {
    w.add_sphere(Vec3(0, 0, height), radius, material);
    Wall floor;
    floor.name = "floor";
    floor.material = material;
    MotionComponent m;
    m.kind = MotionComponent::Kind::Vibration;
    m.start = 1e300;  // started by the hook
    m.amplitude = 1e-4;
    m.frequency = 50.0;
    vibration = {w.walls.size(), floor.motion.components.size()};
    floor.motion.components.push_back(m);
    w.walls.push_back(floor);
  }
  double max_duration() const override { return 1.0; }
  void after_step(World& w) override {
    const Particles& P = w.particles;
    const bool now = P.x[0].z() - P.radius[0] < w.walls[0].point.z();
    event = now && !touching;
    if (event && ++touchdowns == 1) {
      vibration_start = w.time();
      vibration.in(w.walls).start = w.time();
    }
    touching = now;
  }
  bool finished() const override { return touchdowns >= bounces; }
  std::string status() const override { return "touchdowns " + std::to_string(touchdowns); }
  std::unique_ptr<Recorder> make_recorder(const std::string& dir, BinaryReader* resume) override;
  nlohmann::json summary(const World& w, double) const override {
    return {{"touchdowns", touchdowns}, {"vibration_start_s", vibration_start}, {"z_final_m", w.particles.x[0].z()}};
  }
  std::string describe(const World&) const override { return "  probe       a sphere dropped on a vibrating floor\n"; }
  void save(BinaryWriter& out) const override {
    out.put<std::int32_t>(touchdowns);
    out.put<std::uint8_t>(touching);
    out.put(vibration_start);
  }
  void restore(BinaryReader& in) override {
    touchdowns = in.get<std::int32_t>();
    touching = in.get<std::uint8_t>() != 0;
    in.get(vibration_start);
  }
};

class ProbeRecorder final : public Recorder {
 public:
  ProbeRecorder(const Probe& p, const std::string& dir, BinaryReader* resume) : p_(p) {
    const std::string path = dir + "/probe.csv";
    csv_ = resume ? CsvWriter::reopen(path, resume->get<std::uint64_t>()) : CsvWriter(path, "time,touchdown,z");
  }
  void after_step(const World& w) override {
    if (p_.event)
      csv_.write(std::to_string(w.time()) + "," + std::to_string(p_.touchdowns) + "," +
                 std::to_string(w.particles.x[0].z()) + "\n");
  }
  void save(BinaryWriter& out) override {
    csv_.flush();
    out.put<std::uint64_t>(csv_.size());
  }

 private:
  const Probe& p_;
  CsvWriter csv_;
};

std::unique_ptr<Recorder> Probe::make_recorder(const std::string& dir, BinaryReader* resume) {
  return std::make_unique<ProbeRecorder>(*this, dir, resume);
}

std::unique_ptr<Scenario> read_probe(config::Section& top, SceneContext& ctx) {
  auto p = std::make_unique<Probe>();
  auto s = top.sub("probe");
  p->material = material_ref(*s, "material", ctx.world);
  p->radius = s->required_number("radius", config::Range::positive());
  p->height = s->required_number("height", config::Range::positive());
  p->bounces = static_cast<int>(s->integer("bounces", config::Range::closed(1, 100)).value_or(1));
  s->finish();
  if (!top.diagnostics().empty()) return nullptr;
  return p;
}

/// The probe's analysis: its touchdowns from probe.csv (time of the first, how many) and the sphere as the particle
/// whose contact stress is computed.
void analyze_probe(RunAnalysis& ra) {
  const std::optional<Table> t = read_table(ra.run / "probe.csv");
  if (!t || !t->has("time") || t->rows == 0) {
    ra.warnings.push_back("probe.csv has no touchdown");
    return;
  }
  ra.result["probe"] = {{"touchdowns", t->rows}, {"first_touchdown_s", t->col.at("time").front()}};
  ra.stress_particles.push_back({0, "ball"});
}

/// Counts the steps in which the first particle touches the first wall; `every` > 1 counts only each every-th step.
class ContactClock final : public Component {
 public:
  int every = 1;
  std::uint64_t steps = 0, touching = 0;

  const char* name() const override { return "contact_clock"; }
  void open(Scenario&) override {}
  void open_files(const std::string&, BinaryReader*) override {}
  void after_step(World& w, Scenario&) override {
    if (++steps % static_cast<std::uint64_t>(every) != 0) return;
    const Particles& P = w.particles;
    if (P.x[0].z() - P.radius[0] < w.walls[0].point.z()) ++touching;
  }
  nlohmann::json summary() const override { return {{"touching_steps", touching}, {"steps", steps}}; }
  std::string describe() const override { return "  clock       counts the steps in contact\n"; }
  void save(BinaryWriter& out) const override {
    out.put<std::uint64_t>(steps);
    out.put<std::uint64_t>(touching);
  }
  void restore(BinaryReader& in) override {
    steps = in.get<std::uint64_t>();
    touching = in.get<std::uint64_t>();
  }
  void save_files(BinaryWriter&) override {}
};

std::unique_ptr<Component> read_contact_clock(config::Section& t, SceneContext&, Scenario* scenario, bool selected) {
  if (!selected) t.error("every", "[contact_clock] needs a [probe]");
  auto c = std::make_unique<ContactClock>();
  c->every = static_cast<int>(t.integer("every", config::Range::closed(1, 1000)).value_or(1));
  t.finish();
  return scenario ? std::move(c) : nullptr;
}

/// Its analysis: the time in contact, steps x dt (the run's dt from its summary).
void analyze_contact_clock(RunAnalysis& ra) {
  const nlohmann::json& c = ra.summary["contact_clock"];
  ra.result["contact_clock"] = {
      {"contact_seconds", c["touching_steps"].get<double>() * ra.summary["dt"].get<double>()}};
}

const bool registered = [] {
  register_scenario({"probe",
                     {"probe"},
                     "a sphere dropped on a vibrating floor (tests only)",
                     "probe",
                     &read_probe,
                     &analyze_probe,
                     {"probe.csv"}});
  register_component(
      {"contact_clock", "counts the steps in contact (tests only)", &read_contact_clock, &analyze_contact_clock, {}});
  return true;
}();

const std::string kScene = std::string(PAVEDEM_SOURCE_DIR) + "/tests/data/scenes/probe_drop.toml";

}  // namespace

TEST(ScenarioInterface, ARegisteredScenarioRunsWithItsHookRecorderAndSummary) {
  ASSERT_TRUE(registered);
  const fs::path dir = fs::temp_directory_path() / "pavedem_probe_run";
  fs::remove_all(dir);
  io::Scene scene = io::load_scene(kScene);
  ASSERT_TRUE(scene.scenario);
  EXPECT_NE(io::describe(scene).find("probe       a sphere dropped"), std::string::npos);
  io::RunOptions opt;
  opt.out_dir = dir.string();
  opt.handle_signals = false;
  io::run_scene(scene, opt);
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "summary.json"));
  EXPECT_EQ(j["scenario"], "probe");
  EXPECT_EQ(j["probe"]["touchdowns"], 4);  // the run ended at the 4th touchdown, before its 0.4 s
  EXPECT_LT(j["simulated_seconds"].get<double>(), 0.4);
  // A drop from h - r = 15 mm first touches down at t = sqrt(2 (h - r) / g), within a step.
  const double t1 = std::sqrt(2.0 * 0.015 / 9.81);
  EXPECT_NEAR(j["probe"]["vibration_start_s"].get<double>(), t1, 4e-6);
  std::istringstream rows(slurp(dir / "probe.csv"));
  std::string line;
  int n = 0;
  while (std::getline(rows, line)) ++n;
  EXPECT_EQ(n, 1 + 4);  // header and one row per touchdown
  fs::remove_all(dir);
}

TEST(ScenarioInterface, ACheckpointedScenarioResumesBitForBit) {
  ASSERT_TRUE(registered);
  const fs::path whole = fs::temp_directory_path() / "pavedem_probe_whole";
  const fs::path split = fs::temp_directory_path() / "pavedem_probe_split";
  fs::remove_all(whole), fs::remove_all(split);
  io::RunOptions opt;
  opt.handle_signals = false;
  {
    io::Scene scene = io::load_scene(kScene);
    opt.out_dir = whole.string();
    io::run_scene(scene, opt);
  }
  {
    // Stopped after the first touchdown (and the vibration's start), then resumed to the end.
    io::Scene scene = io::load_scene(kScene, {"simulation.duration=0.08"});
    opt.out_dir = split.string();
    opt.checkpoint_sim = 0.02;
    io::run_scene(scene, opt);
    ASSERT_TRUE(fs::exists(split / "checkpoint.bin"));
    io::RunOptions r;
    r.handle_signals = false;
    r.resume_overrides = {"simulation.duration=0.4"};
    io::resume_run(split.string(), r);
  }
  for (const char* f : {"probe.csv", "energy.csv", "walls.csv", "particles.csv"})
    EXPECT_EQ(slurp(whole / f), slurp(split / f)) << f;
  const nlohmann::json a = nlohmann::json::parse(slurp(whole / "summary.json"));
  const nlohmann::json b = nlohmann::json::parse(slurp(split / "summary.json"));
  EXPECT_EQ(a["probe"], b["probe"]);
  EXPECT_EQ(a["steps"], b["steps"]);
  fs::remove_all(whole), fs::remove_all(split);
}

TEST(ScenarioInterface, TheScenariosAnalysisRunsInAnalyzeAndFindsARunWithoutItsSummary) {
  ASSERT_TRUE(registered);
  const fs::path dir = fs::temp_directory_path() / "pavedem_probe_analyze";
  fs::remove_all(dir);
  io::Scene scene = io::load_scene(kScene);
  io::RunOptions opt;
  opt.out_dir = dir.string();
  opt.handle_signals = false;
  io::run_scene(scene, opt);
  const double t1 = std::sqrt(2.0 * 0.015 / 9.81);
  for (bool with_summary : {true, false}) {
    // Without summary.json (a run stopped early), the scenario is told by its first file, probe.csv.
    if (!with_summary) fs::remove(dir / "summary.json");
    fs::remove(dir / "analysis.json");
    AnalyzeOptions a;
    a.run_dir = dir.string();
    a.plots = false;
    io::analyze(a);
    const nlohmann::json j = nlohmann::json::parse(slurp(dir / "analysis.json"));
    ASSERT_TRUE(j.contains("probe")) << with_summary;
    EXPECT_EQ(j["probe"]["touchdowns"], 4);
    EXPECT_NEAR(j["probe"]["first_touchdown_s"].get<double>(), t1, 1e-5);  // probe.csv rounds to 1 us
    EXPECT_FALSE(j.contains("volumetrics"));                               // not a gyratory run
  }
  fs::remove_all(dir);
}

TEST(ScenarioInterface, ARegisteredComponentIsReadRunCheckpointedAndAnalysed) {
  ASSERT_TRUE(registered);
  const fs::path whole = fs::temp_directory_path() / "pavedem_clock_whole";
  const fs::path split = fs::temp_directory_path() / "pavedem_clock_split";
  fs::remove_all(whole), fs::remove_all(split);
  io::RunOptions opt;
  opt.handle_signals = false;
  {
    io::Scene scene = io::load_scene(kScene, {"contact_clock.every=1"});
    ASSERT_EQ(scene.scenario->components.size(), 1u);
    opt.out_dir = whole.string();
    io::run_scene(scene, opt);
  }
  {
    io::Scene scene = io::load_scene(kScene, {"contact_clock.every=1", "simulation.duration=0.08"});
    opt.out_dir = split.string();
    opt.checkpoint_sim = 0.02;
    io::run_scene(scene, opt);
    io::RunOptions r;
    r.handle_signals = false;
    r.resume_overrides = {"simulation.duration=0.4"};
    io::resume_run(split.string(), r);
  }
  const nlohmann::json a = nlohmann::json::parse(slurp(whole / "summary.json"));
  const nlohmann::json b = nlohmann::json::parse(slurp(split / "summary.json"));
  ASSERT_TRUE(a.contains("contact_clock"));
  EXPECT_EQ(a["contact_clock"]["steps"], a["steps"]);  // it acted after every step of the run
  EXPECT_EQ(a["contact_clock"], b["contact_clock"]);   // its state went through the checkpoint
  // The run ends at the step of the 4th touchdown: three whole contacts. A sphere on a wall of its own material
  // touches for the Hertz time t_c = 2.87 (m^2 / (R E*^2 v))^(1/5) (docs/validation.md, impact tests), at the
  // impact speeds v0 = sqrt(2 g (h - r)), e v0, e^2 v0 (e = 0.8); damping and the floor's vibration (at most
  // 2 pi 50 Hz x 0.1 mm = 0.03 m/s against 0.54 m/s) change that by some per cent: 15 % is allowed.
  const double E = 1e8, nu = 0.25, r = 0.005, m = 2500.0 * 4.0 / 3.0 * M_PI * r * r * r;
  const double e_star = E / (2.0 * (1.0 - nu * nu)), v0 = std::sqrt(2.0 * 9.81 * 0.015);
  auto t_c = [&](double v) { return 2.87 * std::pow(m * m / (r * e_star * e_star * v), 0.2); };
  const double expected = t_c(v0) + t_c(0.8 * v0) + t_c(0.64 * v0);
  const auto touching = a["contact_clock"]["touching_steps"].get<std::uint64_t>();
  const double dt = a["dt"].get<double>();
  EXPECT_NEAR(touching * dt, expected, 0.15 * expected);
  AnalyzeOptions o;
  o.run_dir = whole.string();
  o.plots = false;
  io::analyze(o);
  const nlohmann::json j = nlohmann::json::parse(slurp(whole / "analysis.json"));
  EXPECT_DOUBLE_EQ(j["contact_clock"]["contact_seconds"].get<double>(), touching * dt);
  fs::remove_all(whole), fs::remove_all(split);
}

TEST(ScenarioInterface, ARegisteredComponentsTableIsCheckedLikeAnyOther) {
  ASSERT_TRUE(registered);
  try {
    io::load_scene(kScene, {"contact_clock.every=0"});
    FAIL() << "every = 0 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("contact_clock.every"), std::string::npos) << e.what();
  }
  try {
    io::load_scene(kScene, {"contact_clock.evrey=2"});
    FAIL() << "an unknown key was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("evrey"), std::string::npos) << e.what();
  }
}
