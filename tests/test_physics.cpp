// Closed-form checks of sliding, rolling and oblique impact; energy conservation of an elastic system.
#include <gtest/gtest.h>

#include "impact_util.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

// Chung & Ooi test 3 (oblique_impact, impact_util.hpp): an alumina sphere on an alumina plane, elastic, frictional.
constexpr double kR = kAluminaR, kE = kAluminaE, kNu = kAluminaNu, kRho = kAluminaRho, kMu = kAluminaMu;
constexpr double kSpeed = kAluminaSpeed;

}  // namespace

TEST(ChungOoi, Test3_ObliqueImpactSlidingRegimeMatchesRigidBodyTheory) {
  // Gross sliding throughout the impact when tan(theta) > (7/2) mu (1 + e): the tangential impulse is mu (1+e) m vn,
  // so vt'/vt = 1 - mu (1 + e) / tan(theta) and omega R / vt = (5/2) mu (1 + e) / tan(theta).
  for (double angle : {40.0, 50.0, 65.0, 80.0}) {
    const double tn = std::tan(angle * kPi / 180.0);
    ASSERT_GT(tn, 3.5 * kMu * 2.0);
    const Oblique o = oblique_impact(angle);
    EXPECT_NEAR(o.vt_ratio, 1.0 - kMu * 2.0 / tn, 5e-3) << angle;
    EXPECT_NEAR(o.spin, 2.5 * kMu * 2.0 / tn, 5e-3) << angle;
  }
}

namespace {

/// Independent reference for the same model (Hertz normal, Mindlin no-slip tangential spring with a Coulomb cap,
/// no damping): the sphere's normal and tangential motion integrated directly by semi-implicit Euler.
Oblique oblique_reference(double angle_deg, double mu) {
  const double es = 1.0 / (2.0 * (1.0 - kNu * kNu) / kE);
  const double gs = 1.0 / (4.0 * (2.0 - kNu) * (1.0 + kNu) / kE);
  const double m = sphere_mass(kRho, kR), I = 0.4 * m * kR * kR;
  const double th = angle_deg * kPi / 180.0, vt0 = kSpeed * std::sin(th);
  double d = 0.0, dd = kSpeed * std::cos(th), vt = vt0, w = 0.0, xi = 0.0, t = 0.0;
  const double dt = 1e-9;
  while (d > 0.0 || t == 0.0) {
    const double a = std::sqrt(kR * std::max(d, 0.0));
    const double fn = 4.0 / 3.0 * es * a * std::max(d, 0.0), st = 8.0 * gs * a;
    xi += (vt - w * kR) * dt;
    double ft = -st * xi;
    if (std::abs(ft) > mu * fn) ft = (ft > 0 ? 1.0 : -1.0) * mu * fn, xi = st > 0 ? -ft / st : 0.0;
    dd -= fn / m * dt;
    d += dd * dt;
    vt += ft / m * dt;
    w -= ft * kR / I * dt;
    t += dt;
  }
  return {vt / vt0, w * kR / vt0};
}

}  // namespace

TEST(ChungOoi, Test3_ObliqueImpactStickingRegime) {
  // Below the sliding limit the no-slip Mindlin spring stores and returns tangential energy during the impact, so
  // the rebound is not the rigid-body "rolling" end state. Checked against an independent integration of the same
  // contact model, and against angular momentum about the contact point (conserved for any contact law):
  // m R (vt - vt') = I omega'  ->  spin = (1 - vt'/vt) / 0.4 (to 0.5 %: the lever arm is R - overlap/2, not R).
  for (double angle : {2.0, 5.0, 10.0, 20.0}) {
    const Oblique o = oblique_impact(angle), ref = oblique_reference(angle, kMu);
    EXPECT_NEAR(o.vt_ratio, ref.vt_ratio, 1e-2) << angle;
    EXPECT_NEAR(o.spin, ref.spin, 2e-2) << angle;
    EXPECT_NEAR(o.spin, (1.0 - o.vt_ratio) / 0.4, 5e-3 * std::abs(o.spin) + 1e-4) << angle;
  }
}

namespace {

/// A sphere resting on a plane tilted by `angle_deg`, released at t = 0; returns (distance down the slope,
/// slope velocity, omega R) after `t` seconds.
struct SlopeResult {
  double s, v, w_r;
};
SlopeResult slope_run(double angle_deg, double mu, double t, bool linear = false) {
  World w;
  const double R = 0.01, rho = 2500, E = 1e7, nu = 0.25, g = 9.81;
  add_material(w, "m", rho, E, nu);
  const double m = sphere_mass(rho, R);
  const double th = angle_deg * kPi / 180.0;
  const Vec3 n(std::sin(th), 0, std::cos(th)), down(std::cos(th), 0, -std::sin(th));
  double overlap;
  if (linear) {
    const double kn = 1e5;
    linear_everywhere(w, kn, 2.0 / 7.0 * kn, 0.3, mu);
    overlap = m * g * std::cos(th) / kn;
  } else {
    hertz_everywhere(w, 0.3, mu);
    const double es = effective_youngs(w.materials[0], w.materials[0]);
    overlap = std::pow(m * g * std::cos(th) / (4.0 / 3.0 * es * std::sqrt(R)), 2.0 / 3.0);
  }
  w.walls.push_back(plane(Vec3::Zero(), n));
  const Vec3 x0 = (R - overlap) * n;
  w.particles.add_sphere(x0, R, rho, 0);
  w.initialize(1e-5);
  const Vec3 axis = n.cross(down);  // rolling down the slope spins about this axis
  while (w.time() < t - 0.5e-5) w.step();
  return {(w.particles.x[0] - x0).dot(down), w.particles.v[0].dot(down), w.particles.omega[0].dot(axis) * R};
}

}  // namespace

TEST(Slope, SphereRollsWithoutSlipBelowTheFrictionLimit) {
  // tan(theta) < (7/2) mu: rolling, a = (5/7) g sin(theta), v = omega R.
  for (bool linear : {false, true}) {
    const double th = 20.0, t = 0.4, g = 9.81;
    const auto r = slope_run(th, 0.5, t, linear);
    const double a = 5.0 / 7.0 * g * std::sin(th * kPi / 180.0);
    EXPECT_NEAR(r.s / (0.5 * a * t * t), 1.0, 5e-3) << (linear ? "linear" : "hertz");
    EXPECT_NEAR(r.v / (a * t), 1.0, 5e-3);
    EXPECT_NEAR(r.w_r / r.v, 1.0, 5e-3) << "rolling without slip";
  }
}

TEST(Slope, SphereSlidesAboveTheFrictionLimit) {
  // tan(theta) > (7/2) mu: sliding, a = g (sin - mu cos), angular acceleration (5/2) mu g cos / R.
  for (bool linear : {false, true}) {
    const double th = 30.0, mu = 0.1, t = 0.4, g = 9.81, c = std::cos(th * kPi / 180.0);
    const auto r = slope_run(th, mu, t, linear);
    const double a = g * (std::sin(th * kPi / 180.0) - mu * c);
    EXPECT_NEAR(r.s / (0.5 * a * t * t), 1.0, 5e-3) << (linear ? "linear" : "hertz");
    EXPECT_NEAR(r.w_r / (2.5 * mu * g * c * t), 1.0, 5e-3);
  }
}

TEST(Slope, SphereOnAFlatPlaneStaysAtRest) {
  const auto r = slope_run(0.0, 0.5, 0.2);
  EXPECT_LT(std::abs(r.s), 1e-12);
}

TEST(Rolling, SlidingBallReachesRollingAtFiveSeventhsOfItsSpeed) {
  // A ball launched without spin on a level plane slides, decelerating by mu g, until v = omega R = (5/7) v0 at
  // t* = 2 v0 / (7 mu g); then it rolls on at that speed (no rolling resistance).
  World w;
  const double R = 0.01, rho = 2500, mu = 0.3, v0 = 1.0, g = 9.81;
  add_material(w, "m", rho, 1e7, 0.25);
  hertz_everywhere(w, 0.3, mu);
  const double m = sphere_mass(rho, R);
  const double es = effective_youngs(w.materials[0], w.materials[0]);
  const double overlap = std::pow(m * g / (4.0 / 3.0 * es * std::sqrt(R)), 2.0 / 3.0);
  w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  w.particles.add_sphere(Vec3(0, 0, R - overlap), R, rho, 0, Vec3(v0, 0, 0));
  w.initialize(1e-5);
  const double t_star = 2.0 * v0 / (7.0 * mu * g);
  while (w.time() < 0.5 * t_star) w.step();
  EXPECT_NEAR(w.particles.v[0].x(), v0 - mu * g * w.time(), 2e-3 * v0) << "sliding phase";
  while (w.time() < 2.0 * t_star) w.step();
  EXPECT_NEAR(w.particles.v[0].x(), 5.0 / 7.0 * v0, 2e-3 * v0);
  EXPECT_NEAR(w.particles.omega[0].y() * R, 5.0 / 7.0 * v0, 2e-3 * v0);
}

TEST(Energy, ElasticFrictionlessSystemConservesEnergy) {
  // 125 spheres bouncing in a closed box under gravity, e = 1, mu = 0: kinetic + gravitational + elastic energy
  // stays constant (velocity Verlet, dt = 0.05 Rayleigh time) to better than 0.1 %.
  World w = bouncing_box();
  w.initialize(0.05 * rayleigh_time(w.materials[0], w.particles.radius[0]));
  auto total = [&] {
    const Energy e = w.energy();
    return e.kinetic + e.rotational + e.potential + e.elastic;
  };
  const double e0 = total();
  const double scale = w.energy().kinetic;
  double worst = 0.0;
  std::size_t collisions = 0;
  while (w.time() < 0.3) {
    w.step();
    if (w.steps() % 100 == 0) worst = std::max(worst, std::abs(total() - e0));
    collisions += w.active_contacts();
  }
  EXPECT_GT(collisions, 1000u);
  EXPECT_LT(worst / scale, 1e-3);
}
