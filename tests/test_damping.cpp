// Global damping (WorldSettings::viscous_damping and ::local_damping) against closed forms.
//
// Both act on the total force of a particle (contacts + gravity) inside compute_forces(), i.e. with the half-step
// velocity v(n+1/2) of velocity Verlet:
//   viscous:  F -= c m v,  T -= c I omega
//   local:    F_c -= alpha |F_c| sign(v_c), T_c -= alpha |T_c| sign(omega_c)   (PFC / YADE non-viscous damping)
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "util.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

constexpr double kR = 0.01, kRho = 2500.0;

/// One sphere in free flight (no walls, no gravity) with viscous damping c; returns the largest relative error of
/// v and omega against v0 exp(-c t), w0 exp(-c t) at t_end.
struct FreeFlight {
  double err_v, err_w;
};
FreeFlight viscous_free_flight(double c, double dt, double t_end) {
  World w;
  w.settings.gravity = Vec3::Zero();
  w.settings.viscous_damping = c;
  add_material(w, "m", kRho, 1e7, 0.25);
  linear_everywhere(w, 1e4, 1e4, 1.0, 0.0);
  const Vec3 v0(1.0, -2.0, 0.5), w0(30.0, 0.0, -10.0);
  w.particles.add_sphere(Vec3::Zero(), kR, kRho, 0, v0, w0);
  w.initialize(dt);
  const long n = std::lround(t_end / dt);
  for (long s = 0; s < n; ++s) w.step();
  const double decay = std::exp(-c * w.time());
  return {(w.particles.v[0] - decay * v0).norm() / (decay * v0.norm()),
          (w.particles.omega[0] - decay * w0).norm() / (decay * w0.norm())};
}

}  // namespace

TEST(Damping, DefaultsAreOff) {
  const WorldSettings s;
  EXPECT_EQ(s.viscous_damping, 0.0);
  EXPECT_EQ(s.local_damping, 0.0);
  const World w;
  EXPECT_EQ(w.settings.viscous_damping, 0.0);
  EXPECT_EQ(w.settings.local_damping, 0.0);
}

TEST(Damping, ViscousFreeFlightDecaysExponentially) {
  // v(t) = v0 exp(-c t), omega(t) = w0 exp(-c t). The damping force uses the half-step velocity, so the scheme is
  // first order in this term: relative error ~ c^2 t dt / 2 = 2e-4 at c = 2/s, t = 1 s, dt = 1e-4 s.
  // Tolerance 1e-3 relative (measured 2.0e-4); at dt/4 the error must fall by about 4x (first order; checked: < 0.3x,
  // measured 5.0e-5).
  const double c = 2.0, t = 1.0, dt = 1e-4;
  const FreeFlight coarse = viscous_free_flight(c, dt, t);
  const FreeFlight fine = viscous_free_flight(c, dt / 4.0, t);
  EXPECT_LT(coarse.err_v, 1e-3);
  EXPECT_LT(coarse.err_w, 1e-3);
  EXPECT_LT(fine.err_v, 1e-3);
  EXPECT_LT(fine.err_w, 1e-3);
  EXPECT_LT(fine.err_v, 0.3 * coarse.err_v) << "error must fall with dt";
  EXPECT_LT(fine.err_w, 0.3 * coarse.err_w) << "error must fall with dt";
}

TEST(Damping, ViscousFallReachesTerminalVelocity) {
  // m dv/dt = m g - c m v: v(t) = (g/c)(1 - exp(-c t)) -> g/c. Transient to 1e-3 relative (first order in dt, see
  // above); the terminal velocity is a fixed point of the discrete scheme, so to 1e-6 relative after c t = 15.
  World w;
  const double c = 5.0, g = 9.81, dt = 1e-4;
  w.settings.gravity = Vec3(0, 0, -g);
  w.settings.viscous_damping = c;
  add_material(w, "m", kRho, 1e7, 0.25);
  linear_everywhere(w, 1e4, 1e4, 1.0, 0.0);
  w.particles.add_sphere(Vec3::Zero(), kR, kRho, 0);
  w.initialize(dt);
  for (int s = 0; s < 2000; ++s) w.step();  // t = 0.2 s
  const double vt = -g / c;
  EXPECT_NEAR(w.particles.v[0].z() / (vt * (1.0 - std::exp(-c * w.time()))), 1.0, 1e-3);
  while (w.time() < 3.0) w.step();
  EXPECT_NEAR(w.particles.v[0].z() / vt, 1.0, 1e-6);
  EXPECT_EQ(w.particles.v[0].x(), 0.0);
  EXPECT_EQ(w.particles.v[0].y(), 0.0);
}

namespace {

/// A sphere on a plane (linear spring, e = 1 so no dashpot, mu = 0), gravity on, released from rest at
/// overlap 1.5 x the equilibrium overlap m g / k_n: it oscillates about equilibrium without leaving the plane.
/// Returns the amplitudes (peak distance from equilibrium) of the first `half_swings` half-swings, the initial
/// amplitude first. Peaks are located by a parabola through the three samples around each extremum of z.
std::vector<double> oscillator_peaks(double alpha, int half_swings) {
  World w;
  const double kn = 1e4, g = 9.81;
  w.settings.gravity = Vec3(0, 0, -g);
  w.settings.local_damping = alpha;
  add_material(w, "m", kRho, 1e7, 0.25);
  linear_everywhere(w, kn, kn, 1.0, 0.0);
  const double m = sphere_mass(kRho, kR);
  const double d_eq = m * g / kn, period = 2.0 * kPi * std::sqrt(m / kn);
  const double z_eq = kR - d_eq;
  w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  w.particles.add_sphere(Vec3(0, 0, kR - 1.5 * d_eq), kR, kRho, 0);
  w.initialize(period / 200.0);
  std::vector<double> peaks{0.5 * d_eq};
  double z0 = w.particles.x[0].z();
  w.step();
  double z1 = w.particles.x[0].z();
  while (static_cast<int>(peaks.size()) < half_swings + 1 && w.time() < 20.0 * period) {
    w.step();
    const double z2 = w.particles.x[0].z();
    if ((z1 - z0) * (z2 - z1) < 0.0) {
      const double curv = z2 - 2.0 * z1 + z0;
      const double zp = z1 - (z2 - z0) * (z2 - z0) / (8.0 * curv);
      peaks.push_back(std::abs(zp - z_eq));
    }
    EXPECT_GT(kR - z2, 0.0) << "the sphere must stay on the plane";
    z0 = z1;
    z1 = z2;
  }
  return peaks;
}

}  // namespace

TEST(Damping, LocalDampingOfAnOscillatorShrinksEachHalfSwingBySqrtRatio) {
  // Towards equilibrium the net force F = -k (z - z_eq) is reduced to (1 - alpha) F, away from it increased to
  // (1 + alpha) F; the kinetic energy at equilibrium is (1 - alpha) k A^2 / 2 = (1 + alpha) k A'^2 / 2, so each
  // half-swing shrinks by sqrt((1 - alpha) / (1 + alpha)). dt = period / 200; tolerance 1e-3 on each ratio
  // (measured: < 1.1e-4 for alpha <= 0.3; 1e-11 for alpha = 0).
  for (double alpha : {0.0, 0.1, 0.3}) {
    const std::vector<double> a = oscillator_peaks(alpha, 6);
    ASSERT_EQ(a.size(), 7u) << alpha;
    const double expected = std::sqrt((1.0 - alpha) / (1.0 + alpha));
    for (std::size_t k = 1; k < a.size(); ++k)
      EXPECT_NEAR(a[k] / a[k - 1], expected, 1e-3) << "alpha " << alpha << ", half-swing " << k;
    // Over the six half-swings together (the per-swing errors must not accumulate): 2e-3 relative (measured 5.5e-4).
    EXPECT_NEAR(a.back() / a.front(), std::pow(expected, 6.0), 2e-3 * std::pow(expected, 6.0)) << alpha;
  }
}

namespace {

/// 50 spheres poured into a box of six planes; kinetic energy (translational + rotational) after `t_end`.
double poured_kinetic_energy(double alpha, double t_end) {
  World w;
  const double R = 0.004, L = 0.04, kn = 2e3;
  w.settings.local_damping = alpha;
  add_material(w, "m", kRho, 1e7, 0.25);
  linear_everywhere(w, kn, 2.0 / 7.0 * kn, 0.9, 0.3);
  w.walls.push_back(plane(Vec3(0, 0, 0), Vec3::UnitZ()));
  w.walls.push_back(plane(Vec3(0, 0, 0.1), -Vec3::UnitZ()));
  w.walls.push_back(plane(Vec3(0, 0, 0), Vec3::UnitX()));
  w.walls.push_back(plane(Vec3(L, 0, 0), -Vec3::UnitX()));
  w.walls.push_back(plane(Vec3(0, 0, 0), Vec3::UnitY()));
  w.walls.push_back(plane(Vec3(0, L, 0), -Vec3::UnitY()));
  Rng rng(11);
  for (int n = 0; n < 50; ++n) {
    const int a = n % 4, b = (n / 4) % 4, c = n / 16;
    w.particles.add_sphere(Vec3(0.005 + 0.01 * a, 0.005 + 0.01 * b, 0.01 + 0.01 * c), R, kRho, 0,
                           Vec3(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)));
  }
  w.initialize(0.1 * std::sqrt(sphere_mass(kRho, R) / kn));
  while (w.time() < t_end) w.step();
  w.check_finite();
  const Energy e = w.energy();
  return e.kinetic + e.rotational;
}

}  // namespace

TEST(Damping, LocalDampingBringsAPouredPackingToRestFaster) {
  // A trend check, not a closed form: with alpha = 0.7 the kinetic energy after the same time is lower than without
  // global damping (contacts nearly elastic, e = 0.9). Local damping also slows the free fall to (1 - alpha) g (see
  // LocalDampingSlowsFreeFall), so during the pour itself the damped run lags behind and its last rearrangements
  // can come late; compared at t = 3 s, well after both have landed (undamped: residual rattling of ~1e-10 J;
  // damped: decays geometrically once at rest). Required: 100x lower.
  const double t = 3.0;
  const double ke0 = poured_kinetic_energy(0.0, t), ke7 = poured_kinetic_energy(0.7, t);
  EXPECT_GT(ke0, 0.0);
  EXPECT_LT(ke7, 1e-2 * ke0) << "undamped " << ke0 << " J, alpha 0.7 " << ke7 << " J";
}

TEST(Damping, LocalDampingSlowsFreeFall) {
  // Local damping acts on the total force, gravity included: in free fall F is along v, so it is reduced to
  // (1 - alpha) m g and v(t) = -(1 - alpha) g t (the first half-kick, from rest, is undamped: an offset of
  // alpha g dt / 2, 5e-5 relative here). Tolerance 1e-3 relative. A horizontal velocity feels no force, so it
  // stays exactly as it was.
  World w;
  const double alpha = 0.4, g = 9.81, dt = 1e-4;
  w.settings.gravity = Vec3(0, 0, -g);
  w.settings.local_damping = alpha;
  add_material(w, "m", kRho, 1e7, 0.25);
  linear_everywhere(w, 1e4, 1e4, 1.0, 0.0);
  w.particles.add_sphere(Vec3::Zero(), kR, kRho, 0, Vec3(0.3, 0, 0));
  w.initialize(dt);
  for (int s = 0; s < 5000; ++s) w.step();
  EXPECT_NEAR(w.particles.v[0].z() / (-(1.0 - alpha) * g * w.time()), 1.0, 1e-3);
  EXPECT_EQ(w.particles.v[0].x(), 0.3);
}
