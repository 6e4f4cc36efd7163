// The impact and energy scenes of the closed-form checks: Chung & Ooi's (2011, Granular Matter 13:643) tests 1-3 and
// a closed box of elastic spheres. The tests (tests/test_impact.cpp, tests/test_physics.cpp) and the wider sweeps of
// studies/impact_energy_packing.cpp build them here, so that a sweep and its test run the same system.
#pragma once

#include <cmath>
#include <memory>

#include "util.hpp"

namespace pavedem::test {

/// Chung & Ooi's glass (tests 1 and 2): radius (m), Young's modulus (Pa), Poisson's ratio, density (kg/m^3).
inline constexpr double kGlassR = 0.01, kGlassE = 4.8e10, kGlassNu = 0.2, kGlassRho = 2800.0;

/// Chung & Ooi's test 3: an alumina sphere (radius, E, nu, density) struck on an alumina plane at kAluminaSpeed
/// (m/s), friction kAluminaMu.
inline constexpr double kAluminaR = 2.55e-3, kAluminaE = 3.8e11, kAluminaNu = 0.23, kAluminaRho = 4000.0;
inline constexpr double kAluminaMu = 0.092, kAluminaSpeed = 3.9;

/// A world without gravity with the glass as its one material and no contact law yet.
inline World glass_world() {
  World w;
  w.settings.gravity = Vec3::Zero();
  add_material(w, "glass", kGlassRho, kGlassE, kGlassNu);
  return w;
}

/// Chung & Ooi's test 1: two glass spheres 2 um apart on the x axis closing head-on at v each, elastic and
/// frictionless Hertz-Mindlin. Not initialised.
inline World glass_spheres_head_on(double v) {
  World w = glass_world();
  hertz_everywhere(w, 1.0, 0.0);
  w.particles.add_sphere(Vec3(-kGlassR - 1e-6, 0, 0), kGlassR, kGlassRho, 0, Vec3(v, 0, 0));
  w.particles.add_sphere(Vec3(kGlassR + 1e-6, 0, 0), kGlassR, kGlassRho, 0, Vec3(-v, 0, 0));
  return w;
}

/// A glass sphere 1 um above a floor at z = 0, falling onto it at v; no contact law yet. Not initialised.
inline World glass_sphere_onto_floor(double v) {
  World w = glass_world();
  w.particles.add_sphere(Vec3(0, 0, kGlassR + 1e-6), kGlassR, kGlassRho, 0, Vec3(0, 0, -v));
  w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  return w;
}

/// Chung & Ooi's test 2: the glass sphere falling onto the floor at v under a linear law (normal stiffness kn,
/// tangential 2/7 kn) or Hertz-Mindlin, restitution e by `model`, no friction. Not initialised.
inline World glass_restitution_drop(bool hertz, double e, RestitutionModel model, double kn, double v) {
  World w = glass_sphere_onto_floor(v);
  w.interactions.resize(1);
  if (hertz)
    w.interactions.set(0, 0, std::make_unique<HertzMindlinLaw>(w.materials[0], w.materials[0], e, 0.0, model));
  else
    w.interactions.set(0, 0, std::make_unique<LinearLaw>(LinearLaw::Params{kn, 2.0 / 7.0 * kn, e, 0.0, model}));
  return w;
}

/// Steps the glass drop until the sphere has left the floor on its way up (or until t_max) and returns its
/// vertical velocity over the impact speed v: the measured coefficient of restitution.
inline double rebound_ratio(World& w, double v, double t_max) {
  while (w.time() < t_max && !(w.particles.x[0].z() > kGlassR + 1e-5 && w.particles.v[0].z() > 0)) w.step();
  return w.particles.v[0].z() / v;
}

/// The rebound of Chung & Ooi's test 3.
struct Oblique {
  double vt_ratio;  ///< rebound tangential velocity of the centre / incident
  double spin;      ///< omega R / incident tangential speed
};

/// Chung & Ooi's test 3 at `angle_deg` from the plane's normal, Hertz-Mindlin of restitution e and friction
/// kAluminaMu, no gravity, dt 2 ns, run until the sphere has left the plane.
inline Oblique oblique_impact(double angle_deg, double e = 1.0) {
  World w;
  w.settings.gravity = Vec3::Zero();
  add_material(w, "alumina", kAluminaRho, kAluminaE, kAluminaNu);
  hertz_everywhere(w, e, kAluminaMu);
  const double th = angle_deg * kPi / 180.0;
  const Vec3 v(kAluminaSpeed * std::sin(th), 0, -kAluminaSpeed * std::cos(th));
  w.particles.add_sphere(Vec3(0, 0, kAluminaR + 1e-7), kAluminaR, kAluminaRho, 0, v);
  w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  w.initialize(2e-9);
  while (w.time() < 1e-4 && !(w.particles.v[0].z() > 0 && w.wall_contacts().active[0] == 0 && w.time() > 1e-6))
    w.step();
  return {w.particles.v[0].x() / v.x(), w.particles.omega[0].y() * kAluminaR / v.x()};
}

/// 125 spheres of radius 2 mm (5 x 5 x 5 on a 6 mm grid, velocity components uniform in +-0.5 m/s, random seed 7)
/// in a closed 30 mm box under gravity, elastic and frictionless Hertz-Mindlin (E 5e7 Pa, nu 0.25, 2500 kg/m^3).
/// Not initialised.
inline World bouncing_box() {
  World w;
  const double R = 0.002, rho = 2500, L = 0.03;
  add_material(w, "m", rho, 5e7, 0.25);
  hertz_everywhere(w, 1.0, 0.0);
  w.walls.push_back(plane(Vec3(0, 0, 0), Vec3::UnitZ()));
  w.walls.push_back(plane(Vec3(0, 0, L), -Vec3::UnitZ()));
  w.walls.push_back(plane(Vec3(0, 0, 0), Vec3::UnitX()));
  w.walls.push_back(plane(Vec3(L, 0, 0), -Vec3::UnitX()));
  w.walls.push_back(plane(Vec3(0, 0, 0), Vec3::UnitY()));
  w.walls.push_back(plane(Vec3(0, L, 0), -Vec3::UnitY()));
  Rng rng(7);
  for (int a = 0; a < 5; ++a)
    for (int b = 0; b < 5; ++b)
      for (int c = 0; c < 5; ++c)
        w.particles.add_sphere(Vec3(0.003 + 0.006 * a, 0.003 + 0.006 * b, 0.003 + 0.006 * c), R, rho, 0,
                               Vec3(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)));
  return w;
}

}  // namespace pavedem::test
