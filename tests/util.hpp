// Small helpers for building worlds in tests without a scene file, and the one reader of the scene fixtures.
#pragma once

#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "pavedem/contact/hertz_mindlin.hpp"
#include "pavedem/core/rng.hpp"
#include "pavedem/scenario/fill.hpp"
#include "pavedem/contact/linear.hpp"
#include "pavedem/world/world.hpp"

namespace pavedem::test {

/// One replacement of a scene fixture's text: `from` (which must occur exactly once) becomes `to`.
using Replace = std::pair<std::string, std::string>;

/// The text of the scene fixture tests/data/scenes/NAME.toml (NAME may name a part, "parts/stone_and_steel"), with
/// each replacement applied in turn. A file that is missing, or a `from` that does not occur exactly once, throws
/// std::runtime_error (a failure of the test, naming it), so that a fixture edited under a test cannot leave the
/// test checking something else. Values can also be changed after loading, by the loader's --set overrides
/// (load_scene(file, {"simulation.duration=0.5"}, &text)).
inline std::string scene_text(const std::string& name, const std::vector<Replace>& replace = {}) {
  const std::string path = std::string(PAVEDEM_SOURCE_DIR) + "/tests/data/scenes/" + name + ".toml";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open the scene fixture " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  for (const auto& [from, to] : replace) {
    const std::size_t at = text.find(from);
    if (at == std::string::npos || text.find(from, at + 1) != std::string::npos)
      throw std::runtime_error(name + ".toml: \"" + from + "\" does not occur exactly once");
    text.replace(at, from.size(), to);
  }
  return text;
}

/// Whether a line of an error message `msg` holds `prefix` + the pieces of `pattern` cut at "...", in this order, the
/// first piece right after the prefix ("..." stands for any text).
inline bool reports(const std::string& msg, const std::string& prefix, const std::string& pattern) {
  std::vector<std::string> pieces;
  for (std::size_t at = 0;;) {
    const std::size_t dots = pattern.find("...", at);
    pieces.push_back(pattern.substr(at, dots == std::string::npos ? std::string::npos : dots - at));
    if (dots == std::string::npos) break;
    at = dots + 3;
  }
  std::istringstream lines(msg);
  for (std::string line; std::getline(lines, line);) {
    for (std::size_t start = line.find(prefix + pieces[0]); start != std::string::npos;
         start = line.find(prefix + pieces[0], start + 1)) {
      std::size_t at = start + prefix.size() + pieces[0].size();
      bool all = true;
      for (std::size_t k = 1; k < pieces.size() && all; ++k) {
        at = line.find(pieces[k], at);
        all = at != std::string::npos;
        if (all) at += pieces[k].size();
      }
      if (all) return true;
    }
  }
  return false;
}

/// Puts the OpenMP thread count back when the test leaves, also when an ASSERT returns early, so that the tests
/// after it run on the default count.
struct RestoreThreadCount {
  int saved = omp_get_max_threads();
  ~RestoreThreadCount() { omp_set_num_threads(saved); }
};

inline int add_material(World& w, const std::string& name, double rho, double E, double nu) {
  w.materials.push_back(Material{name, rho, E, nu});
  w.interactions.resize(static_cast<int>(w.materials.size()));
  return static_cast<int>(w.materials.size()) - 1;
}

/// Rebuilds the interaction table of a one- or two-material world with the same Hertz-Mindlin law everywhere.
inline void hertz_everywhere(World& w, double e, double mu) {
  const int n = static_cast<int>(w.materials.size());
  w.interactions = InteractionTable();
  w.interactions.resize(n);
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b)
      w.interactions.set(a, b, std::make_unique<HertzMindlinLaw>(w.materials[a], w.materials[b], e, mu));
}

inline void linear_everywhere(World& w, double kn, double kt, double e, double mu) {
  const int n = static_cast<int>(w.materials.size());
  w.interactions = InteractionTable();
  w.interactions.resize(n);
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) w.interactions.set(a, b, std::make_unique<LinearLaw>(LinearLaw::Params{kn, kt, e, mu}));
}

/// The bytes of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The rows of a CSV file split at commas (no quoting: pavedem's own tables), the header first.
inline std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream l(line);
    for (std::string c; std::getline(l, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

/// A fresh, empty folder for the running test: PREFIX_PID_SUITE_TEST under the temporary folder.
inline std::filesystem::path fresh_test_folder(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      (prefix + "_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes `text` byte for byte into dir/name (making its folders); the path.
inline std::string write_file(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const std::filesystem::path p = dir / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

inline Wall plane(const Vec3& point, const Vec3& normal, int material = 0) {
  Wall w;
  w.shape = WallShape::Plane;
  w.point0 = w.point = point;
  w.axis0 = w.axis = normal.normalized();
  w.material = material;
  return w;
}

/// A floor at z = 0 and four side walls round [0, L] x [0, L]: the open box the tests pour beds into.
inline void open_box(World& w, double L, int material = 0) {
  w.walls.push_back(plane(Vec3(0, 0, 0), Vec3::UnitZ(), material));
  w.walls.push_back(plane(Vec3(0, 0, 0), Vec3::UnitX(), material));
  w.walls.push_back(plane(Vec3(L, 0, 0), -Vec3::UnitX(), material));
  w.walls.push_back(plane(Vec3(0, 0, 0), Vec3::UnitY(), material));
  w.walls.push_back(plane(Vec3(0, L, 0), -Vec3::UnitY(), material));
}

/// A floor at z = 0, a mould (an outer cylinder about the z axis) of `radius` and `height`, and a lid: a disc of
/// radius 0.02 m facing down at `lid_z`, pressed by a servo towards `force` N at up to `max_velocity` m/s.
inline void servo_mould(World& w, double radius, double height, double lid_z, double force, double max_velocity) {
  w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  Wall mould;
  mould.shape = WallShape::Cylinder;
  mould.radius = radius;
  mould.height = height;
  w.walls.push_back(mould);
  Wall lid;
  lid.shape = WallShape::Disc;
  lid.point0 = lid.point = Vec3(0, 0, lid_z);
  lid.axis0 = lid.axis = -Vec3::UnitZ();
  lid.radius = 0.02;
  MotionComponent servo;
  servo.kind = MotionComponent::Kind::Servo;
  servo.direction = -Vec3::UnitZ();
  servo.target_force = force;
  servo.max_velocity = max_velocity;
  lid.motion.components.push_back(servo);
  w.walls.push_back(lid);
}

/// Up to n non-overlapping spheres with radii uniform in [rmin, rmax] placed at random in `region` (random_fill
/// places fewer when they do not fit): the positions, and the radii in the same order.
struct Cloud {
  std::vector<Vec3> x;
  std::vector<double> r;
};
inline Cloud uniform_cloud(const FillRegion& region, std::size_t n, double rmin, double rmax, Rng& rng) {
  RadiusDistribution d;
  d.kind = RadiusDistribution::Kind::Uniform;
  d.min = rmin;
  d.max = rmax;
  Cloud c;
  c.r = d.draw(n, rng);
  c.x = random_fill(region, c.r, {}, {}, rng);
  c.r.resize(c.x.size());
  return c;
}

inline double sphere_mass(double rho, double r) { return rho * 4.0 / 3.0 * kPi * r * r * r; }

/// n particles of two materials placed at random (random_fill places fewer when they do not fit) in
/// [0, L] x [0, L] x [0, 0.03] with downward velocities and random spins, to be poured into a box: particle k of
/// material 0 (radius r0, density rho0) when k % every == 0, else of material 1 (r1, rho1).
inline void pour_two_materials(World& w, double L, int n, int every, double r0, double rho0, double r1, double rho1,
                               Rng& rng) {
  FillRegion box;
  box.max = Vec3(L, L, 0.03);
  std::vector<double> r;
  for (int k = 0; k < n; ++k) r.push_back(k % every == 0 ? r0 : r1);
  const auto x = random_fill(box, r, {}, {}, rng);
  for (std::size_t k = 0; k < x.size(); ++k)
    w.particles.add_sphere(x[k], r[k], k % every == 0 ? rho0 : rho1, k % every == 0 ? 0 : 1,
                           Vec3(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), -0.3),
                           Vec3(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)));
}

/// One evaluation of a bed's particle pairs into fresh arrays (the bed's own are left as they are).
struct PairOut {
  std::vector<double> h, fn, en;
  std::vector<Vec3> f, ti, tj;
  std::vector<std::uint8_t> act;
  PairBatch batch(const World& w) {
    const ContactSet& c = w.particle_contacts();
    const std::size_t n = c.size();
    h = c.history;
    act = c.active;
    fn.assign(n, 0.0), en.assign(n, 0.0);
    f.assign(n, Vec3::Zero()), ti.assign(n, Vec3::Zero()), tj.assign(n, Vec3::Zero());
    const Particles& P = w.particles;
    return PairBatch{P.x.data(), P.v.data(), P.omega.data(), P.radius.data(), P.mass.data(), c.i.data(),
                     c.j.data(), h.data(),   c.stride,       f.data(),        ti.data(),     tj.data(),
                     fn.data(),  nullptr,    nullptr,        en.data(),       act.data(),    w.dt()};
  }
};

/// Whether two arrays hold the same bits (a kernel against its twin: -0 and +0 differ, as do NaN payloads).
template <class V>
bool same_bits(const V& a, const V& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

/// Expects two evaluations of one batch of particle pairs to hold the same bits in every result array that both
/// have: springs h, force f, torques ti and tj, normal force fn, energy en and state act.
template <class Out>
void expect_same_pair_results(const Out& a, const Out& b) {
  EXPECT_TRUE(same_bits(a.h, b.h)) << "history";
  EXPECT_TRUE(same_bits(a.f, b.f)) << "force";
  EXPECT_TRUE(same_bits(a.ti, b.ti)) << "torque on i";
  EXPECT_TRUE(same_bits(a.tj, b.tj)) << "torque on j";
  EXPECT_TRUE(same_bits(a.fn, b.fn)) << "normal force";
  EXPECT_TRUE(same_bits(a.en, b.en)) << "energy";
  EXPECT_TRUE(same_bits(a.act, b.act)) << "state";
}

}  // namespace pavedem::test
