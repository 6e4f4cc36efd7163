// Chung & Ooi (2011) particle-impact benchmarks (Granular Matter 13:643) against the Hertz closed forms of the largest
// overlap, force and contact time (hertz_closed_form), and restitution across e = 0.2 .. 1.0.
#include <gtest/gtest.h>

#include "impact_util.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

struct ImpactRecord {
  double max_overlap = 0.0, max_force = 0.0, contact_time = 0.0;
  Vec3 v_after = Vec3::Zero(), w_after = Vec3::Zero();
};

/// Runs until the contact has opened again and returns its history. `force_of` gives the normal force now.
template <class ForceFn, class OverlapFn>
ImpactRecord run_impact(World& w, ForceFn force_of, OverlapFn overlap_of, double t_max) {
  ImpactRecord rec;
  bool started = false, ended = false;
  double t_start = 0.0;
  while (w.time() < t_max && !ended) {
    w.step();
    const double f = force_of(w), d = overlap_of(w);
    if (f > 0.0 && !started) started = true, t_start = w.time() - w.dt();
    if (started && f <= 0.0) ended = true, rec.contact_time = w.time() - t_start - w.dt();
    rec.max_force = std::max(rec.max_force, f);
    rec.max_overlap = std::max(rec.max_overlap, d);
  }
  EXPECT_TRUE(ended) << "the contact did not end";
  rec.v_after = w.particles.v[0];
  rec.w_after = w.particles.omega[0];
  return rec;
}

struct Hertz {
  double delta, force, time;
};
Hertz hertz_closed_form(double m_eff, double r_eff, double e_eff, double v) {
  const double delta = std::pow(15.0 * m_eff * v * v / (16.0 * e_eff * std::sqrt(r_eff)), 0.4);
  return {delta, 4.0 / 3.0 * e_eff * std::sqrt(r_eff) * std::pow(delta, 1.5),
          2.868 * std::pow(m_eff * m_eff / (r_eff * e_eff * e_eff * v), 0.2)};
}

// Chung & Ooi test 1: the glass (impact_util.hpp) at 10 m/s.
constexpr double kR = kGlassR, kRho = kGlassRho, kV = 10.0;

}  // namespace

TEST(ChungOoi, Test1_TwoEqualSpheresHeadOn) {
  World w = glass_spheres_head_on(kV);
  const double m = sphere_mass(kRho, kR);
  const Hertz h = hertz_closed_form(m / 2, kR / 2, effective_youngs(w.materials[0], w.materials[0]), 2 * kV);
  // Published figures (Chung & Ooi 2011, test 1): delta_max ~ 274 um, F_max ~ 10.7 kN, t_c ~ 40 us.
  EXPECT_NEAR(h.delta, 274e-6, 2e-6);
  EXPECT_NEAR(h.force, 10.7e3, 0.1e3);
  EXPECT_NEAR(h.time, 40e-6, 1e-6);
  w.initialize(h.time / 2000.0);
  const auto rec = run_impact(
      w, [](const World& x) { return x.particle_contacts().normal_force[0]; },
      [](const World& x) { return 2 * kR - (x.particles.x[1] - x.particles.x[0]).norm(); }, 1e-3);
  EXPECT_NEAR(rec.max_overlap / h.delta, 1.0, 2e-3);
  EXPECT_NEAR(rec.max_force / h.force, 1.0, 3e-3);
  EXPECT_NEAR(rec.contact_time / h.time, 1.0, 5e-3);
  EXPECT_NEAR(rec.v_after.x(), -kV, 1e-3 * kV);  // elastic: speeds exchanged
}

TEST(ChungOoi, Test1_SphereOnWall) {
  World w = glass_sphere_onto_floor(kV);
  hertz_everywhere(w, 1.0, 0.0);
  const double m = sphere_mass(kRho, kR);
  const Hertz h = hertz_closed_form(m, kR, effective_youngs(w.materials[0], w.materials[0]), kV);
  w.initialize(h.time / 2000.0);
  const auto rec = run_impact(
      w, [](const World& x) { return x.walls[0].force.z() > 0 ? 0.0 : -x.walls[0].force.z(); },
      [](const World& x) { return kR - x.particles.x[0].z(); }, 1e-3);
  EXPECT_NEAR(rec.max_overlap / h.delta, 1.0, 2e-3);
  EXPECT_NEAR(rec.max_force / h.force, 1.0, 3e-3);
  EXPECT_NEAR(rec.contact_time / h.time, 1.0, 5e-3);
  EXPECT_NEAR(rec.v_after.z(), kV, 1e-3 * kV);
}

// Measured coefficient of restitution of a sphere striking a wall, for a law and a target e.
static double restitution_on_wall(bool hertz, double e, double v, RestitutionModel model = RestitutionModel::Exact) {
  const double m = sphere_mass(kRho, kR);
  const double kn = 1e8;
  World w = glass_restitution_drop(hertz, e, model, kn, v);
  const double tc = hertz ? hertz_closed_form(m, kR, effective_youngs(w.materials[0], w.materials[0]), v).time
                          : kPi * std::sqrt(m / kn);
  w.initialize(tc / 2000.0);
  return rebound_ratio(w, v, 50 * tc);
}

// Chung & Ooi test 2: restitution is what was asked, across e = 0.2 .. 1.0, for both laws, at any impact speed.
TEST(ChungOoi, Test2_RestitutionLinear) {
  for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) EXPECT_NEAR(restitution_on_wall(false, e, 1.0), e, 2e-3) << "e = " << e;
}

TEST(ChungOoi, Test2_RestitutionHertzMindlin) {
  for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
    EXPECT_NEAR(restitution_on_wall(true, e, 0.5), e, 2e-3) << "e = " << e;
    EXPECT_NEAR(restitution_on_wall(true, e, 5.0), e, 2e-3) << "e = " << e;
  }
}

// With restitution_model = "formula" (LIGGGHTS/EDEM), the rebound is faster than asked; it must match the closed
// form of the clipped oscillator (the Hertz model with 2 sqrt(5/6) beta damping restitutes exactly like it).
TEST(ChungOoi, Test2_RestitutionFormulaModel) {
  for (double e : {0.2, 0.5, 0.8}) {
    const double expect = linear_clipped_restitution(linear_damping_ratio(e, RestitutionModel::Formula));
    EXPECT_GT(expect, e + 0.005);
    EXPECT_NEAR(restitution_on_wall(false, e, 1.0, RestitutionModel::Formula), expect, 2e-3) << "e = " << e;
    EXPECT_NEAR(restitution_on_wall(true, e, 1.0, RestitutionModel::Formula), expect, 3e-3) << "e = " << e;
  }
}

TEST(Restitution, ExactMappingsInvert) {
  for (double e : {0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    EXPECT_NEAR(linear_clipped_restitution(linear_damping_ratio(e, RestitutionModel::Exact)), e, 1e-8);
    EXPECT_NEAR(hertz_clipped_restitution(hertz_damping_coefficient(e, RestitutionModel::Exact)), e, 1e-8);
  }
  // Unclipped closed form: e = exp(-pi zeta / sqrt(1 - zeta^2)) with the textbook zeta.
  for (double e : {0.2, 0.6}) {
    const double z = linear_damping_ratio(e, RestitutionModel::Formula);
    EXPECT_NEAR(std::exp(-kPi * z / std::sqrt(1 - z * z)), e, 1e-12);
  }
  EXPECT_NEAR(linear_clipped_restitution(1.0), std::exp(-2.0), 1e-12);
}
