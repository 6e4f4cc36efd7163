// Hertz-Mindlin with JKR adhesion (contact/hertz_jkr.hpp) against the JKR closed forms: the loading curve F(delta),
// snap-off at delta_c under displacement control (directly and between two spheres in a World, which needs the
// law's reach in the neighbour search), pull-off at -(3/2) pi w R* under force control (a sphere pulled off a wall),
// and the zero-adhesion limit, which is hertz_mindlin. Also the Hertz stiffness limit (Liu et al. 2022).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "law_util.hpp"
#include "pavedem/contact/hertz_jkr.hpp"
#include "util.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

constexpr double kE = 5e7, kNu = 0.25, kW = 0.01;  // Liu et al. 2022: 10 mJ/m^2
const Material kMat{"mastic", 2500.0, kE, kNu};

HertzMindlinJkrLaw jkr(double w = kW, double e = 1.0, double mu = 0.5) {
  HertzMindlinJkrLaw::Params p;
  p.hertz = {effective_youngs(kMat, kMat), effective_shear(kMat, kMat), e, mu};
  p.work_of_adhesion = w;
  return HertzMindlinJkrLaw(p);
}

}  // namespace

TEST(Jkr, LoadingCurveFollowsTheClosedForm) {
  // F(a) = 4 E* a^3 / (3 R*) - sqrt(8 pi w E* a^3), delta(a) = a^2 / R* - sqrt(2 pi w a / E*), on the stable branch
  // a > a_c = (pi w R*^2 / (8 E*))^(1/3), where d delta / da = 0 (snap-off under displacement control).
  const HertzMindlinJkrLaw law = jkr();
  const double R = 2.5e-3, es = effective_youngs(kMat, kMat);
  const double ac = std::cbrt(kPi * kW * R * R / (8.0 * es));
  Driver d(law, R, 1e-3, 1e-6);
  d.step(0.0);  // touch: the contact is made
  double worst = 0.0;
  for (int k = 400; k >= 0; --k) {  // unloading from a = 40 a_c to 1.001 a_c
    const double a = ac * (1.001 + 39.0 * k / 400.0);
    const double delta = a * a / R - std::sqrt(2.0 * kPi * kW * a / es);
    const double f = 4.0 * es * a * a * a / (3.0 * R) - std::sqrt(8.0 * kPi * kW * es * a * a * a);
    const ContactResult& r = d.probe(delta);  // at rest: no damping either way
    ASSERT_TRUE(r.active) << k;
    worst = std::max(worst, std::abs(r.normal_force - f));
    EXPECT_NEAR(law.contact_radius(delta, R), a, 1e-7 * a) << k;  // ill-conditioned near a_c
    d.step(delta);
  }
  EXPECT_LT(worst, 1e-9 * 1.5 * kPi * kW * R);
  // At touching the force is -(4/3) pi w R*; the largest tension (at a = (9 pi w R*^2 / (8 E*))^(1/3)) is the
  // pull-off force -(3/2) pi w R*; the energy is the potential of the force (dU/d delta = F).
  EXPECT_NEAR(d.probe(0.0).normal_force, -4.0 / 3.0 * kPi * kW * R, 1e-10 * kW * R);
  double least = 0.0;
  for (int k = 0; k <= 4000; ++k)
    least = std::min(least, d.probe(law.snap_off_overlap(R) * (1.0 - k / 4000.0)).normal_force);
  EXPECT_NEAR(least, law.pull_off_force(R), 1e-6 * std::abs(law.pull_off_force(R)));
  const double h = 1e-10, x = 2e-7;
  EXPECT_NEAR((d.probe(x + h).energy - d.probe(x - h).energy) / (2 * h), d.probe(x).normal_force,
              1e-5 * std::abs(d.probe(x).normal_force));
}

TEST(Jkr, SnapsOffAtDeltaCUnderDisplacementControl) {
  const HertzMindlinJkrLaw law = jkr();
  const double R = 2.5e-3;
  const double dc = law.snap_off_overlap(R);
  EXPECT_NEAR(dc, -0.75 * std::cbrt(kPi * kPi * kW * kW * R / std::pow(effective_youngs(kMat, kMat), 2)), 1e-20);
  // Not made in a gap: approaching from a gap gives no force until the surfaces touch.
  Driver d(law, R, 1e-3, 1e-6);
  EXPECT_FALSE(d.step(0.5 * dc).active);
  EXPECT_TRUE(d.step(0.0).active);
  // Pulled apart in small steps: holds down to delta_c, with -(5/6) pi w R* there, then lets go.
  const double step = -dc * 1e-4;
  double last_active = 0.0, last_force = 0.0;
  for (double delta = 1e-8; delta > 2.0 * dc; delta -= step) {
    const ContactResult& r = d.step(delta);
    if (!r.active) break;
    last_active = delta;
    last_force = r.normal_force;
  }
  EXPECT_GE(last_active, dc);
  EXPECT_LT(last_active - step, dc);
  EXPECT_LT(last_force, 0.0);
  for (double v : d.history()) EXPECT_EQ(v, 0.0);
  // Broken: it does not re-form in the gap, only on touching again.
  EXPECT_FALSE(d.step(0.5 * dc).active);
  EXPECT_TRUE(d.step(1e-9).active);
  // The force at delta_c is -(5/6) pi w R* (approached closely: near delta_c it changes as sqrt(delta - delta_c)).
  const ContactResult& r = d.step(dc * (1.0 - 1e-12));
  ASSERT_TRUE(r.active);
  EXPECT_NEAR(r.normal_force, -5.0 / 6.0 * kPi * kW * R, 1e-4 * kW * R);
  EXPECT_FALSE(d.step(dc * (1.0 + 1e-9)).active);
}

TEST(Jkr, TwoSpheresStayBondedIntoTheGapUntilDeltaC) {
  // Heavy spheres pulled apart at a constant speed: the pair must stay a contact candidate (the law's reach) and
  // carry tension until the gap reaches |delta_c|.
  World w;
  const double R = 5e-3, rho = 1e12;
  add_material(w, "mastic", rho, kE, kNu);
  w.settings.gravity = Vec3::Zero();
  HertzMindlinJkrLaw::Params p;
  p.hertz = {effective_youngs(w.materials[0], w.materials[0]), effective_shear(w.materials[0], w.materials[0]), 1.0,
             0.5};
  p.work_of_adhesion = kW;
  w.interactions.set(0, 0, std::make_unique<HertzMindlinJkrLaw>(p));
  const double v = 1e-4;
  w.particles.add_sphere(Vec3(0, 0, 0), R, rho, 0, Vec3(-v, 0, 0));
  w.particles.add_sphere(Vec3(2 * R - 1e-8, 0, 0), R, rho, 0, Vec3(v, 0, 0));
  w.initialize(1e-6);
  const auto& law = dynamic_cast<const HertzMindlinJkrLaw&>(*w.interactions.laws()[0]);
  EXPECT_NEAR(law.reach(), -law.snap_off_overlap(R), 1e-6 * law.reach());  // prepared for the largest radius
  const double dc = law.snap_off_overlap(R / 2);
  double last = 1.0, least = 0.0;
  for (int s = 0; s < 3000; ++s) {
    w.step();
    const double overlap = 2 * R - (w.particles.x[1] - w.particles.x[0]).norm();
    if (w.particle_contacts().size() == 1 && w.particle_contacts().active[0] == 1) {
      last = overlap;
      least = std::min(least, w.particle_contacts().normal_force[0]);
    }
  }
  std::printf("pair: last bonded overlap %.6g m, delta_c %.6g m\n", last, dc);
  EXPECT_GE(last, dc);
  EXPECT_LT(last, dc + 2.5 * v * 1e-6);
  EXPECT_NEAR(least, law.pull_off_force(R / 2), 1e-3 * std::abs(law.pull_off_force(R / 2)));
}

TEST(Jkr, PullOffUnderForceControlIsThreeHalvesPiWR) {
  // A sphere adhering to a floor is pulled off by a slowly growing upward body force; the contact gives way at the
  // pull-off force -(3/2) pi w R (R* = R against a wall). No contact damping (it would add tension while the sphere
  // leaves): a global viscous damping settles the sphere instead.
  World w;
  const double R = 5e-3, rho = 2500.0;
  add_material(w, "mastic", rho, kE, kNu);
  HertzMindlinJkrLaw::Params p;
  p.hertz = {effective_youngs(w.materials[0], w.materials[0]), effective_shear(w.materials[0], w.materials[0]), 1.0,
             0.5};
  p.work_of_adhesion = kW;
  w.interactions.set(0, 0, std::make_unique<HertzMindlinJkrLaw>(p));
  w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  w.particles.add_sphere(Vec3(0, 0, R), R, rho, 0);
  w.settings.gravity = Vec3::Zero();
  w.settings.viscous_damping = 300.0;  // 1/s: about 0.1 of critical on the contact near equilibrium
  const double m = w.particles.mass[0];
  const double dt = 0.1 * w.critical_time_step();
  w.initialize(dt);
  const auto& law = dynamic_cast<const HertzMindlinJkrLaw&>(*w.interactions.laws()[0]);
  const double fc = -law.pull_off_force(R);
  const double settle = 0.05, rate = fc / 2.0;  // N/s: 2 s to reach the pull-off force
  double least = 0.0, pull_at_release = -1.0;
  while (w.time() < settle + 3.0) {
    const double pull = w.time() > settle ? rate * (w.time() - settle) : 0.0;
    w.settings.gravity = Vec3(0, 0, pull / m);
    w.step();
    if (w.wall_contacts().active[0] == 1) {
      least = std::min(least, w.wall_contacts().normal_force[0]);
    } else if (w.time() > settle) {
      pull_at_release = pull;
      break;
    }
  }
  std::printf("pull-off: largest tension %.6g N, pull at release %.6g N, (3/2) pi w R = %.6g N\n", -least,
              pull_at_release, fc);
  EXPECT_LE(-least, fc * (1.0 + 1e-9));  // the force-displacement curve's minimum
  EXPECT_GT(-least, fc * (1.0 - 1e-3));
  // The release lags a little: the sphere needs time to run from the force minimum out to delta_c.
  EXPECT_GT(pull_at_release, fc);
  EXPECT_LT(pull_at_release, 1.02 * fc);
}

TEST(Jkr, ZeroAdhesionIsHertzMindlin) {
  // Law by law on the same kinematics: identical results and history, bit for bit.
  const HertzMindlinJkrLaw zero = jkr(0.0, 0.6, 0.4);
  const HertzMindlinLaw hm(kMat, kMat, 0.6, 0.4);
  Rng rng(11);
  std::vector<double> h1(4, 0.0), h2(3, 0.0);
  for (int k = 0; k < 2000; ++k) {
    ContactKinematics kin;
    kin.normal = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    kin.overlap = rng.uniform(-1e-5, 1e-4);
    kin.rel_velocity = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    kin.rel_omega = Vec3::Zero();
    kin.radius_eff = 2.5e-3;
    kin.mass_eff = 1e-3;
    kin.dt = 1e-6;
    ContactResult a, b;
    zero.compute(kin, h1.data(), a);
    hm.compute(kin, h2.data(), b);
    ASSERT_EQ(a.force, b.force) << k;
    ASSERT_EQ(a.normal_force, b.normal_force) << k;
    ASSERT_EQ(a.energy, b.energy) << k;
    ASSERT_EQ(a.active, b.active) << k;
    ASSERT_TRUE(h1[0] == h2[0] && h1[1] == h2[1] && h1[2] == h2[2]) << k;
  }
  // And a small adhesion is a small change of a loaded contact (F_JKR -> F_Hertz as w -> 0).
  Driver dz(zero, 2.5e-3, 1e-3, 1e-6), ds(jkr(1e-8, 0.6, 0.4), 2.5e-3, 1e-3, 1e-6);
  dz.step(1e-5);
  ds.step(1e-5);
  const double fh = dz.step(1e-5).normal_force, fs = ds.step(1e-5).normal_force;  // at rest
  EXPECT_GT(fh, fs);
  EXPECT_NEAR(fs, fh, 2e-3 * fh);
}

TEST(Jkr, StiffnessLimitCapsTheContactModulus) {
  // Liu et al. 2022: "limit value of Hertzian stiffness" 100 MPa with JKR, 2000 MPa for tools; read as a cap on E*.
  const Material stone{"stone", 2650.0, 5e10, 0.25}, steel{"steel", 7800, 2.1e11, 0.3};
  const auto hm = law_from_toml("model = \"hertz_mindlin\"\nrestitution = 0.5\nfriction = 0.7\nstiffness_limit = 2e9\n",
                                stone, steel);
  const auto& h = dynamic_cast<const HertzMindlinLaw&>(*hm);
  EXPECT_DOUBLE_EQ(h.params().youngs_eff, 2e9);
  EXPECT_DOUBLE_EQ(h.params().shear_eff / h.params().youngs_eff,
                   effective_shear(stone, steel) / effective_youngs(stone, steel));
  // Softer contacts allow a longer step: the Rayleigh time grows as sqrt(E*_self / limit).
  const double self = 5e10 / (2.0 * (1.0 - 0.25 * 0.25));
  EXPECT_NEAR(h.critical_time_step(stone, 1e-3, 1.0), rayleigh_time(stone, 1e-3) * std::sqrt(self / 2e9), 1e-18);
  // A limit above E* changes nothing.
  const auto loose = law_from_toml(
      "model = \"hertz_mindlin\"\nrestitution = 0.5\nfriction = 0.7\nstiffness_limit = 1e12\n", stone, steel);
  EXPECT_DOUBLE_EQ(dynamic_cast<const HertzMindlinLaw&>(*loose).params().youngs_eff, effective_youngs(stone, steel));
  EXPECT_DOUBLE_EQ(loose->critical_time_step(stone, 1e-3, 1.0), rayleigh_time(stone, 1e-3));
  // JKR with the limit: the adhesion uses the limited modulus too (snap-off grows as E*^(-2/3)).
  const auto j = law_from_toml(
      "model = \"hertz_mindlin_jkr\"\nrestitution = 0.5\nfriction = 0.65\n"
      "work_of_adhesion = 0.01\nstiffness_limit = 1e8\n",
      stone, stone);
  const auto& jl = dynamic_cast<const HertzMindlinJkrLaw&>(*j);
  EXPECT_DOUBLE_EQ(jl.params().hertz.youngs_eff, 1e8);
  EXPECT_NEAR(jl.snap_off_overlap(1e-3), -0.75 * std::cbrt(kPi * kPi * 1e-4 * 1e-3 / 1e16), 1e-20);
  Driver d(*hm, 1e-3, 1e-3, 1e-7);
  d.step(1e-5);
  const double f = 4.0 / 3.0 * 2e9 * std::sqrt(1e-3) * std::pow(1e-5, 1.5);
  EXPECT_NEAR(d.step(1e-5).normal_force, f, 1e-12 * f);  // at rest: no damping
}
