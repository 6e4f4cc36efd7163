// Burger's contact (contact/burgers.hpp) against its closed forms: creep under a constant force and relaxation under
// a held displacement, normal and shear separately, with the error falling as dt falls; then a particle on a wall
// and a particle on a particle, under gravity, creeping as the closed form says; tension, the Coulomb cap and the
// macro-to-micro conversion; and a mixture (Burger's mastic among Hertz-Mindlin stones) that the Hertz family's
// kernel passes through whole, leaving Burger's contacts to their own law.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "law_util.hpp"
#include "pavedem/contact/burgers.hpp"
#include "pavedem/contact/hertz_hand.hpp"
#include "pavedem/contact/hertz_mindlin.hpp"
#include "pavedem/contact/rolling.hpp"
#include "util.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

using Elements = BurgersLaw::Elements;

// Normal and shear series models (tau_kelvin = C_k / K_k = 0.1 s in both).
const Elements kNormal{2.0e4, 2.0e3, 5.0e4, 2.0e4};
const Elements kShear{1.0e4, 1.0e3, 2.0e4, 1.0e4};

// Chen, Huang and Shu's Table 1, Superpave mastic at 150 C: E1 = 19.960 MPa, eta1 = 1030.856 MPa s (Maxwell),
// E2 = 19.255 MPa, eta2 = 3.717 MPa s (Kelvin), in the macro form.
const std::string kTable1Keys = R"(model = "burgers"
maxwell_modulus = 19.960e6
maxwell_viscosity = 1030.856e6
kelvin_modulus = 19.255e6
kelvin_viscosity = 3.717e6
mastic_poisson_ratio = 0.35
friction = 0.5
)";

/// Creep displacement under a constant force f0 from t = 0 (physics.md).
double creep(const Elements& e, double f0, double t) {
  return f0 * (1.0 / e.k_maxwell + t / e.c_maxwell + (1.0 - std::exp(-e.k_kelvin * t / e.c_kelvin)) / e.k_kelvin);
}

/// Force after a displacement u0 held from t = 0: A1 exp(z1 t) + A2 exp(z2 t), z the roots of
/// a2 s^2 + a1 s + 1 = 0, A from f(0) = K_m u0 and f'(0) = -K_m f(0) (1/C_k + 1/C_m).
double relaxation(const Elements& e, double u0, double t) {
  const double a1 = e.c_kelvin / e.k_kelvin + e.c_maxwell * (1.0 / e.k_kelvin + 1.0 / e.k_maxwell);
  const double a2 = e.c_kelvin * e.c_maxwell / (e.k_kelvin * e.k_maxwell);
  const double disc = std::sqrt(a1 * a1 - 4.0 * a2);
  const double z1 = (-a1 + disc) / (2.0 * a2), z2 = (-a1 - disc) / (2.0 * a2);
  const double f0 = e.k_maxwell * u0, df0 = -e.k_maxwell * f0 * (1.0 / e.c_kelvin + 1.0 / e.c_maxwell);
  const double A1 = (df0 - z2 * f0) / (z1 - z2), A2 = f0 - A1;
  return A1 * std::exp(z1 * t) + A2 * std::exp(z2 * t);
}

BurgersLaw law(double friction = 1e9, bool tension = false) {
  BurgersLaw::Params p;
  p.normal = kNormal;
  p.shear = kShear;
  p.friction = friction;
  p.tension = tension;
  return BurgersLaw(p);
}

constexpr double kReff = 2.5e-3, kMeff = 1e-3;
constexpr double kEnd = 0.3;  // s: three Kelvin times
const double kTimes[] = {0.01, 0.05, 0.1, 0.2, 0.3};

/// Largest error of the creep displacement at kTimes relative to the displacement at the end, for a constant force
/// f0 applied at t = 0 in the normal direction or (with the normal held at a compressed overlap) in shear. Force
/// control: the law's force is affine in the step's displacement, so two probes give the step that meets f0.
double creep_error(bool shear, double dt) {
  const BurgersLaw b = law();
  Driver d(b, kReff, kMeff, dt);
  const double f0 = 2.0;
  const double hold = 1e-4;  // normal overlap held during shear creep (m)
  double worst = 0.0;
  std::size_t next = 0;
  const long steps = std::lround(kEnd / dt);
  for (long s = 1; s <= steps; ++s) {
    if (!shear) {
      const double u = d.overlap();
      const double g0 = d.probe(u).normal_force, g1 = d.probe(u + 1e-6).normal_force;
      d.step(u + (f0 - g0) / (g1 - g0) * 1e-6);
    } else {
      const double u = d.slide();
      const double g0 = -d.probe(hold, u).force.x(), g1 = -d.probe(hold, u + 1e-6).force.x();
      d.step(hold, u + (f0 - g0) / (g1 - g0) * 1e-6);
    }
    const double t = s * dt;
    if (next < std::size(kTimes) && std::abs(t - kTimes[next]) < 0.5 * dt) {
      const double got = shear ? d.slide() : d.overlap();
      const double want = creep(shear ? kShear : kNormal, f0, t);
      worst = std::max(worst, std::abs(got - want) / creep(shear ? kShear : kNormal, f0, kEnd));
      ++next;
    }
  }
  EXPECT_EQ(next, std::size(kTimes));
  return worst;
}

/// Largest error of the force at kTimes relative to the first force, for a displacement u0 taken in the first step
/// and then held.
double relaxation_error(bool shear, double dt) {
  const BurgersLaw b = law();
  Driver d(b, kReff, kMeff, dt);
  const double u0 = 1e-4;
  const Elements& e = shear ? kShear : kNormal;
  double worst = 0.0;
  std::size_t next = 0;
  const long steps = std::lround(kEnd / dt);
  for (long s = 1; s <= steps; ++s) {
    const ContactResult& r = shear ? d.step(u0, u0) : d.step(u0);
    const double t = s * dt;
    if (next < std::size(kTimes) && std::abs(t - kTimes[next]) < 0.5 * dt) {
      const double got = shear ? -r.force.x() : r.normal_force;
      // The displacement is taken over the first step: compare with the held-step response from its middle.
      worst = std::max(worst, std::abs(got - relaxation(e, u0, t - 0.5 * dt)) / (e.k_maxwell * u0));
      ++next;
    }
  }
  EXPECT_EQ(next, std::size(kTimes));
  return worst;
}

}  // namespace

TEST(Burgers, CreepMatchesTheClosedFormNormalAndShearErrorFallingWithDt) {
  for (bool shear : {false, true}) {
    const double e1 = creep_error(shear, 2e-3), e2 = creep_error(shear, 1e-3), e3 = creep_error(shear, 5e-4);
    std::printf("creep %s: error %.3g, %.3g, %.3g at dt = 2, 1, 0.5 ms\n", shear ? "shear" : "normal", e1, e2, e3);
    EXPECT_LT(e3, 2e-3) << shear;  // of the displacement at the end
    // The load step costs an O(dt) error (trapezoidal averaging across it); it halves with dt.
    EXPECT_LT(e2, 0.6 * e1) << shear;
    EXPECT_LT(e3, 0.6 * e2) << shear;
  }
}

TEST(Burgers, RelaxationMatchesTheTwoExponentialClosedFormNormalAndShear) {
  for (bool shear : {false, true}) {
    const double e1 = relaxation_error(shear, 2e-3), e2 = relaxation_error(shear, 1e-3),
                 e3 = relaxation_error(shear, 5e-4);
    std::printf("relaxation %s: error %.3g, %.3g, %.3g at dt = 2, 1, 0.5 ms\n", shear ? "shear" : "normal", e1, e2, e3);
    EXPECT_LT(e3, 1e-4) << shear;  // of K_m u0
    // Measured from the middle of the loading step, the scheme is second order: the error falls by ~4.
    EXPECT_LT(e2, 0.35 * e1) << shear;
    EXPECT_LT(e3, 0.35 * e2) << shear;
  }
}

namespace {

/// Creep of a sphere under gravity, on a floor (`on_particle` false) or on a second sphere that rests on the floor
/// on a stiffer, damped linear contact. Gravity is tilted, so the Burger's contact carries a normal load m g_z and a
/// shear load m g_x at once. Returns the worst error of the normal and the shear displacement at kTimes, relative to
/// their values at the end. The spheres barely rotate (their inertia is made huge) and a global viscous damping
/// (0.3 of critical for the mass on K_m) removes the start-up oscillation within a millisecond, at a drag c m v of
/// 0.3 % of the shear load at the fastest creep (the start).
std::pair<double, double> world_creep(bool on_particle) {
  World w;
  // Large and light: on the lower sphere the contact normal tilts by the shear displacement over 2 R, which turns
  // a share (f_n / f_t) u_s / (2 R) of the loads from one direction into the other (0.9 % at R = 5 mm).
  const double R = 5e-2, m = 1e-4;
  const double rho = m / (4.0 / 3.0 * kPi * R * R * R);
  add_material(w, "mastic", rho, 1e7, 0.3);
  add_material(w, "steel", 7800, 2e11, 0.3);
  w.interactions = InteractionTable();
  w.interactions.resize(2);
  BurgersLaw::Params p;
  p.normal = kNormal;
  p.shear = kShear;
  p.friction = 10.0;
  if (on_particle) {
    w.interactions.set(0, 0, std::make_unique<BurgersLaw>(p));
    w.interactions.set(0, 1, std::make_unique<LinearLaw>(LinearLaw::Params{1e6, 1e6, 0.3, 10.0}));
  } else {
    w.interactions.set(0, 1, std::make_unique<BurgersLaw>(p));
  }
  const double fn = 0.5, ft = 0.2;  // N on the creeping sphere
  w.settings.gravity = Vec3(ft / m, 0.0, -fn / m);
  w.settings.viscous_damping = 0.6 * std::sqrt(kNormal.k_maxwell / m);
  w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ(), 1));
  if (on_particle) {
    // The lower sphere sits at its static overlap with the floor (twice the load over k_n).
    w.particles.add_sphere(Vec3(0, 0, R - 2.0 * fn / 1e6), R, rho, 0);
    w.particles.add_sphere(Vec3(0, 0, w.particles.x[0].z() + 2.0 * R), R, rho, 0);
  } else {
    w.particles.add_sphere(Vec3(0, 0, R), R, rho, 0);
  }
  for (auto& in : w.particles.inertia) in = Vec3::Constant(1e30);
  const double dt = 5e-6;
  w.initialize(dt);
  const std::size_t top = on_particle ? 1 : 0;
  const Vec3 x0 = w.particles.x[top];
  double worst_n = 0.0, worst_s = 0.0;
  std::size_t next = 0;
  auto displacement = [&](double& un, double& us) {
    if (on_particle) {
      const Vec3 d = w.particles.x[1] - w.particles.x[0];
      un = 2.0 * R - d.norm();
      us = d.x();
    } else {
      un = R - w.particles.x[0].z();
      us = w.particles.x[0].x() - x0.x();
    }
  };
  while (next < std::size(kTimes)) {
    w.step();
    if (std::abs(w.time() - kTimes[next]) < 0.5 * dt) {
      double un, us;
      displacement(un, us);
      worst_n = std::max(worst_n, std::abs(un - creep(kNormal, fn, w.time())) / creep(kNormal, fn, kEnd));
      worst_s = std::max(worst_s, std::abs(us - creep(kShear, ft, w.time())) / creep(kShear, ft, kEnd));
      ++next;
    }
  }
  return {worst_n, worst_s};
}

}  // namespace

TEST(Burgers, SphereOnAWallCreepsNormalAndShear) {
  const auto [en, es] = world_creep(false);
  std::printf("sphere on a wall: creep error normal %.3g, shear %.3g\n", en, es);
  EXPECT_LT(en, 2e-3);
  EXPECT_LT(es, 2e-3);
}

TEST(Burgers, SphereOnASphereCreepsNormalAndShear) {
  const auto [en, es] = world_creep(true);
  std::printf("sphere on a sphere: creep error normal %.3g, shear %.3g\n", en, es);
  EXPECT_LT(en, 2e-3);
  EXPECT_LT(es, 2e-3);
}

TEST(Burgers, TensionSwitchAndCoulombCap) {
  // Load fast, then pull back fast: the Maxwell dashpot has flowed, so the spring would pull.
  for (bool tension : {false, true}) {
    const BurgersLaw b = law(0.3, tension);
    Driver d(b, kReff, kMeff, 1e-4);
    double least = 1e300;
    for (int s = 1; s <= 1000; ++s) d.step(1e-4 * s / 1000.0);  // 0.1 s ramp
    for (int s = 1; s <= 99; ++s) least = std::min(least, d.step(1e-4 * (1.0 - s / 100.0)).normal_force);
    if (tension)
      EXPECT_LT(least, -0.1);
    else
      EXPECT_EQ(least, 0.0);
    // Clearing at separation.
    EXPECT_FALSE(d.step(-1e-6).active);
    for (double v : d.history()) EXPECT_EQ(v, 0.0);
  }
  // Shear: at a held overlap the shear force follows the sliding until it reaches mu f_n, then stays there.
  const BurgersLaw b = law(0.3);
  Driver d(b, kReff, kMeff, 1e-4);
  double slid = 0.0;
  bool capped = false;
  for (int s = 1; s <= 2000; ++s) {
    slid += 1e-7;
    const ContactResult& r = d.step(1e-4, slid);
    const double ft = std::hypot(r.force.x(), r.force.y());
    EXPECT_LE(ft, 0.3 * r.normal_force * (1.0 + 1e-12));
    capped = capped || ft > 0.3 * r.normal_force * (1.0 - 1e-12);
  }
  EXPECT_TRUE(capped);
}

TEST(Burgers, MacroValuesBecomeMicroValuesPerContact) {
  // Chen, Huang and Shu's Table 1 (kTable1Keys).
  const Material m{"mastic", 2400, 1e7, 0.3};
  const std::string keys = kTable1Keys;
  const auto law = law_from_toml(keys, m, m);
  const auto& b = dynamic_cast<const BurgersLaw&>(*law);
  ASSERT_TRUE(b.params().use_macro);
  Elements n, s;
  b.elements(2e-3, n, s);  // R* = 2 mm: L = 2 R* = 4 mm
  EXPECT_DOUBLE_EQ(n.k_maxwell, 19.960e6 * 4e-3);
  EXPECT_DOUBLE_EQ(n.c_maxwell, 1030.856e6 * 4e-3);
  EXPECT_DOUBLE_EQ(n.k_kelvin, 19.255e6 * 4e-3);
  EXPECT_DOUBLE_EQ(n.c_kelvin, 3.717e6 * 4e-3);
  EXPECT_DOUBLE_EQ(s.k_maxwell, n.k_maxwell / 2.7);
  EXPECT_DOUBLE_EQ(s.c_kelvin, n.c_kelvin / 2.7);
  // A fixed contact length overrides 2 R*.
  const auto fixed = law_from_toml(keys + "contact_length = 0.01\n", m, m);
  dynamic_cast<const BurgersLaw&>(*fixed).elements(2e-3, n, s);
  EXPECT_DOUBLE_EQ(n.k_maxwell, 19.960e6 * 0.01);
  // Critical time step: sqrt(m / (E1 L)) with L = 2 r of the smallest particle (its wall contact).
  EXPECT_DOUBLE_EQ(b.critical_time_step(m, 1e-3, 2e-5), std::sqrt(2e-5 / (19.960e6 * 2e-3)));
  // And the micro form: the stiffer Maxwell spring.
  EXPECT_DOUBLE_EQ(::law().critical_time_step(m, 1e-3, 2e-5), std::sqrt(2e-5 / kNormal.k_maxwell));
  // The macro form creeps as the closed form of its derived elements.
  Driver d(b, 2e-3, 1e-3, 1e-3);
  const double f0 = 5.0;
  for (int k = 1; k <= 200; ++k) {
    const double u = d.overlap();
    const double g0 = d.probe(u).normal_force, g1 = d.probe(u + 1e-7).normal_force;
    d.step(u + (f0 - g0) / (g1 - g0) * 1e-7);
  }
  b.elements(2e-3, n, s);
  EXPECT_NEAR(d.overlap(), creep(n, f0, 0.2), 2e-3 * creep(n, f0, 0.2));
}

TEST(Burgers, MacroStepsMatchTheMicroLawOfTheSameElements) {
  // A macro law's contact steps with its unit-length coefficients scaled by L (contact/burgers.hpp): the same
  // forces, springs and energies to round-off as a micro law given that contact's elements, normal and shear, over
  // a loading path that slides part of the way; and the same bits whether the law kept the step's coefficients
  // (set_time_step) or computes them per evaluation.
  const Material m{"mastic", 2400, 1e7, 0.3};
  const auto macro = law_from_toml(kTable1Keys, m, m);
  const auto& b = dynamic_cast<const BurgersLaw&>(*macro);
  BurgersLaw kept(b.params());
  const double dt = 2e-6;
  kept.set_time_step(dt);
  Rng rng(5);
  for (double reff : {0.6e-3, 2.5e-3}) {
    BurgersLaw::Params p = b.params();
    p.use_macro = false;
    b.elements(reff, p.normal, p.shear);
    const BurgersLaw micro(p);
    double hm[8] = {}, hb[8] = {}, hk[8] = {};
    ContactKinematics k{};
    k.normal = Vec3(0, 0, 1);
    k.radius_eff = reff;
    k.mass_eff = 1e-5;
    k.dt = dt;
    double worst = 0.0;
    std::size_t slid = 0;
    for (int step = 0; step < 400; ++step) {
      k.overlap = 1e-6 * (1.0 + step / 40.0);
      k.rel_velocity = Vec3(rng.uniform(-0.5, 1.0), rng.uniform(-0.5, 0.5), 1e-6 / 40.0 / dt);
      k.normal = Vec3(0.01 * std::sin(0.01 * step), 0.0, 1.0).normalized();
      ContactResult rm, rb, rk;
      micro.evaluate(k, hm, rm);
      b.evaluate(k, hb, rb);
      kept.evaluate(k, hk, rk);
      ASSERT_EQ(std::memcmp(hb, hk, sizeof hb), 0) << step;
      ASSERT_EQ(std::memcmp(&rb.force, &rk.force, sizeof(Vec3)), 0) << step;
      ASSERT_EQ(rb.energy, rk.energy) << step;
      const double scale = rm.force.norm();
      ASSERT_GT(scale, 0.0);
      worst = std::max(worst, (rb.force - rm.force).norm() / scale);
      ASSERT_NEAR(rb.normal_force, rm.normal_force, 1e-12 * scale) << step;
      ASSERT_NEAR(rb.stiffness, rm.stiffness, 1e-12 * rm.stiffness) << step;
      ASSERT_NEAR(rb.energy, rm.energy, 1e-11 * rm.energy) << step;
      // Slots 0-2 and 6 hold forces (N), 3-5 and 7 Kelvin displacements (m, against the overlap's 1e-6 m).
      for (int c = 0; c < 8; ++c)
        ASSERT_NEAR(hb[c], hm[c], (c < 3 || c == 6) ? 1e-12 * scale : 1e-11 * 1e-6) << step << " slot " << c;
      slid += (rm.force - rm.normal_force * -k.normal).norm() >= 0.5 * rm.normal_force * (1 - 1e-12);
    }
    EXPECT_LT(worst, 1e-12) << reff;
    EXPECT_GT(slid, 10u) << "part of the path slides (the Coulomb cap)";
    EXPECT_LT(slid, 390u) << "and part sticks";
  }
}

TEST(Burgers, MicroAndMacroKeysAreExclusive) {
  const Material m{"mastic", 2400, 1e7, 0.3};
  auto error_of = [&](const std::string& keys) {
    try {
      law_from_toml(keys, m, m);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    ADD_FAILURE() << "loaded:\n" << keys;
    return std::string();
  };
  const std::string both = error_of(R"(model = "burgers"
kn_kelvin = 1.0
maxwell_modulus = 1.0
friction = 0.5
)");
  EXPECT_NE(both.find("keys.toml:3: key 'interaction.maxwell_modulus': the macro values cannot be given with the "
                      "micro values"),
            std::string::npos)
      << both;
  const std::string neither = error_of("model = \"burgers\"\nfriction = 0.5\n");
  EXPECT_NE(neither.find("key 'interaction': missing the Burger's parameters: give either the eight micro values"),
            std::string::npos)
      << neither;
  const std::string partial = error_of(R"(model = "burgers"
kn_kelvin = 1.0
cn_kelvin = 1.0
kn_maxwell = 1.0
cn_maxwell = 1.0
ks_kelvin = 1.0
cs_kelvin = 1.0
ks_maxwell = 1.0
friction = 0.5
tension = "yes"
)");
  EXPECT_NE(partial.find("key 'interaction.cs_maxwell': missing; expected a number > 0"), std::string::npos) << partial;
  EXPECT_NE(partial.find("keys.toml:10: key 'interaction.tension': expected true or false, got a string"),
            std::string::npos)
      << partial;
}

TEST(Burgers, ANewContactStartsFromTouching) {
  // Surfaces that meet during a step: only the overlap reached, not the whole approach v_n dt, loads the contact.
  const BurgersLaw b = law();
  Driver d(b, kReff, kMeff, 1e-4);
  EXPECT_FALSE(d.step(-3e-6).active);
  const BurgersLaw::Step s = BurgersLaw::step_coefficients(kNormal, 1e-4);
  EXPECT_DOUBLE_EQ(d.step(1e-6).normal_force, s.inv_c * 1e-6);  // not 4e-6
  const double ukn = d.history()[7], fn = d.history()[6];
  EXPECT_DOUBLE_EQ(d.step(2e-6).normal_force, (1e-6 + s.kelvin * ukn - s.d * fn) * s.inv_c);  // then v_n dt
}

namespace {

/// Stones and mastic balls poured into a box and left to settle, as in the gyratory scenes with Burger's mastic
/// (studies/burgers_mastic_runs.sh): stone against stone Hertz-Mindlin with epsd rolling resistance, every contact that
/// involves the mastic Burger's law (Chen, Huang and Shu's Table 1 mid values, macro form), under 20 g so that it
/// settles in a few thousand steps. Built the same way each call; `whole` sets World::pair_range()'s whole-range passes
/// for the settling.
World burgers_mixture(int steps, bool whole = true) {
  detail::set_whole_family_passes(whole);
  World w;
  add_material(w, "stone", 2650, 5e7, 0.25);
  add_material(w, "mastic", 2300, 2e7, 0.35);
  const Material& s = w.materials[0];
  BurgersLaw::Params p;
  p.use_macro = true;
  p.macro = {21.025e6, 1170.580e6, 22.261e6, 4.622e6, 0.35, 0.0};
  p.friction = 0.3;
  w.interactions.set(0, 0,
                     std::make_unique<RollingResistance>(std::make_unique<HertzMindlinLaw>(s, s, 0.3, 0.5),
                                                         RollingResistance::Params{0.3, RollingModel::Epsd, 2e-6}));
  w.interactions.set(0, 1, std::make_unique<BurgersLaw>(p));
  w.interactions.set(1, 1, std::make_unique<BurgersLaw>(p));
  const double L = 0.03;
  open_box(w, L);
  Rng rng(23);
  pour_two_materials(w, L, 1200, 2, 0.0018, 2650, 0.001, 2300, rng);
  w.settings.gravity = Vec3(0.0, 0.0, -200.0);  // settles in a few thousand steps
  w.initialize(0.3 * w.critical_time_step());
  for (int k = 0; k < steps; ++k) w.step();
  detail::set_whole_family_passes(true);
  return w;
}

}  // namespace

TEST(Burgers, HertzFamilyKernelLeavesBurgersContactsOfAMixtureAsTheyAre) {
  // The Hertz family's kernel over the whole contact list of the mixture, its rows gathered per contact with
  // Burger's law's rows all zeros (it has no family), with the hand-written AVX-512 kernel and with the vectoriser's
  // loop, from a start off a multiple of eight: every array of Burger's contacts holds what it held (history included),
  // and every Hertz-Mindlin contact the bits of its own law's pair_batch() alone.
  const World w = burgers_mixture(6000);
  const ContactSet& c = w.particle_contacts();
  const auto& laws = w.interactions.laws();
  const std::size_t n = c.size();
  std::vector<double> rows(laws.size() * kFamilyRow);
  const PairFamily* family = nullptr;
  std::vector<bool> member(laws.size());
  for (std::size_t l = 0; l < laws.size(); ++l) {
    const PairFamily* f = laws[l]->pair_family(rows.data() + kFamilyRow * l);
    member[l] = f != nullptr;
    if (f) family = f;
  }
  ASSERT_NE(family, nullptr);
  ASSERT_EQ(c.stride, 8);  // Burger's eight history doubles
  // The one-law reference: each Hertz-Mindlin contact by its own law.
  PairOut ref;
  const PairBatch br = ref.batch(w);
  std::size_t loaded[2] = {0, 0}, switches = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (member[c.law[k]]) laws[c.law[k]]->pair_batch(br, k, k + 1);
    switches += k && member[c.law[k]] != member[c.law[k - 1]];
  }
  EXPECT_GT(switches, n / 5) << "Hertz-Mindlin and Burger's contacts should alternate along the list";
  for (bool hand : {true, false}) {
    SCOPED_TRACE(hand ? "hand-written kernel" : "the vectoriser's loop");
    if (hand && !detail::hand_hertz_available()) continue;
    detail::set_hand_kernels(hand);
    PairOut out;
    const PairBatch b = out.batch(w);
    // What Burger's contacts hold before the pass: their history and state from the run, and marks in the results.
    for (std::size_t k = 0; k < n; ++k) {
      out.f[k] = Vec3(1, 2, 3), out.ti[k] = Vec3(4, 5, 6), out.tj[k] = Vec3(7, 8, 9);
      out.fn[k] = 10, out.en[k] = 11;
    }
    const PairOut before = out;
    family->kernel(b, 0, 5, c.law.data(), rows.data(), static_cast<int>(laws.size()));
    family->kernel(b, 5, n, c.law.data(), rows.data(), static_cast<int>(laws.size()));
    detail::set_hand_kernels(true);
    for (std::size_t k = 0; k < n; ++k) {
      const PairOut& want = member[c.law[k]] ? ref : before;
      ASSERT_EQ(std::memcmp(&out.f[k], &want.f[k], sizeof(Vec3)), 0) << k;
      ASSERT_EQ(std::memcmp(&out.ti[k], &want.ti[k], sizeof(Vec3)), 0) << k;
      ASSERT_EQ(std::memcmp(&out.tj[k], &want.tj[k], sizeof(Vec3)), 0) << k;
      ASSERT_EQ(std::memcmp(&out.fn[k], &want.fn[k], sizeof(double)), 0) << k;
      ASSERT_EQ(std::memcmp(&out.en[k], &want.en[k], sizeof(double)), 0) << k;
      ASSERT_EQ(out.act[k], want.act[k]) << k;
      ASSERT_EQ(std::memcmp(&out.h[c.stride * k], &want.h[c.stride * k], c.stride * sizeof(double)), 0) << k;
      if (hand) loaded[member[c.law[k]]] += c.active[k] == 1;
    }
  }
  if (detail::hand_hertz_available()) {
    // not an empty comparison: both laws carry load in the settled bed
    EXPECT_GT(loaded[0], 150u) << "Burger's contacts";
    EXPECT_GT(loaded[1], 150u) << "Hertz-Mindlin contacts";
  }
}

TEST(Burgers, MixtureStepsTheSameWholeOrRunByRunAndOnTwoThreads) {
  // World::pair_range() hands the mixture's ranges to the family kernel whole (its runs are short among Burger's
  // contacts): the same bits as run by run, and on two threads as on one.
  RestoreThreadCount restore;
  omp_set_num_threads(1);
  const World ref = burgers_mixture(2500, false);
  const World whole = burgers_mixture(2500, true);
  omp_set_num_threads(2);
  const World two = burgers_mixture(2500, true);
  // The list is the kind the whole-range pass is for: Hertz-Mindlin at least a quarter, in runs under 16 on average.
  const ContactSet& c = whole.particle_contacts();
  const auto& laws = whole.interactions.laws();
  std::vector<bool> member(laws.size());
  for (std::size_t l = 0; l < laws.size(); ++l) {
    double row[kFamilyRow];
    member[l] = laws[l]->pair_family(row) != nullptr;
  }
  std::size_t members = 0, runs = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    members += member[c.law[k]];
    runs += member[c.law[k]] && !(k > 0 && member[c.law[k - 1]]);
  }
  EXPECT_GE(4 * members, c.size());
  EXPECT_LT(members, 16 * runs);
  EXPECT_TRUE(same_bits(ref.particles.x, whole.particles.x));
  EXPECT_TRUE(same_bits(ref.particles.v, whole.particles.v));
  EXPECT_TRUE(same_bits(ref.particles.omega, whole.particles.omega));
  EXPECT_TRUE(same_bits(ref.particles.x, two.particles.x));
  EXPECT_TRUE(same_bits(ref.particles.omega, two.particles.omega));
  EXPECT_FALSE(same_bits(ref.particles.x, burgers_mixture(10).particles.x)) << "the bed moved";
}

namespace {

/// The law of `law()` with a skeleton of E* = `youngs_eff` past an overlap of `ratio` R*, undamped.
BurgersLaw skeleton_law(double ratio, double youngs_eff) {
  BurgersLaw::Params p = law().params();
  p.skeleton.overlap_ratio = ratio;
  p.skeleton.youngs_eff = youngs_eff;
  return BurgersLaw(p);
}

/// Hertz's force 4/3 E* sqrt(R*) x^(3/2) on the overlap x past the skeleton's start.
double skeleton_force(double youngs_eff, double reff, double x) {
  return x > 0.0 ? 4.0 / 3.0 * youngs_eff * std::sqrt(reff) * std::pow(x, 1.5) : 0.0;
}

/// Steps the driver to the overlap at which the normal force is f0 (secant iterations on probes).
void step_at_force(Driver& d, double f0) {
  double u = d.overlap(), h = 1e-8;
  for (int it = 0; it < 6; ++it) {
    const double g0 = d.probe(u).normal_force, g1 = d.probe(u + h).normal_force;
    const double next = u + (f0 - g0) / (g1 - g0) * h;
    if (std::abs(next - u) < 1e-15) break;
    h = std::max(1e-12, 0.1 * std::abs(next - u));
    u = next;
  }
  d.step(u);
}

}  // namespace

TEST(Burgers, SkeletonUnderAHeldOverlapAddsTheHertzForceToTheRelaxingSeriesModel) {
  // A held overlap past the skeleton's start: the series model relaxes as its closed form, the skeleton keeps
  // Hertz's force on the overlap beyond delta_s, so the force tends to that alone.
  const double ratio = 0.1, es = 3e7, dt = 5e-4;
  const BurgersLaw b = skeleton_law(ratio, es);
  Driver d(b, kReff, kMeff, dt);
  const double u0 = ratio * kReff + 1e-4;
  const double hertz = skeleton_force(es, kReff, 1e-4);
  double worst = 0.0;
  const long steps = std::lround(12.0 / dt);
  for (long s = 1; s <= steps; ++s) {
    const ContactResult& r = d.step(u0);
    const double t = s * dt;
    worst = std::max(
        worst, std::abs(r.normal_force - hertz - relaxation(kNormal, u0, t - 0.5 * dt)) / (kNormal.k_maxwell * u0));
    if (s == steps) {
      EXPECT_NEAR(r.normal_force, hertz, 1e-3 * hertz);  // eight relaxation times (1 / |z1|): the skeleton alone
      // The tangent stiffness has the skeleton's 2 E* a; the stored energy its 2/5 F x.
      EXPECT_NEAR(r.stiffness - BurgersLaw::step_coefficients(kNormal, dt).inv_c, 2.0 * es * std::sqrt(kReff * 1e-4),
                  1e-9 * r.stiffness);
      EXPECT_GT(r.energy, 0.4 * hertz * 1e-4 * (1.0 - 1e-12));
    }
  }
  std::printf("skeleton, held overlap: force error %.3g of K_m u0\n", worst);
  EXPECT_LT(worst, 2e-4);
  // Short of the skeleton's start it is the plain law, bit for bit.
  const BurgersLaw bare = law();
  Driver plain(bare, kReff, kMeff, dt), with(b, kReff, kMeff, dt);
  for (int s = 1; s <= 100; ++s)
    EXPECT_EQ(plain.step(0.9 * ratio * kReff * s / 100.0).normal_force,
              with.step(0.9 * ratio * kReff * s / 100.0).normal_force);
}

TEST(Burgers, SkeletonStopsTheCreepWhereItAloneCarriesTheLoad) {
  // Under a held force the plain law creeps without end (t / C_m). With the skeleton the overlap follows the
  // creep's closed form until it reaches delta_s, then approaches delta_inf = delta_s + (3 F / (4 E* sqrt(R*)))^(2/3)
  // from below and never passes it.
  const double ratio = 0.1, es = 3e7, dt = 1e-3, f0 = 2.0;
  const BurgersLaw b = skeleton_law(ratio, es);
  const BurgersLaw bare = law();
  Driver d(b, kReff, kMeff, dt), plain(bare, kReff, kMeff, dt);
  const double ds = ratio * kReff;
  const double bound = ds + std::pow(3.0 * f0 / (4.0 * es * std::sqrt(kReff)), 2.0 / 3.0);
  double before = 0.0, prev = 0.0;
  for (long s = 1; s <= 15000; ++s) {
    step_at_force(d, f0);
    step_at_force(plain, f0);
    const double t = s * dt;
    ASSERT_LE(d.overlap(), bound * (1.0 + 1e-9)) << t;
    ASSERT_GE(d.overlap(), prev - 1e-15) << t;
    prev = d.overlap();
    if (d.overlap() < ds && t >= 0.05)
      before = std::max(before, std::abs(d.overlap() - creep(kNormal, f0, t)) / creep(kNormal, f0, t));
  }
  std::printf("skeleton creep: %.4g of the bound at 15 s (plain law %.3g of it); before the skeleton, %.3g off\n",
              d.overlap() / bound, plain.overlap() / bound, before);
  EXPECT_GT(before, 0.0) << "the creep was measured before the skeleton took load";
  EXPECT_LT(before, 1e-2);
  EXPECT_NEAR(d.overlap(), bound, 1e-3 * bound);
  EXPECT_GT(plain.overlap(), 4.0 * bound);  // the plain law went on
}

TEST(Burgers, SkeletonOfTheScenesKeysHoldsASphereOnAWallAtItsBound) {
  // From the scene's keys: E* from the materials (mastic on steel), damped for e = 0.5. A sphere creeping on a wall
  // under gravity comes to rest at the bound of the skeleton, with the particle's Rayleigh time in the time step.
  const double R = 5e-2, m = 1e-2, rho = m / (4.0 / 3.0 * kPi * R * R * R);
  World w;
  add_material(w, "mastic", rho, 1e7, 0.3);
  add_material(w, "steel", 7800, 2e11, 0.3);
  const std::string keys = R"(model = "burgers"
kn_kelvin = 2e4
cn_kelvin = 2e3
kn_maxwell = 5e4
cn_maxwell = 2e4
ks_kelvin = 1e4
cs_kelvin = 1e3
ks_maxwell = 2e4
cs_maxwell = 1e4
friction = 0.5
skeleton_overlap_ratio = 0.001
skeleton_restitution = 0.5
)";
  auto l = law_from_toml(keys, w.materials[0], w.materials[1]);
  const auto& b = dynamic_cast<const BurgersLaw&>(*l);
  const double es = hertz_moduli(w.materials[0], w.materials[1], 0.0).youngs_eff;
  EXPECT_EQ(b.params().skeleton.youngs_eff, es);
  EXPECT_GT(b.params().skeleton.damping, 0.0);
  EXPECT_EQ(b.critical_time_step(w.materials[0], R, m), limited_rayleigh_time(w.materials[0], R, 0.0));
  w.interactions = InteractionTable();
  w.interactions.resize(2);
  w.interactions.set(0, 1, std::move(l));
  const double fn = 0.5;
  w.settings.gravity = Vec3(0.0, 0.0, -fn / m);
  w.settings.viscous_damping = 0.6 * std::sqrt(kNormal.k_maxwell / m);
  w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ(), 1));
  w.particles.add_sphere(Vec3(0, 0, R), R, rho, 0);
  w.initialize(5e-5);
  while (w.time() < 20.0) w.step();
  const double bound = 0.001 * R + std::pow(3.0 * fn / (4.0 * es * std::sqrt(R)), 2.0 / 3.0);
  const double overlap = R - w.particles.x[0].z();
  std::printf("skeleton on a wall: overlap %.6g of the bound\n", overlap / bound);
  EXPECT_NEAR(overlap, bound, 1e-3 * bound);
  // A restitution without the skeleton it damps is an error naming the key.
  try {
    law_from_toml(
        "model = \"burgers\"\nkn_kelvin = 1\ncn_kelvin = 1\nkn_maxwell = 1\ncn_maxwell = 1\nks_kelvin = 1\n"
        "cs_kelvin = 1\nks_maxwell = 1\ncs_maxwell = 1\nskeleton_restitution = 0.5\n",
        w.materials[0], w.materials[0]);
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("keys.toml:10: key 'interaction.skeleton_restitution': only with "
                                         "skeleton_overlap_ratio"),
              std::string::npos)
        << e.what();
  }
}
