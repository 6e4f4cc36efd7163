// The paver (scenarios/paver): its particle factory fills a box without overlap and meets the gradation by mass,
// the same spheres for the same seed; a short run lays a mat behind the screed, the tools travelling at the paving
// speed and the factory inserting at the paving rate, with paver.csv and mat.csv as documented; a run stopped and
// resumed is bit for bit the run never stopped; bad paver tables are refused naming their keys.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pavedem/io/run.hpp"
#include "pavedem/io/scene.hpp"
#include "pavedem/scenarios/paver/factory.hpp"
#include "util.hpp"

using namespace pavedem;
using namespace pavedem::test;
namespace fs = std::filesystem;

namespace {

FactorySettings two_classes() {
  FactorySettings f;
  f.classes = {SizeClass{5e-3, 6.3e-3, 0.5, false}, SizeClass{4e-3, 5e-3, 0.5, false}};
  f.material = 0;
  f.lo = Vec3(0.0, 0.0, 0.0);
  f.hi = Vec3(0.06, 0.06, 0.06);
  return f;
}

World box_world() {
  World w;
  add_material(w, "stone", 2650, 1e8, 0.25);
  hertz_everywhere(w, 0.3, 0.5);
  w.settings.growing = true;
  open_box(w, 0.06);
  return w;
}

}  // namespace

TEST(Factory, FillsABoxWithoutOverlapMeetingTheGradationByMass) {
  World w = box_world();
  ParticleFactory f(two_classes(), 7);
  const double target = 0.05;  // kg: a solid fraction of about 0.09 in the box
  f.fill_box(w, target, Vec3::Zero(), Vec3(0.06, 0.06, 0.06), false, 50);
  const Particles& P = w.particles;
  ASSERT_EQ(P.size(), f.inserted());
  const double biggest = 2650 * kPi / 6.0 * std::pow(6.3e-3, 3);
  EXPECT_GE(f.inserted_mass(), target);
  EXPECT_LT(f.inserted_mass(), target + biggest);
  for (std::size_t c = 0; c < 2; ++c)
    EXPECT_LE(std::abs(f.class_mass()[c] - 0.5 * f.inserted_mass()), biggest) << "class " << c;
  for (std::size_t i = 0; i < P.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(P.x[i][k] - P.radius[i], 0.0);
      EXPECT_LE(P.x[i][k] + P.radius[i], 0.06);
    }
    for (std::size_t j = i + 1; j < P.size(); ++j)
      ASSERT_GE((P.x[i] - P.x[j]).norm(), P.radius[i] + P.radius[j]) << i << " " << j;
  }
  // The same seed, the same spheres; another seed, others.
  World again = box_world(), other = box_world();
  ParticleFactory g(two_classes(), 7), h(two_classes(), 8);
  g.fill_box(again, target, Vec3::Zero(), Vec3(0.06, 0.06, 0.06), false, 50);
  h.fill_box(other, target, Vec3::Zero(), Vec3(0.06, 0.06, 0.06), false, 50);
  ASSERT_EQ(again.particles.size(), P.size());
  EXPECT_EQ(std::memcmp(again.particles.x.data(), P.x.data(), P.size() * sizeof(Vec3)), 0);
  EXPECT_NE(other.particles.x[0], P.x[0]);
  // A box with no room left: the next sphere waits, counted.
  ParticleFactory full(two_classes(), 9);
  full.fill_box(w, 10.0, Vec3::Zero(), Vec3(0.012, 0.012, 0.012), false, 50);
  EXPECT_GE(full.waits(), 1u);
}

TEST(Paver, AShortRunLaysAMatAtThePavingRateWithItsFiles) {
  const fs::path dir = fresh_test_folder("paver");
  const std::string scene = write_file(dir, "paver.toml", scene_text("paver_tiny"));
  io::Scene s = io::load_scene(scene);
  io::RunOptions opt;
  opt.out_dir = (dir / "run").string();
  opt.handle_signals = false;
  io::run_scene(s, opt);
  const auto rows = read_csv(dir / "run" / "paver.csv");
  ASSERT_GT(rows.size(), 10u);
  const std::vector<std::string> header = {"time",
                                           "phase",
                                           "paver_position_m",
                                           "screed_vertical_n",
                                           "screed_traction_n",
                                           "tamper_vertical_n",
                                           "tamper_traction_n",
                                           "auger_vertical_n",
                                           "auger_traction_n",
                                           "screed_height_m",
                                           "screed_angle_deg",
                                           "inserted",
                                           "moving",
                                           "settled",
                                           "inserted_mass_kg",
                                           "tracked_combined_rad_s"};
  EXPECT_EQ(rows[0], header);
  const nlohmann::json sum = nlohmann::json::parse(slurp(dir / "run" / "summary.json"));
  const nlohmann::json& p = sum["paver"];
  EXPECT_EQ(p["phase"], "done");
  const double speed = 5.0 / 60.0, rate = p["mass_rate_kg_per_s"].get<double>();
  EXPECT_NEAR(rate, speed * 0.04 * 0.015 * 0.55 * 2650, 1e-12);
  // While paving, the tools travel at the speed and the factory keeps the rate (to a sphere's mass).
  double t_pave = -1.0, m_pave = 0.0;
  const double biggest = 2650 * kPi / 6.0 * std::pow(6.3e-3, 3);
  int paving = 0;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    if (rows[r][1] != "paving") continue;
    const double t = std::stod(rows[r][0]), x = std::stod(rows[r][2]), m = std::stod(rows[r][14]);
    if (t_pave < 0.0) t_pave = t - x / speed, m_pave = m - rate * (t - t_pave);
    EXPECT_NEAR(x, speed * (t - t_pave), 1e-9) << t;
    EXPECT_NEAR(m - m_pave, rate * (t - t_pave), 1.01 * biggest) << t;
    EXPECT_EQ(std::stoul(rows[r][11]), std::stoul(rows[r][12]) + std::stoul(rows[r][13]));
    ++paving;
  }
  EXPECT_GT(paving, 20);
  EXPECT_GE(p["paved_m"].get<double>(), 0.01);
  // mat.csv: one box per 10 mm behind the screed's trailing edge, a mat of spheres up to about the screed.
  const auto mat = read_csv(dir / "run" / "mat.csv");
  ASSERT_EQ(mat.size(), 2u);
  EXPECT_EQ(mat[0][0], "x_start_m");
  EXPECT_GT(std::stod(mat[1][2]), 0.004);
  EXPECT_LT(std::stod(mat[1][2]), 0.02);
  EXPECT_GT(std::stod(mat[1][4]), 0.2);
  EXPECT_LT(std::stod(mat[1][4]), 0.74);
  EXPECT_GT(std::stoul(mat[1][6]), 5u);
  // tracked.csv: the ten tracked particles at each row while paving; combined = |omega|, rotation = its integral,
  // never falling; paver.csv's mean combined is their mean.
  const auto tr = read_csv(dir / "run" / "tracked.csv");
  ASSERT_EQ(tr[0], (std::vector<std::string>{"time", "particle", "omega_x_rad_s", "omega_y_rad_s", "omega_z_rad_s",
                                             "combined_rad_s", "rotation_rad"}));
  ASSERT_EQ((tr.size() - 1) % 10, 0u);
  EXPECT_GE(tr.size() - 1, 10u * static_cast<std::size_t>(paving));
  std::map<std::string, double> last;
  for (std::size_t r = 1; r < tr.size(); ++r) {
    const double wx = std::stod(tr[r][2]), wy = std::stod(tr[r][3]), wz = std::stod(tr[r][4]);
    EXPECT_NEAR(std::stod(tr[r][5]), std::sqrt(wx * wx + wy * wy + wz * wz), 1e-6 * (1.0 + std::stod(tr[r][5])));
    const double rot = std::stod(tr[r][6]);
    EXPECT_GE(rot, last[tr[r][1]]);
    last[tr[r][1]] = rot;
  }
  EXPECT_EQ(last.size(), 10u);
  EXPECT_EQ(p["tracked"].size(), 10u);
}

TEST(Paver, AStoppedAndResumedRunIsTheRunNeverStopped) {
  const fs::path dir = fresh_test_folder("paver_resume");
  const std::string scene = write_file(dir, "paver.toml", scene_text("paver_tiny"));
  io::RunOptions opt;
  opt.handle_signals = false;
  {
    io::Scene s = io::load_scene(scene);
    opt.out_dir = (dir / "whole").string();
    io::run_scene(s, opt);
  }
  {
    // Stopped while paving, with particles inserted since the scene was built, then resumed to the end.
    io::Scene s = io::load_scene(scene, {"simulation.duration=0.2"});
    opt.out_dir = (dir / "split").string();
    opt.checkpoint_sim = 0.05;
    io::run_scene(s, opt);
    io::RunOptions r;
    r.handle_signals = false;
    r.resume_overrides = {"simulation.duration=1"};
    io::resume_run((dir / "split").string(), r);
  }
  for (const char* f : {"paver.csv", "mat.csv", "tracked.csv", "energy.csv", "walls.csv"})
    EXPECT_EQ(slurp(dir / "whole" / f), slurp(dir / "split" / f)) << f;
}

TEST(Paver, BadPaverTablesAreRefusedNamingTheirKeys) {
  const fs::path dir = fresh_test_folder("paver_bad");
  auto error_of = [&](const std::vector<Replace>& r) {
    const std::string scene = write_file(dir, "paver.toml", scene_text("paver_tiny", r));
    try {
      io::load_scene(scene);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    ADD_FAILURE() << "loaded";
    return std::string();
  };
  const std::string low = error_of({{"screed_amplitude = 0.002", "screed_amplitude = 0.02"}});
  EXPECT_NE(low.find("key 'paver.screed_amplitude': the screed's trailing edge"), std::string::npos) << low;
  EXPECT_NE(low.find("would strike the base"), std::string::npos) << low;
  const std::string rate = error_of({{"speed = 5", "speed = 60"}, {"factory_height = 0.03", "factory_height = 0.007"}});
  EXPECT_NE(rate.find("key 'paver.factory_height': the factory's region"), std::string::npos) << rate;
  const std::string narrow = error_of({{"width = 0.04", "width = 0.005"}});
  EXPECT_NE(narrow.find("key 'paver.width': 0.005 m is smaller than the largest sphere"), std::string::npos) << narrow;
  const std::string fines = error_of({{"fines_cutoff_mm = 4.0", "fines_cutoff_mm = 4.0\nfines = \"mastic\""}});
  EXPECT_NE(fines.find("key 'mix.fines': \"mastic\": the paver lays the aggregate coarser"), std::string::npos)
      << fines;
}
