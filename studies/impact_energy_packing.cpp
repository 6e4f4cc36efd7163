// Study: the single-contact and small-system physics against closed forms, over wider sweeps than the test suite
// runs (docs/validation.md, "Closed forms, swept"): writes CSV tables that studies/impact_energy_packing.py turns
// into figures. Run by studies/impact_energy_packing.sh (not part of the CI suite, which runs shorter versions of
// each check on the same scenes: tests/impact_util.hpp and tests/packing_util.hpp).
//   impact_energy_packing OUT_DIR [--quick]
#include <omp.h>

#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <string>

#include "impact_util.hpp"
#include "packing_util.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

std::ofstream open_csv(const std::string& dir, const std::string& name, const std::string& header) {
  std::ofstream f(dir + "/" + name);
  f << header << "\n";
  return f;
}

// Chung & Ooi test 1: force-overlap curve of two glass spheres at +-10 m/s against Hertz.
void impact_curve(const std::string& dir) {
  const double R = kGlassR, v = 10.0;
  World w = glass_spheres_head_on(v);
  const double es = effective_youngs(w.materials[0], w.materials[0]);
  w.initialize(2e-8);
  auto f = open_csv(dir, "impact_curve.csv", "time,overlap,force,hertz_force");
  bool touched = false;
  while (w.time() < 1e-4) {
    w.step();
    const double d = 2 * R - (w.particles.x[1] - w.particles.x[0]).norm();
    const double fn = w.particle_contacts().size() ? w.particle_contacts().normal_force[0] : 0.0;
    if (d > 0) touched = true;
    if (touched && d < 0) break;
    if (d > 0 && w.steps() % 20 == 0)
      f << fmt::format("{:.9g},{:.9g},{:.9g},{:.9g}\n", w.time(), d, fn,
                       4.0 / 3.0 * es * std::sqrt(R / 2) * std::pow(d, 1.5));
  }
}

// Chung & Ooi test 2: the measured restitution of a glass sphere dropped on a wall at 1 m/s.
double restitution(bool hertz, double e, RestitutionModel model) {
  const double kn = 1e8, v = 1.0;
  World w = glass_restitution_drop(hertz, e, model, kn, v);
  w.initialize(5e-8);
  return rebound_ratio(w, v, 0.05);
}

void restitution_sweep(const std::string& dir) {
  auto f = open_csv(dir, "restitution.csv", "e_input,linear_exact,hertz_exact,linear_formula,hertz_formula");
  for (double e = 0.1; e <= 1.0001; e += 0.05)
    f << fmt::format("{:.3f},{:.5f},{:.5f},{:.5f},{:.5f}\n", e, restitution(false, e, RestitutionModel::Exact),
                     restitution(true, e, RestitutionModel::Exact), restitution(false, e, RestitutionModel::Formula),
                     restitution(true, e, RestitutionModel::Formula));
}

// Chung & Ooi test 3: oblique impact of an alumina sphere on a plane, angles 1 .. 85 deg.
void oblique_sweep(const std::string& dir) {
  const double mu = kAluminaMu;
  auto f = open_csv(dir, "oblique.csv", "angle_deg,vt_ratio,spin,rigid_vt_ratio,rigid_spin");
  for (double a = 1.0; a <= 85.0; a += (a < 20 ? 1.0 : 5.0)) {
    const Oblique o = oblique_impact(a);
    const double th = a * kPi / 180.0;
    // Rigid-body theory with Coulomb friction (e = 1): sliding throughout above tan = 7 mu, else ends rolling.
    const double tn = std::tan(th), lim = 3.5 * mu * 2.0;
    const double rv = tn > lim ? 1.0 - 2.0 * mu / tn : 5.0 / 7.0;
    const double rs = tn > lim ? 5.0 * mu / tn : 5.0 / 7.0;
    f << fmt::format("{:.1f},{:.5f},{:.5f},{:.5f},{:.5f}\n", a, o.vt_ratio, o.spin, rv, rs);
  }
}

void packing_sweep(const std::string& dir, bool quick) {
  auto f = open_csv(dir, "packing.csv", "D_over_d,friction,seed,particles,fraction,correlation");
  const std::vector<double> ratios = quick ? std::vector<double>{5, 10} : std::vector<double>{4, 5, 7, 10, 15, 20};
  const std::vector<double> frictions = quick ? std::vector<double>{0.1} : std::vector<double>{0.0, 0.1, 0.3, 0.5};
  for (double mu : frictions)
    for (double ratio : ratios) {
      if (mu != 0.1 && ratio > 10) continue;  // the friction series at the smaller sizes only
      const auto r = pour_into_cylinder(ratio, 12.0, mu);
      f << fmt::format("{},{},{},{},{:.5f},{:.5f}\n", ratio, mu, 1, r.particles, r.fraction, r.correlation);
      f.flush();
      std::fprintf(stderr, "packing D/d = %g, mu = %g: %.4f (correlation %.4f)\n", ratio, mu, r.fraction,
                   r.correlation);
    }
}

void energy_trace(const std::string& dir) {
  auto f = open_csv(dir, "energy.csv", "dt_over_rayleigh,time,kinetic,potential,elastic,total");
  for (double frac : {0.05, 0.1, 0.2}) {
    World x = bouncing_box();
    x.initialize(frac * rayleigh_time(x.materials[0], x.particles.radius[0]));
    while (x.time() < 1.0) {
      x.step();
      if (x.steps() % 200 == 0) {
        const Energy e = x.energy();
        f << fmt::format("{},{:.6g},{:.9g},{:.9g},{:.9g},{:.12g}\n", frac, x.time(), e.kinetic + e.rotational,
                         e.potential, e.elastic, e.kinetic + e.rotational + e.potential + e.elastic);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: impact_energy_packing OUT_DIR [--quick]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const bool quick = argc > 2 && std::string(argv[2]) == "--quick";
  std::filesystem::create_directories(dir);
  impact_curve(dir);
  std::fprintf(stderr, "impact curve done\n");
  restitution_sweep(dir);
  std::fprintf(stderr, "restitution done\n");
  oblique_sweep(dir);
  std::fprintf(stderr, "oblique done\n");
  energy_trace(dir);
  std::fprintf(stderr, "energy done\n");
  packing_sweep(dir, quick);
  return 0;
}
