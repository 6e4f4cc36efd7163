// The gyratory compactor: the mould's gyration motion against its definition, and a small specimen run
// through the command's run loop (files, trends, thread-count independence).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include "pavedem/io/analyze.hpp"
#include "pavedem/io/run.hpp"
#include "pavedem/io/scene.hpp"
#include "pavedem/scenarios/gyratory/compactor.hpp"
#include "util.hpp"

namespace {

using namespace pavedem;
using pavedem::test::read_csv;
using pavedem::test::slurp;
namespace fs = std::filesystem;

Wall gyrating_mould(double ramp) {
  Wall w;
  w.shape = WallShape::Cylinder;
  w.point0 = w.point = Vec3(0.0, 0.0, -0.01);
  w.axis0 = w.axis = Vec3::UnitZ();
  w.radius = 0.05;
  w.height = 0.2;
  MotionComponent g;
  g.kind = MotionComponent::Kind::Gyration;
  g.start = 0.1;
  g.pivot = Vec3(0.0, 0.0, 0.06);
  g.angle = 1.25 * kPi / 180.0;
  g.angular_velocity = 2.0 * kPi * 4.0;  // 4 gyrations per second
  g.ramp = ramp;
  w.motion.components.push_back(g);
  return w;
}

/// World position at time t of the wall's material point that was at p0 at t = 0.
Vec3 material_point(Wall& w, const Vec3& p0, double t) {
  w.update_pose(t);
  return w.point + w.orientation * (p0 - w.point0);
}

TEST(Gyration, AxisTracesTheConeAndPlatesStayOutOfIt) {
  Wall w = gyrating_mould(0.0);
  w.update_pose(0.05);  // before the start: upright
  EXPECT_NEAR((w.axis - Vec3::UnitZ()).norm(), 0.0, 1e-15);
  for (double t : {0.1, 0.13, 0.2, 0.31, 0.37}) {
    w.update_pose(t);
    EXPECT_NEAR(std::acos(w.axis.z()), 1.25 * kPi / 180.0, 1e-12) << t;
    // Tilted towards azimuth phi = Omega tau about +z, starting along u x ... : the azimuth advances at Omega.
    const double phi = 2.0 * kPi * 4.0 * (t - 0.1);
    const Vec3 u = Vec3::UnitZ().unitOrthogonal(), b = Vec3::UnitZ().cross(u);
    const Vec3 tilt0 = Eigen::AngleAxisd(1.25 * kPi / 180.0, b) * Vec3::UnitZ();
    const Vec3 expect = Eigen::AngleAxisd(phi, Vec3::UnitZ()) * tilt0;
    EXPECT_NEAR((w.axis - expect).norm(), 0.0, 1e-12) << t;
  }
  // One gyration later the pose repeats, and the pivot never moves.
  const Vec3 p0(0.03, -0.02, 0.11), pivot(0.0, 0.0, 0.06);
  EXPECT_NEAR((material_point(w, p0, 0.2) - material_point(w, p0, 0.45)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((material_point(w, pivot, 0.33) - pivot).norm(), 0.0, 1e-15);
}

TEST(Gyration, WallVelocityIsTheRigidVelocityOfEachPoint) {
  // The velocity the contact law sees (velocity_at) must be the time derivative of the wall's material points,
  // during the angle ramp and after it: friction on the mould depends on it.
  for (double ramp : {0.0, 0.25}) {
    Wall w = gyrating_mould(ramp);
    const double h = 1e-6;
    for (double t : {0.12, 0.2, 0.34, 0.5}) {
      for (const Vec3& p0 : {Vec3(0.05, 0.0, 0.0), Vec3(0.0, -0.05, 0.15), Vec3(0.035, 0.035, 0.07)}) {
        const Vec3 fd = (material_point(w, p0, t + h) - material_point(w, p0, t - h)) / (2.0 * h);
        const Vec3 x = material_point(w, p0, t);
        const Vec3 v = w.velocity_at(x);
        EXPECT_NEAR((v - fd).norm(), 0.0, 1e-7 * (1.0 + fd.norm())) << "ramp " << ramp << " t " << t;
      }
      // No spin about the mould's own axis beyond the precession's geometric Omega (cos theta - 1).
      w.update_pose(t);
      const double theta = 1.25 * kPi / 180.0 * (ramp > 0.0 ? std::min(1.0, (t - 0.1) / ramp) : 1.0);
      EXPECT_NEAR(w.omega.dot(w.axis), 2.0 * kPi * 4.0 * (std::cos(theta) - 1.0), 1e-12);
      EXPECT_LT(w.omega.norm(), 2.0 * kPi * 4.0 * 1.25 * kPi / 180.0 * 1.01 + (ramp > 0.0 ? 0.1 : 0.0));
    }
  }
}

TEST(Gyration, FollowingPlateStaysOnTheMouldAxisWithItsRigidVelocity) {
  // A plate inside the gyrating mould (MotionComponent::Kind::Follow) is carried sideways so that its point stays
  // on the mould's tilted axis at its height, also while a servo (here a steady descent) moves it, during the angle
  // ramp and after it; its velocity is the time derivative of its point (friction on the plate depends on it), and
  // it neither turns nor tilts.
  for (double ramp : {0.0, 0.25}) {
    Wall mould = gyrating_mould(ramp);
    Wall plate;
    plate.shape = WallShape::Plane;
    plate.point0 = plate.point = Vec3(0.0, 0.0, 0.13);
    plate.axis0 = plate.axis = -Vec3::UnitZ();
    MotionComponent down;
    down.kind = MotionComponent::Kind::Velocity;
    down.velocity = Vec3(0.0, 0.0, -0.02);
    plate.motion.components.push_back(down);
    MotionComponent follow = mould.motion.components[0];
    follow.kind = MotionComponent::Kind::Follow;
    plate.motion.components.push_back(follow);
    const double h = 1e-6;
    for (double t : {0.05, 0.12, 0.2, 0.34, 0.5}) {
      mould.update_pose(t);
      plate.update_pose(t);
      const Vec3 pivot(0.0, 0.0, 0.06);
      const double z = 0.13 - 0.02 * t;
      EXPECT_NEAR(plate.point.z(), z, 1e-15) << t;
      const Vec3 on_axis = pivot + mould.axis * ((z - pivot.z()) / mould.axis.z());
      EXPECT_NEAR((plate.point - on_axis).norm(), 0.0, 1e-15) << "ramp " << ramp << " t " << t;
      // Off the vertical by (z - z_pivot) tan(theta), theta ramped.
      const double theta = t < 0.1 ? 0.0 : 1.25 * kPi / 180.0 * (ramp > 0.0 ? std::min(1.0, (t - 0.1) / ramp) : 1.0);
      EXPECT_NEAR(std::hypot(plate.point.x(), plate.point.y()), (z - pivot.z()) * std::tan(theta), 1e-15) << t;
      const Vec3 fd =
          (material_point(plate, Vec3::Zero(), t + h) - material_point(plate, Vec3::Zero(), t - h)) / (2.0 * h);
      plate.update_pose(t);
      EXPECT_NEAR((plate.velocity - fd).norm(), 0.0, 1e-7 * (1.0 + fd.norm())) << "ramp " << ramp << " t " << t;
      EXPECT_EQ(plate.omega, Vec3::Zero());
      EXPECT_EQ(plate.axis, -Vec3::UnitZ());
    }
  }
}

// ---- a small specimen through the run loop ----------------------------------------------------------------------

// The small gyratory specimen of tests/data/scenes/, gyrated 4 times, with layer profiles and snapshots before and
// after.
const std::string kScene =
    test::scene_text("small_gyratory_specimen", {{"speed_up = 16", "angle_deg = 1.25\nspeed_up = 16"},
                                                 {"gyrations = 10", "gyrations = 4"},
                                                 {"vtk_at = [0, 10]", "layers_at = [-1, 0, 4]\nvtk_at = [-1, 4]"}});

/// Runs the small specimen (or the scene `text`) into a fresh temporary folder and returns it.
fs::path run_small(const std::string& name, int threads, const std::vector<std::string>& overrides = {},
                   const std::string& text = kScene) {
  const fs::path dir = fs::temp_directory_path() / ("pavedem_gyr_" + name + std::to_string(::getpid()));
  io::Scene scene = io::load_scene("small.toml", overrides, &text);
  io::RunOptions opt;
  opt.out_dir = dir.string();
  opt.threads = threads;
  opt.handle_signals = false;
  io::run_scene(scene, opt);
  return dir;
}

TEST(Gyratory, SmallSpecimenCompactsAndWritesItsFiles) {
  const fs::path dir = run_small("a", 1);
  const auto g = read_csv(dir / "gyrations.csv");
  ASSERT_EQ(g.size(), 6u);  // header and gyrations 0..4
  EXPECT_EQ(g[0][0], "gyration");
  EXPECT_EQ(g[0][3], "air_voids_percent");
  double h0 = std::stod(g[1][1]), h4 = std::stod(g[5][1]);
  EXPECT_LT(h4, h0);  // the specimen got shorter
  EXPECT_GT(std::stod(g[5][2]), std::stod(g[1][2]));
  for (std::size_t k = 2; k < g.size(); ++k) EXPECT_NEAR(std::stod(g[k][4]), 600.0, 90.0) << "pressure held";
  // Coarse aggregate only: Chen, Huang and Shu's estimate; %Gmm + air voids = 100.
  EXPECT_NEAR(std::stod(g[5][2]) + std::stod(g[5][3]), 100.0, 1e-6);
  const std::string summary = slurp(dir / "summary.json");
  EXPECT_NE(summary.find("\"volumetric_method\": \"coarse_estimate\""), std::string::npos);
  EXPECT_NE(summary.find("\"N_des\""), std::string::npos);
  EXPECT_NE(summary.find("\"density_scaling\": 1.0"), std::string::npos);
  EXPECT_NE(summary.find("\"inertial_number\""), std::string::npos);
  const auto layers = read_csv(dir / "layers.csv");
  ASSERT_EQ(layers.size(), 1u + 3u * 8u);
  double mean_settled = 0.0, mean_g0 = 0.0;
  for (std::size_t k = 1; k < layers.size(); ++k) {
    const double pf = std::stod(layers[k][3]);
    EXPECT_GE(pf, 0.0);
    EXPECT_LT(pf, 0.8);
    // Layers of the settled specimen first (gyration -1, up to the top of its highest particle), then of gyration 0.
    EXPECT_EQ(layers[k][0], k <= 8 ? "-1" : k <= 16 ? "0" : "4");
    if (k <= 8)
      mean_settled += pf / 8.0;
    else if (k <= 16)
      mean_g0 += pf / 8.0;
  }
  // Layer heights: the settled specimen is taller than the loaded one, and loading packs it closer.
  EXPECT_GT(std::stod(layers[8][2]), std::stod(layers[16][2]));
  EXPECT_LT(mean_settled, mean_g0);
  EXPECT_GT(mean_settled, 0.4);
  EXPECT_TRUE(fs::exists(dir / "gyration_settled.vtp"));
  EXPECT_TRUE(fs::exists(dir / "contacts_gsettled.csv"));
  EXPECT_NE(slurp(dir / "gyrations.pvd").find("timestep=\"-1\" group=\"\" part=\"0\" file=\"gyration_settled.vtp\""),
            std::string::npos)
      << slurp(dir / "gyrations.pvd");
  const auto s = read_csv(dir / "sensors.csv");
  ASSERT_GT(s.size(), 10u);
  EXPECT_EQ(s[0].size(), 14u);
  EXPECT_EQ(s[0][13], "stress_z_kpa");
  // Lab time advances by 1 / rate.
  EXPECT_NEAR(std::stod(s[2][0]) - std::stod(s[1][0]), 1.0 / 50.0, 1e-3);
  // Under 600 kPa the sensor carries load by the end.
  EXPECT_GT(std::stod(s.back()[13]), 50.0);
  EXPECT_TRUE(fs::exists(dir / "gyration_000004.vtp"));
  EXPECT_TRUE(fs::exists(dir / "gyrations.pvd"));
  // The plates are carried with the mould's axis (plates = "follow"): at the end both lie on the tilted axis
  // through the pivot (the top plate's height at the start of gyrating), so their sideways offsets differ by the
  // height between them times tan(angle); the mould's axis at the top plate's height is off the vertical too.
  {
    const auto w = read_csv(dir / "walls.csv");
    std::vector<std::string> bottom, top;
    for (const auto& r : w)
      if (r[1] == "bottom")
        bottom = r;
      else if (r[1] == "top")
        top = r;
    ASSERT_FALSE(bottom.empty());
    ASSERT_FALSE(top.empty());
    ASSERT_EQ(bottom[0], top[0]) << "the same time";
    const double rb = std::hypot(std::stod(bottom[5]), std::stod(bottom[6]));
    const double rt = std::hypot(std::stod(top[5]), std::stod(top[6]));
    const double h = std::stod(top[7]) - std::stod(bottom[7]);
    EXPECT_NEAR(rb - rt, h * std::tan(1.25 * kPi / 180.0), 1e-8);
    EXPECT_GT(rb, 0.9 * h * std::tan(1.25 * kPi / 180.0));
  }
  // Thread count does not change the files.
  const fs::path two = run_small("b", 2);
  for (const char* f : {"gyrations.csv", "layers.csv", "sensors.csv", "walls.csv"})
    EXPECT_EQ(slurp(dir / f), slurp(two / f)) << f;
  fs::remove_all(dir);
  fs::remove_all(two);
}

TEST(Gyratory, CoarseEstimateAboveOneHundredWarns) {
  // The small specimen with 60 % of its aggregate below the 4.75 mm cut-off: fines and binder are
  // 0.6 / 0.4 + (0.05 / 0.95 / 0.4) (2.65 / 1.03) = 1.84 of the coarse volume, so the estimate reads 100 %Gmm at a
  // coarse packing of 35 %, which the compacted stones exceed: the summary and the end-of-run analysis say so.
  // The shipped small specimen (15 % fines) stays below 100 %Gmm and carries no warning.
  const fs::path dir = run_small("fines", 1, {"mix.passing_percent=[100, 90, 80, 60, 20]", "gyratory.gyrations=1"});
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "summary.json"))["gyratory"];
  const double limit = 100.0 / (1.0 + 0.6 / 0.4 + 0.05 / (0.95 * 0.4) * 2.65 / 1.03);
  EXPECT_NEAR(j["coarse_estimate_limit_packing_percent"].get<double>(), limit, 1e-9);
  EXPECT_GT(j["gmm_percent_final"].get<double>(), 100.0);
  ASSERT_TRUE(j.contains("volumetric_warning"));
  EXPECT_NE(j["volumetric_warning"].get<std::string>().find("stone-on-stone"), std::string::npos);
  io::AnalyzeOptions a;
  a.run_dir = dir.string();
  a.plots = false;
  const io::AnalyzeResult r = io::analyze(a);
  EXPECT_TRUE(std::any_of(r.warnings.begin(), r.warnings.end(),
                          [](const std::string& w) { return w.find("negative \"air voids\"") != std::string::npos; }));
  fs::remove_all(dir);

  const fs::path plain = run_small("plain", 1, {"gyratory.gyrations=1"});
  const nlohmann::json k = nlohmann::json::parse(slurp(plain / "summary.json"))["gyratory"];
  EXPECT_LT(k["gmm_percent_final"].get<double>(), 100.0);
  EXPECT_FALSE(k.contains("volumetric_warning"));
  EXPECT_TRUE(k.contains("coarse_estimate_limit_packing_percent"));
  fs::remove_all(plain);
}

TEST(Gyratory, CoarseEstimateWithMasticBallsAgreesWithMassAndHeightWhenTheBallsAreTheWholeMortar) {
  // The small specimen without its sensor, its fines and binder as 4 mm mastic balls of their true volume and of the
  // mortar's own density. Read by mass and height, or by the coarse estimate (which takes the balls as part of the
  // fines and binder it adds in the mix's proportions): the same run (the method does not touch the mechanics, so the
  // heights are bit for bit the same), and the same reading up to what drawing whole stones leaves off the coarse
  // volume (half a stone per class at most; 0.11 % in this draw, 1 % allowed). The coarse estimate's reading is the
  // coarse packing over the packing at which it reads 100 %.
  const double fine = 0.15 * 0.95, binder = 0.05;  // of the mix's mass
  const double rho_mortar = (fine + binder) / (fine / 2650.0 + binder / 1030.0);
  auto run = [&](const std::string& name, const std::string& method) {
    const std::string sensor =
        "[[sensor]]\nname = \"s\"\ndiameter = 0.01\nmaterial = \"stone\"\ndepth = 0.5\nrate = 50";
    const std::string mortar = fmt::format(
        "[[material]]\nname = \"mortar\"\ndensity = {:.17g}\nyoungs_modulus = 2e8\npoisson_ratio = 0.35\n"
        "[[interaction]]\nmaterials = [\"stone\", \"mortar\"]\nmodel = \"hertz_mindlin\"\nrestitution = 0.2\n"
        "friction = 0.4\n[[interaction]]\nmaterials = [\"mortar\", \"mortar\"]\nmodel = \"hertz_mindlin\"\n"
        "restitution = 0.2\nfriction = 0.3\n[[interaction]]\nmaterials = [\"mortar\", \"steel\"]\n"
        "model = \"hertz_mindlin\"\nrestitution = 0.2\nfriction = 0.3\n[mix]",
        rho_mortar);
    const std::string text = test::scene_text(
        "small_gyratory_specimen",
        {{sensor, ""},
         {"[mix]", mortar},
         {"fines = \"omit\"", fmt::format("fines = \"mastic\"\nfines_material = \"mortar\"\nmastic_diameter = 0.004\n"
                                          "volumetric_method = \"{}\"",
                                          method)},
         {"gyrations = 10", "gyrations = 2"}});
    return run_small(name, 1, {}, text);
  };
  const fs::path by_mass = run("mass", "mass_height"), by_coarse = run("coarse", "coarse_estimate");
  const auto gm = read_csv(by_mass / "gyrations.csv"), gc = read_csv(by_coarse / "gyrations.csv");
  ASSERT_EQ(gm.size(), 4u);
  ASSERT_EQ(gc.size(), gm.size());
  const nlohmann::json sm = nlohmann::json::parse(slurp(by_mass / "summary.json"))["gyratory"];
  const nlohmann::json sc = nlohmann::json::parse(slurp(by_coarse / "summary.json"))["gyratory"];
  EXPECT_EQ(sm["volumetric_method"], "mass_height");
  EXPECT_EQ(sc["volumetric_method"], "coarse_estimate");
  EXPECT_NE(sc["volumetric_method_note"].get<std::string>().find("mastic balls"), std::string::npos);
  int balls = 0;
  for (const auto& [group, count] : sc["particles_per_class"].items())
    if (group.rfind("mastic", 0) == 0) balls += count.get<int>();
  EXPECT_GT(balls, 100);
  for (std::size_t k = 1; k < gm.size(); ++k) {
    EXPECT_EQ(gm[k][1], gc[k][1]) << "height at gyration " << gm[k][0];
    const double m = std::stod(gm[k][2]), c = std::stod(gc[k][2]);
    EXPECT_NEAR(c / m, 1.0, 0.01) << "gyration " << gm[k][0];
    EXPECT_GT(m, 50.0);
  }
  EXPECT_NEAR(sc["gmm_percent_final"].get<double>(),
              100.0 * sc["coarse_packing_percent_final"].get<double>() /
                  sc["coarse_estimate_limit_packing_percent"].get<double>(),
              1e-9);
  fs::remove_all(by_mass);
  fs::remove_all(by_coarse);
}

TEST(Gyratory, DensityScalingKeepsTheSpecimenAndSlowsItsOwnPhases) {
  // The same specimen, its inertia scaled x16: the same spheres and mass, four times the inertial number, and the
  // phases timed by the particles' own motion (settling, taking up the load) four times longer; the gyration keeps
  // the machine's frequency.
  const std::string text = kScene;
  const io::Scene a = io::load_scene("small.toml", {}, &text);
  const io::Scene b = io::load_scene("small.toml", {"simulation.density_scaling=16"}, &text);
  const auto* pa = dynamic_cast<const GyratoryCompactor*>(a.scenario.get());
  const auto* pb = dynamic_cast<const GyratoryCompactor*>(b.scenario.get());
  ASSERT_TRUE(pa && pb);
  const GyratoryCompactor &ga = *pa, &gb = *pb;
  ASSERT_EQ(a.world.particles.size(), b.world.particles.size());
  EXPECT_NEAR(gb.specimen_mass / ga.specimen_mass, 1.0, 1e-12);
  for (std::size_t p = 0; p < a.world.particles.size(); ++p) ASSERT_EQ(a.world.particles.x[p], b.world.particles.x[p]);
  EXPECT_NEAR(gb.inertial_number(b.world) / ga.inertial_number(a.world), 4.0, 1e-12);
  EXPECT_GT(ga.inertial_number(a.world), 1e-5);
  EXPECT_LT(ga.inertial_number(a.world), 1e-2);
  EXPECT_DOUBLE_EQ(gb.settings.settle_max, 4.0 * ga.settings.settle_max);
  EXPECT_DOUBLE_EQ(gb.settings.settle_min, 4.0 * ga.settings.settle_min);
  EXPECT_DOUBLE_EQ(gb.settings.pressure_ramp, 4.0 * ga.settings.pressure_ramp);
  EXPECT_DOUBLE_EQ(gb.settings.load_max, 4.0 * ga.settings.load_max);
  EXPECT_DOUBLE_EQ(gb.settings.frequency(), ga.settings.frequency());
  EXPECT_NEAR(b.dt / a.dt, 4.0, 1e-12);
  EXPECT_NE(io::describe(b).find("inertial number"), std::string::npos);
}

TEST(Gyratory, PlatesFollowTheMouldUnlessFixed) {
  using K = MotionComponent::Kind;
  for (const char* plates : {"", "follow", "fixed"}) {
    std::string text = kScene;
    if (*plates) text.replace(text.find("[gyratory]\n"), 11, fmt::format("[gyratory]\nplates = \"{}\"\n", plates));
    const io::Scene scene = io::load_scene("small.toml", {}, &text);
    const bool follow = std::string(plates) != "fixed";
    int found = 0;
    for (const Wall& w : scene.world.walls) {
      if (w.name != "bottom" && w.name != "top") continue;
      const auto& m = w.motion.components;
      const bool has = std::any_of(m.begin(), m.end(), [](const MotionComponent& c) { return c.kind == K::Follow; });
      EXPECT_EQ(has, follow) << w.name << " plates=" << plates;
      // The servo (the top plate's) comes first, so the plate follows the mould at the height the servo gives.
      if (has) {
        EXPECT_EQ(m.back().kind, K::Follow) << w.name;
      }
      ++found;
    }
    EXPECT_EQ(found, 2);
  }
  std::string text = kScene;
  text.replace(text.find("[gyratory]\n"), 11, "[gyratory]\nplates = \"loose\"\n");
  try {
    io::load_scene("small.toml", {}, &text);
    ADD_FAILURE() << "plates = \"loose\" accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plates"), std::string::npos) << e.what();
  }
}

TEST(Gyratory, BadMixAndSensorsAreRefusedWithKeyAndReason) {
  auto error_of = [](const std::string& from, const std::string& to) {
    std::string text = kScene;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    try {
      io::load_scene("bad.toml", {}, &text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(loaded)");
  };
  std::string e = error_of("[100, 80, 40, 15, 5]", "[100, 80, 40, 45, 5]");
  EXPECT_NE(e.find("mix.passing_percent"), std::string::npos) << e;
  EXPECT_NE(e.find("passing rises"), std::string::npos) << e;
  e = error_of("sieves_mm = [12.5, 9.5, 6.3, 4.75, 2.36]\npassing_percent = [100, 80, 40, 15, 5]",
               "bins = [{ min_mm = 0, max_mm = 4.75, percent = 30 }, { min_mm = 4.75, max_mm = 12.5, percent = 60 }]");
  EXPECT_NE(e.find("mix.bins"), std::string::npos) << e;
  EXPECT_NE(e.find("sum to 90 %"), std::string::npos) << e;
  e = error_of("diameter = 0.01", "diameter = 0.05");
  EXPECT_NE(e.find("sensor[0].diameter"), std::string::npos) << e;
  EXPECT_NE(e.find("larger than the mould"), std::string::npos) << e;
  e = error_of("depth = 0.5", "position = [0.018, 0.0, 0.02]");
  EXPECT_NE(e.find("sensor[0].position"), std::string::npos) << e;
  EXPECT_NE(e.find("outside the mould"), std::string::npos) << e;
  e = error_of("mass = 0.08", "mass = 1.0");
  EXPECT_NE(e.find("mix.mass"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot fit"), std::string::npos) << e;
  // More lifts than the loose column has room for: lifts thinner than the largest stone overlap their neighbours.
  e = error_of("layers = 8\n", "layers = 8\nlifts = 40\n");
  EXPECT_NE(e.find("could place only"), std::string::npos) << e;
  EXPECT_NE(e.find("fewer gyratory.lifts"), std::string::npos) << e;
}

}  // namespace
