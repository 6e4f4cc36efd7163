// Binder film bond (contact/binder_film.hpp) and rolling resistance (contact/rolling.hpp) against closed forms; the
// film derived from a binder content; and, for every law, that a mirrored history continues the same contact seen
// from the other particle (particles are renumbered during runs).
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "law_util.hpp"
#include "pavedem/contact/binder_film.hpp"
#include "pavedem/contact/hertz_hand.hpp"
#include "pavedem/contact/rolling.hpp"
#include "pavedem/contact/hertz_mindlin.hpp"
#include "pavedem/io/scene.hpp"
#include "pavedem/scenario/fill.hpp"
#include "util.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

const std::string kBinderKeys = R"(model = "binder_film"
normal_stiffness = 1.0e5
restitution = 1.0
friction = 0.5
bond_normal_damping = 2.0
bond_shear_damping = 1.0
)";

Material filmed(double t) {
  Material m{"mastic", 2500.0, 1e7, 0.3};
  m.film_thickness = t;
  return m;
}

}  // namespace

TEST(BinderFilm, BondActsWithinTheFilmsAndBreaksBeyond) {
  const auto law = law_from_toml(kBinderKeys, filmed(2e-5), filmed(3e-5));
  EXPECT_DOUBLE_EQ(law->reach(), 5e-5);  // the sum of the two films
  Driver d(*law, 2.5e-3, 1e-3, 1e-6);
  // Approaching from a gap of 60 um: nothing until the films meet at 50 um.
  EXPECT_FALSE(d.step(-6e-5).active);
  EXPECT_FALSE(d.step(-5e-5).active);
  // Inside the films: the dashpots, both ways.
  const ContactResult& in = d.step(-4e-5, 1e-7);  // approach at 10 m/s, sliding at 0.1 m/s
  ASSERT_TRUE(in.active);
  EXPECT_DOUBLE_EQ(in.normal_force, 2.0 * 10.0);
  EXPECT_DOUBLE_EQ(in.force.x(), -1.0 * 0.1);
  const ContactResult& away = d.step(-4.5e-5, 1e-7);  // separating at 5 m/s: the bond pulls (tension)
  EXPECT_DOUBLE_EQ(away.normal_force, -2.0 * 5.0);
  EXPECT_DOUBLE_EQ(away.force.z(), 2.0 * 5.0);  // on i, towards j
  // Touching: the elastic contact in parallel.
  d.step(0.0);
  const ContactResult& touch = d.step(1e-5);
  EXPECT_DOUBLE_EQ(touch.normal_force, 1e5 * 1e-5 + 2.0 * 10.0);
  // Beyond the films the bond is broken, and it forms again when they meet.
  EXPECT_TRUE(d.step(-4.9e-5).active);  // still within 50 um
  EXPECT_FALSE(d.step(-5.1e-5).active);
  EXPECT_TRUE(d.step(-4.9e-5).active);
}

/// A world without gravity of one material ("mastic", density rho, films of thickness t) whose contacts are the
/// binder-film law of `p` (its elastic part a stiff lossless spring: k_n 1e5, k_t 2e4, friction 0.5).
World filmed_world(double rho, double t, BinderFilmLaw::Params p) {
  World w;
  add_material(w, "mastic", rho, 1e7, 0.3);
  w.materials[0].film_thickness = t;
  w.settings.gravity = Vec3::Zero();
  p.elastic = LinearLaw::Params{1e5, 2e4, 1.0, 0.5};
  w.interactions.set(0, 0, std::make_unique<BinderFilmLaw>(p, 0.0));  // the film comes from prepare()
  return w;
}

TEST(BinderFilm, DissipatesAsItsViscosityImplies) {
  // Two spheres (and a sphere and a wall) in the film range part with relative speed v0: m* dv = -c_bn ds, so they
  // leave the range of width h = t_a + t_b - g0 with v0 - c_bn h / m*, having dissipated m* (v0^2 - v1^2) / 2.
  for (bool wall : {false, true}) {
    const double R = 5e-3, rho = 2500.0, t = 2e-5, c = 0.05;
    BinderFilmLaw::Params p;
    p.bond_normal_damping = c;
    p.bond_shear_damping = c;
    World w = filmed_world(rho, t, p);
    const double g0 = 1e-5, v0 = 0.1;
    double m_eff;
    if (wall) {
      w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
      w.particles.add_sphere(Vec3(0, 0, R + g0), R, rho, 0, Vec3(0, 0, v0));
      m_eff = w.particles.mass[0];
    } else {
      w.particles.add_sphere(Vec3(0, 0, 0), R, rho, 0, Vec3(0, 0, -0.5 * v0));
      w.particles.add_sphere(Vec3(0, 0, 2 * R + g0), R, rho, 0, Vec3(0, 0, 0.5 * v0));
      m_eff = 0.5 * w.particles.mass[0];
    }
    const double dt = 1e-7;
    w.initialize(dt);
    const double h = 2 * t - g0;  // the wall has a film too: it is of the same material
    const double v1 = v0 - c * h / m_eff;
    ASSERT_GT(v1, 0.2 * v0);
    auto rel_speed = [&] { return wall ? w.particles.v[0].z() : w.particles.v[1].z() - w.particles.v[0].z(); };
    auto gap = [&] { return wall ? w.particles.x[0].z() - R : (w.particles.x[1] - w.particles.x[0]).norm() - 2 * R; };
    const double e0 = w.energy().kinetic;
    while (gap() < h + g0 + 2e-6) w.step();
    const double e1 = w.energy().kinetic;
    std::printf("%s: exit speed %.6g m/s (closed form %.6g), dissipated %.6g J (closed form %.6g)\n",
                wall ? "sphere-wall" : "sphere-sphere", rel_speed(), v1, e0 - e1, 0.5 * m_eff * (v0 * v0 - v1 * v1));
    EXPECT_NEAR(rel_speed(), v1, 2e-3 * (v0 - v1));
    EXPECT_NEAR(e0 - e1, 0.5 * m_eff * (v0 * v0 - v1 * v1), 2e-3 * 0.5 * m_eff * (v0 * v0 - v1 * v1));
    // Broken: the speed stays.
    const double v = rel_speed();
    for (int k = 0; k < 1000; ++k) w.step();
    EXPECT_EQ(rel_speed(), v);
  }
}

TEST(BinderFilm, BondSpringsFormUnstretchedActInParallelAndBreakBeyondTheFilms) {
  // Wang et al. 2021's bond (their Fig. 3): normal and shear springs with their dashpots, in parallel with the
  // elastic contact; formed unstretched where the films meet, broken beyond them, formed again unstretched.
  const auto law = law_from_toml(kBinderKeys + "bond_normal_stiffness = 2.0e4\nbond_shear_stiffness = 1.0e4\n",
                                 filmed(2e-5), filmed(3e-5));
  EXPECT_EQ(law->history_size(), 8);
  Driver d(*law, 2.5e-3, 1e-3, 1e-6);
  EXPECT_FALSE(d.step(-6e-5).active);
  // Formed at a gap of 40 um, approaching at 20 m/s: the springs unstretched, the dashpot alone (c_bn = 2).
  const ContactResult& formed = d.step(-4e-5);
  ASSERT_TRUE(formed.active);
  EXPECT_DOUBLE_EQ(formed.normal_force, 2.0 * 20.0);
  EXPECT_DOUBLE_EQ(formed.energy, 0.0);
  // 10 um closer at 10 m/s, sliding 0.1 um at 0.1 m/s: k_bn 10 um + c_bn 10; -k_bs 0.1 um - c_bs 0.1.
  const ContactResult& closer = d.step(-3e-5, 1e-7);
  EXPECT_NEAR(closer.normal_force, 2e4 * 1e-5 + 2.0 * 10.0, 1e-12);
  EXPECT_NEAR(closer.force.x(), -1e4 * 1e-7 - 1.0 * 0.1, 1e-12);
  EXPECT_NEAR(closer.energy, 0.5 * 2e4 * 1e-10 + 0.5 * 1e4 * 1e-14, 1e-20);
  EXPECT_DOUBLE_EQ(closer.stiffness, 2e4);
  // Back to 5 um beyond where it formed, at 15 m/s: the spring pulls (tension); the shear spring holds its stretch.
  const ContactResult& pulled = d.step(-4.5e-5, 1e-7);
  EXPECT_NEAR(pulled.normal_force, -2e4 * 5e-6 - 2.0 * 15.0, 1e-12);
  EXPECT_NEAR(pulled.force.x(), -1e4 * 1e-7, 1e-15);
  // Touching: the linear contact in parallel (k_n 1e5, no dashpot at restitution 1) with the bond 45 um in.
  const ContactResult& touch = d.step(1e-5, 1e-7);
  EXPECT_NEAR(touch.normal_force, 1e5 * 1e-5 + 2e4 * 5e-5 + 2.0 * 55.0, 1e-9);
  // Beyond the films: broken, nothing kept; formed again unstretched at 49 um.
  EXPECT_FALSE(d.step(-5.1e-5, 1e-7).active);
  const ContactResult& again = d.step(-4.9e-5, 1e-7);
  ASSERT_TRUE(again.active);
  EXPECT_DOUBLE_EQ(again.normal_force, 2.0 * 2.0);
  EXPECT_DOUBLE_EQ(again.force.x(), 0.0);
  // Without springs the law keeps its three-value history and acts as the dashpots alone (the test above).
  EXPECT_EQ(law_from_toml(kBinderKeys, filmed(2e-5), filmed(3e-5))->history_size(), 3);
}

TEST(BinderFilm, ABondSpringOscillatesAtItsNaturalFrequencyAndItsRatioDampsIt) {
  // Two spheres inside each other's films, not touching, the gap closing at v0: m* g'' = -k_bn (g - g0) - c_bn g'
  // with c_bn = 2 zeta sqrt(k_bn m*), so g = g0 - v0 / w_d exp(-zeta w t) sin(w_d t), w = sqrt(k_bn / m*),
  // w_d = w sqrt(1 - zeta^2), over two periods.
  for (double zeta : {0.0, 0.05}) {
    const double R = 5e-3, rho = 2500.0, t = 2e-5, k = 1e3, g0 = 2e-5, v0 = 1e-3;
    BinderFilmLaw::Params p;
    p.bond_normal_stiffness = k;
    p.bond_normal_damping_ratio = zeta;
    World w = filmed_world(rho, t, p);
    w.particles.add_sphere(Vec3(0, 0, 0), R, rho, 0, Vec3(0, 0, 0.5 * v0));
    w.particles.add_sphere(Vec3(0, 0, 2 * R + g0), R, rho, 0, Vec3(0, 0, -0.5 * v0));
    const double m_eff = 0.5 * w.particles.mass[0];
    const double om = std::sqrt(k / m_eff), od = om * std::sqrt(1.0 - zeta * zeta), amp = v0 / od;
    const double dt = 1e-6;
    w.initialize(dt);
    double worst = 0.0;
    const int steps = static_cast<int>(2.0 * 2.0 * kPi / od / dt);
    for (int s = 1; s <= steps; ++s) {
      w.step();
      const double time = s * dt;
      const double gap = (w.particles.x[1] - w.particles.x[0]).norm() - 2 * R;
      const double want = g0 - amp * std::exp(-zeta * om * time) * std::sin(od * time);
      worst = std::max(worst, std::abs(gap - want));
    }
    std::printf("zeta %.2f: period %.4g ms, worst gap error %.3g of the amplitude\n", zeta, 2e3 * kPi / od,
                worst / amp);
    EXPECT_LT(worst, 2e-3 * amp) << "zeta " << zeta;
  }
}

TEST(BinderFilm, FilmThicknessFromBinderContent) {
  // Equal spheres: 4/3 pi ((R + t)^3 - R^3) N = V_b with V_b / V_p = P / (1 - P) rho_p / rho_b.
  const double R = 4e-3, rho = 2650, P = 0.058, rho_b = 1030;  // Wang et al. 2025: 5.8 % binder
  const double m = rho * 4.0 / 3.0 * kPi * R * R * R;
  const std::vector<double> radii(50, R), masses(50, m);
  const double t = derive_binder_film(radii, masses, P, rho_b);
  EXPECT_NEAR(t, R * (std::cbrt(1.0 + P / (1.0 - P) * rho / rho_b) - 1.0), 1e-15);
  // Mixed sizes: the films hold the binder volume.
  std::vector<double> r2, m2;
  double vb = 0.0;
  for (int k = 0; k < 30; ++k) {
    const double r = 1e-3 * (1.0 + 0.3 * k);
    r2.push_back(r);
    m2.push_back(rho * 4.0 / 3.0 * kPi * r * r * r);
    vb += P / (1.0 - P) * m2.back() / rho_b;
  }
  const double t2 = derive_binder_film(r2, m2, P, rho_b);
  double film = 0.0;
  for (double r : r2) film += 4.0 / 3.0 * kPi * (std::pow(r + t2, 3) - r * r * r);
  EXPECT_NEAR(film, vb, 1e-12 * vb);
  EXPECT_EQ(derive_binder_film({}, {}, P, rho_b), 0.0);
  // Through a scene: the material's binder_content gives its film once the particles are placed, and the law's
  // reach follows (the wall's steel has a film given directly).
  const auto dir = std::filesystem::temp_directory_path() / ("pavedem_binder_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = (dir / "scene.toml").string();
  std::ofstream(path) << scene_text("two_stones_with_binder_films_on_a_floor");
  auto scene = io::load_scene(path);
  scene.world.initialize(1e-6);
  EXPECT_NEAR(scene.world.materials[0].film_thickness, t, 1e-15);
  EXPECT_NEAR(scene.world.interactions.get(0, 0)->reach(), 2 * t, 1e-15);
  EXPECT_NEAR(scene.world.interactions.get(0, 1)->reach(), t + 1e-5, 1e-15);
  std::filesystem::remove_all(dir);
}

namespace {

/// A sphere rolling on a level floor at v0 = omega R; returns v(t) at t0 and t1 and the speed at the end.
struct Roll {
  double v0, v1, v_end;
};
Roll roll(RollingModel model, double mu_r, bool hertz, double t0, double t1, double t_end) {
  World w;
  const double R = 0.01, rho = 2500.0, g = 9.81, v = 0.5;
  add_material(w, "stone", rho, 1e7, 0.25);
  std::unique_ptr<ContactLaw> base;
  double overlap;
  const double m = sphere_mass(rho, R);
  if (hertz) {
    base = std::make_unique<HertzMindlinLaw>(w.materials[0], w.materials[0], 0.3, 0.5);
    const double es = effective_youngs(w.materials[0], w.materials[0]);
    overlap = std::pow(m * g / (4.0 / 3.0 * es * std::sqrt(R)), 2.0 / 3.0);
  } else {
    base = std::make_unique<LinearLaw>(LinearLaw::Params{1e5, 2.0 / 7.0 * 1e5, 0.3, 0.5});
    overlap = m * g / 1e5;
  }
  RollingResistance::Params p;
  p.friction = mu_r;
  p.model = model;
  p.damping = model == RollingModel::Epsd ? 1e-4 : 0.0;  // N m s: about 0.2 of critical for the rolling spring
  w.interactions.set(0, 0, std::make_unique<RollingResistance>(std::move(base), p));
  w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  w.particles.add_sphere(Vec3(0, 0, R - overlap), R, rho, 0, Vec3(v, 0, 0), Vec3(0, v / R, 0));
  const double dt = 5e-5;  // 0.16 of sqrt(m / k_n), 0.06 of the Rayleigh time
  w.initialize(dt);
  Roll r{};
  while (w.time() < t_end - 0.5 * dt) {
    w.step();
    if (std::abs(w.time() - t0) < 0.5 * dt) r.v0 = w.particles.v[0].x();
    if (std::abs(w.time() - t1) < 0.5 * dt) r.v1 = w.particles.v[0].x();
  }
  r.v_end = w.particles.v[0].norm();
  return r;
}

}  // namespace

TEST(Rolling, BallOnAPlaneDeceleratesAtFiveSeventhsMuRG) {
  // Rolling without slip against a torque mu_r R m g: m a = F_t, I alpha = -F_t R - mu_r R m g, a = alpha R
  // gives a = -mu_r g / (1 + I / (m R^2)) = -(5/7) mu_r g for a solid sphere.
  const double mu_r = 0.05, a = -5.0 / 7.0 * mu_r * 9.81;
  for (RollingModel model : {RollingModel::Constant, RollingModel::Epsd})
    for (bool hertz : {false, true}) {
      const Roll r = roll(model, mu_r, hertz, 0.1, 0.6, 2.0);
      const double measured = (r.v1 - r.v0) / 0.5;
      std::printf("%s on %s: a = %.6g m/s^2 (closed form %.6g), speed at 2 s %.3g m/s\n",
                  model == RollingModel::Epsd ? "epsd" : "constant", hertz ? "hertz_mindlin" : "linear", measured, a,
                  r.v_end);
      EXPECT_NEAR(measured, a, 5e-3 * std::abs(a));
      // It stops after v0 / |a| = 1.43 s; the elastic-plastic spring holds it at rest (the constant torque chatters
      // about zero rolling speed instead).
      if (model == RollingModel::Epsd) {
        EXPECT_LT(r.v_end, 1e-3);
      }
    }
}

TEST(Rolling, TorqueCapHoldsAndEpsdIsElasticBelowIt) {
  const Material m{"stone", 2500, 1e7, 0.25};
  const double R = 2.5e-3, mu_r = 0.2;
  for (const char* model : {"constant", "epsd"}) {
    const auto law = law_from_toml(std::string("model = \"hertz_mindlin\"\nrestitution = 0.5\nfriction = 0.5\n"
                                               "rolling_friction = 0.2\nrolling_model = \"") +
                                       model + "\"\n",
                                   m, m);
    Driver d(*law, R, 1e-3, 1e-6);
    double turn = 0.0, hit = 0.0;
    for (int k = 1; k <= 3000; ++k) {
      const double overlap = 1e-5 * (1.0 + 0.5 * std::sin(k * 0.01));  // a varying normal force
      turn += 2e-5 * std::cos(k * 0.003);                              // rolling one way, then back
      // A twist about the normal is not resisted: add one.
      d.kinematics().rel_omega = Vec3::Zero();
      const ContactResult r = d.step(overlap, 0.0, turn);
      const double cap = mu_r * R * std::abs(r.normal_force);
      EXPECT_LE(r.torque.norm(), cap * (1.0 + 1e-12)) << model << " " << k;
      EXPECT_EQ(r.torque.z(), 0.0);
      if (r.torque.norm() > cap * (1.0 - 1e-9)) hit += 1.0;
    }
    EXPECT_GT(hit, 100.0) << model;
  }
  // epsd below the cap: the torque is k_r times the rotation, k_r = 2.25 k_n mu_r^2 R*^2 with k_n the tangent
  // normal stiffness, and it opposes the rotation.
  const auto law = law_from_toml(
      "model = \"linear\"\nnormal_stiffness = 1e5\nrestitution = 1.0\nfriction = 0.5\n"
      "rolling_friction = 0.2\nrolling_model = \"epsd\"\n",
      m, m);
  Driver d(*law, R, 1e-3, 1e-6);
  d.step(1e-4);
  const double kr = 2.25 * 1e5 * mu_r * mu_r * R * R;
  const ContactResult& r = d.step(1e-4, 0.0, 1e-4);
  EXPECT_NEAR(r.torque.y(), -kr * 1e-4, 1e-12 * kr);
  EXPECT_LT(kr * 1e-4, mu_r * R * 10.0);  // below the cap
  EXPECT_NEAR(r.energy - 0.5 * 1e5 * 1e-8, 0.5 * kr * 1e-8, 1e-9 * kr * 1e-8);
}

TEST(Rolling, TorqueActsOnBothParticlesOppositelyAndOnAWallContact) {
  // Frictionless, so the only torque is the rolling one: i gets -M_max w_r / |w_r|, j the opposite. The base law
  // is hertz_mindlin, so the pair goes through the Hertz family's vector kernel with its rolling pass.
  World w;
  const double R = 5e-3, rho = 1e9;
  add_material(w, "stone", rho, 1e7, 0.25);
  w.settings.gravity = Vec3::Zero();
  RollingResistance::Params p{0.1, RollingModel::Constant, 0.0};
  w.interactions.set(0, 0,
                     std::make_unique<RollingResistance>(
                         std::make_unique<HertzMindlinLaw>(w.materials[0], w.materials[0], 1.0, 0.0), p));
  w.particles.add_sphere(Vec3(0, 0, 0), R, rho, 0, Vec3::Zero(), Vec3(0, 3.0, 1.0));
  w.particles.add_sphere(Vec3(2 * R - 1e-6, 0, 0), R, rho, 0);
  w.walls.push_back(plane(Vec3(0, 0, -R + 1e-6), Vec3::UnitZ()));
  w.initialize(1e-7);
  const auto& pp = w.particle_contacts();
  ASSERT_EQ(pp.size(), 1u);
  ASSERT_EQ(pp.active[0], 1);
  const double cap_pp = 0.1 * (R / 2) * pp.normal_force[0];
  const double cap_pw = 0.1 * R * w.wall_contacts().normal_force[0];
  // Rolling axes: pair normal x, so w_r = (0, 3, 1); wall normal -z, so w_r = (0, 3, 0).
  const Vec3 dir_pp = Vec3(0, 3, 1).normalized();
  const Vec3 expect_i = -cap_pp * dir_pp - cap_pw * Vec3::UnitY();
  EXPECT_NEAR((w.particles.torque[0] - expect_i).norm(), 0.0, 1e-9 * cap_pp);
  EXPECT_NEAR((w.particles.torque[1] - cap_pp * dir_pp).norm(), 0.0, 1e-9 * cap_pp);
  EXPECT_EQ(w.interactions.laws()[0]->name(), "hertz_mindlin + rolling constant");
}

TEST(ContactLaws, MirroredHistoryContinuesTheContactSeenFromJ) {
  // Drive a contact for a while, then continue it twice: as (i, j), and with the history mirrored and every
  // vector of the kinematics reversed (j, i). The forces and torques must be exact opposites.
  const Material m = filmed(1e-5);
  const std::vector<std::string> laws = {
      "model = \"linear\"\nnormal_stiffness = 1e5\nrestitution = 0.5\nfriction = 0.9\nrolling_friction = 0.1\n"
      "rolling_model = \"epsd\"\nrolling_damping = 1e-6\n",
      "model = \"hertz_mindlin\"\nrestitution = 0.5\nfriction = 0.9\nrolling_friction = 0.1\nrolling_model = "
      "\"constant\"\n",
      "model = \"hertz_mindlin_jkr\"\nrestitution = 0.5\nfriction = 0.9\nwork_of_adhesion = 0.01\n",
      "model = \"burgers\"\nkn_kelvin = 2e4\ncn_kelvin = 2e3\nkn_maxwell = 5e4\ncn_maxwell = 2e4\nks_kelvin = 1e4\n"
      "cs_kelvin = 1e3\nks_maxwell = 2e4\ncs_maxwell = 1e4\nfriction = 0.9\nrolling_friction = 0.1\n"
      "rolling_model = \"epsd\"\n",
      kBinderKeys,
      kBinderKeys + "bond_normal_stiffness = 2.0e4\nbond_shear_stiffness = 1.0e4\n",
  };
  for (const std::string& keys : laws) {
    const auto law = law_from_toml(keys, m, m);
    std::vector<double> h(static_cast<std::size_t>(law->history_size()), 0.0);
    auto kin = [&](int k) {
      ContactKinematics c;
      c.normal = Vec3(std::sin(0.01 * k), 0.1, std::cos(0.01 * k)).normalized();
      c.overlap = 2e-5 + 1e-5 * std::sin(0.05 * k);
      c.rel_velocity = Vec3(1e-4 * std::cos(0.02 * k), 2e-5, 1e-5 * std::cos(0.05 * k));  // sticking, mostly
      c.rel_omega = Vec3(1e-3, 1e-3 * std::sin(0.03 * k), 5e-4);
      c.radius_eff = 2.5e-3;
      c.mass_eff = 1e-3;
      c.dt = 1e-3;
      return c;
    };
    ContactResult r;
    for (int k = 0; k < 200; ++k) law->compute(kin(k), h.data(), r);
    std::vector<double> g = h, unmirrored = h;
    law->mirror_history(g.data());
    double miss = 0.0;  // how far from opposite the forces come without the mirroring: the check must be able to fail
    for (int k = 200; k < 260; ++k) {
      ContactKinematics a = kin(k), b = a;
      b.normal = -a.normal;
      b.rel_velocity = -a.rel_velocity;
      b.rel_omega = -a.rel_omega;
      ContactResult ra, rb, rc;
      law->compute(a, h.data(), ra);
      law->compute(b, g.data(), rb);
      law->compute(b, unmirrored.data(), rc);
      miss = std::max({miss, (ra.force + rc.force).norm() / (ra.force.norm() + 1e-30),
                       (ra.torque + rc.torque).norm() / (ra.torque.norm() + 1e-30)});
      const double scale = ra.force.norm() + 1e-30, tscale = ra.torque.norm() + 1e-30;
      ASSERT_TRUE(ra.active) << law->name() << " " << k;
      EXPECT_NEAR((ra.force + rb.force).norm(), 0.0, 1e-12 * scale) << law->name() << " " << k;
      EXPECT_NEAR((ra.torque + rb.torque).norm(), 0.0, 1e-12 * tscale) << law->name() << " " << k;
      EXPECT_DOUBLE_EQ(ra.normal_force, rb.normal_force) << law->name() << " " << k;
    }
    EXPECT_GT(miss, 1e-3) << law->name();
  }
}

namespace {

/// A mixture poured into a box and left to settle: two materials, three Hertz-Mindlin laws of one family, stone
/// against stone with epsd rolling resistance, ball against ball with the constant model, stone against ball without.
/// `whole` sets World::pair_range()'s whole-range passes for the settling (with every law in the family, each
/// chunk's range goes to the family kernel whole; without, it is scanned for runs).
World mixed_bed(int steps = 5000, bool whole = true) {
  detail::set_whole_family_passes(whole);
  World w;
  add_material(w, "stone", 2650, 5e7, 0.25);
  add_material(w, "ball", 2150, 2e7, 0.35);
  const Material& s = w.materials[0];
  const Material& b = w.materials[1];
  w.interactions.set(0, 0,
                     std::make_unique<RollingResistance>(std::make_unique<HertzMindlinLaw>(s, s, 0.3, 0.5),
                                                         RollingResistance::Params{0.3, RollingModel::Epsd, 2e-6}));
  w.interactions.set(0, 1, std::make_unique<HertzMindlinLaw>(s, b, 0.2, 0.4));
  w.interactions.set(1, 1,
                     std::make_unique<RollingResistance>(std::make_unique<HertzMindlinLaw>(b, b, 0.2, 0.3),
                                                         RollingResistance::Params{0.2, RollingModel::Constant, 0.0}));
  const double L = 0.03;
  open_box(w, L);
  Rng rng(17);
  pour_two_materials(w, L, 1200, 3, 0.0018, 2650, 0.0009, 2150, rng);
  w.initialize(0.2 * w.critical_time_step());
  for (int k = 0; k < steps; ++k) w.step();
  detail::set_whole_family_passes(true);
  return w;
}

}  // namespace

TEST(Rolling, MixtureOfOneFamilyStepsTheSameWholeOrRunByRun) {
  // With every law in the Hertz family, World::pair_range() hands each range to the family kernel whole, without
  // looking for where the laws change along it: the same bits as the runs of one law at a time, and on two threads.
  RestoreThreadCount restore;
  omp_set_num_threads(1);
  const World runs = mixed_bed(3000, false);
  const World whole = mixed_bed(3000, true);
  omp_set_num_threads(2);
  const World two = mixed_bed(3000, true);
  const ContactSet& c = whole.particle_contacts();
  std::size_t switches = 0;
  for (std::size_t k = 1; k < c.size(); ++k) switches += c.law[k] != c.law[k - 1];
  EXPECT_GT(switches, c.size() / 10) << "the laws should alternate along the list";
  for (const World* w : {&whole, &two}) {
    ASSERT_EQ(w->particles.size(), runs.particles.size());
    for (std::size_t p = 0; p < runs.particles.size(); ++p) {
      ASSERT_EQ(std::memcmp(&w->particles.x[p], &runs.particles.x[p], sizeof(Vec3)), 0) << p;
      ASSERT_EQ(std::memcmp(&w->particles.v[p], &runs.particles.v[p], sizeof(Vec3)), 0) << p;
      ASSERT_EQ(std::memcmp(&w->particles.omega[p], &runs.particles.omega[p], sizeof(Vec3)), 0) << p;
    }
  }
}

TEST(Rolling, HertzFamilyKernelMatchesTheScalarLawsOnAMixture) {
  // The Hertz family's vector kernel (contact/hertz_kernel.cpp) over a whole mixed run of contacts, gathering each
  // contact's constants, against each law's generic loop over compute() (RollingResistance's and Hertz-Mindlin's
  // scalar twins) one contact at a time: the same forces, torques, springs and energies to round-off; and against
  // each law's own pair_batch() (the same kernel with one law's row), exactly.
  const World w = mixed_bed();
  const ContactSet& c = w.particle_contacts();
  const auto& laws = w.interactions.laws();
  const std::size_t n = c.size();
  std::vector<double> rows(laws.size() * kFamilyRow);
  const PairFamily* family = nullptr;
  for (std::size_t l = 0; l < laws.size(); ++l) {
    const PairFamily* f = laws[l]->pair_family(rows.data() + kFamilyRow * l);
    ASSERT_NE(f, nullptr) << laws[l]->name();
    if (family) {
      ASSERT_EQ(f, family);
    }
    family = f;
  }
  PairOut vec, one, ref;
  family->kernel(vec.batch(w), 0, n, c.law.data(), rows.data(), static_cast<int>(laws.size()));
  const PairBatch bo = one.batch(w), br = ref.batch(w);
  std::size_t switches = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const ContactLaw& law = *laws[c.law[k]];
    law.pair_batch(bo, k, k + 1);
    if (const auto* r = dynamic_cast<const RollingResistance*>(&law))
      r->scalar_pair_batch(br, k, k + 1);
    else
      static_cast<const HertzMindlinLaw&>(law).scalar_pair_batch(br, k, k + 1);
    if (k && c.law[k] != c.law[k - 1]) ++switches;
  }
  EXPECT_GT(switches, n / 10) << "the laws should alternate along the list";
  std::size_t loaded[3] = {0, 0, 0}, rolling = 0;
  for (std::size_t k = 0; k < n; ++k) {
    // Exactly the per-law kernel.
    ASSERT_EQ(vec.f[k], one.f[k]) << k;
    ASSERT_EQ(vec.ti[k], one.ti[k]) << k;
    ASSERT_EQ(vec.tj[k], one.tj[k]) << k;
    ASSERT_EQ(vec.en[k], one.en[k]) << k;
    for (int d = 0; d < c.stride; ++d) ASSERT_EQ(vec.h[c.stride * k + d], one.h[c.stride * k + d]) << k;
    // The scalar laws to round-off.
    ASSERT_EQ(vec.act[k] == 1, ref.act[k] == 1) << k;
    if (ref.act[k] != 1) {
      ASSERT_EQ(vec.f[k], Vec3::Zero());
      ASSERT_EQ(vec.ti[k], Vec3::Zero());
      continue;
    }
    ++loaded[c.law[k]];
    const double R = w.particles.radius[c.i[k]];
    const double scale = ref.f[k].norm() + 1e-30, tscale = scale * R;
    ASSERT_LT((vec.f[k] - ref.f[k]).norm(), 1e-12 * scale) << k;
    ASSERT_LT((vec.ti[k] - ref.ti[k]).norm(), 1e-11 * tscale) << k;
    ASSERT_LT((vec.tj[k] - ref.tj[k]).norm(), 1e-11 * tscale) << k;
    ASSERT_NEAR(vec.fn[k], ref.fn[k], 1e-12 * scale);
    ASSERT_NEAR(vec.en[k], ref.en[k], 1e-10 * std::abs(ref.en[k]) + 1e-30);
    for (int d = 0; d < 3; ++d) ASSERT_NEAR(vec.h[c.stride * k + d], ref.h[c.stride * k + d], 1e-12 * 1e-3) << k;
    // The epsd spring torque, against its cap's scale.
    for (int d = 3; d < 6; ++d) ASSERT_NEAR(vec.h[c.stride * k + d], ref.h[c.stride * k + d], 1e-11 * tscale) << k;
    // The rolling torque t is the part of the torques that is not the force's lever arm: ti = li (n x F) + t and
    // tj = lj (n x F) - t, with li, lj the lever arms.
    const Vec3 d = w.particles.x[c.j[k]] - w.particles.x[c.i[k]];
    const double rj = w.particles.radius[c.j[k]], ov = R + rj - d.norm();
    const double li = R - 0.5 * ov, lj = rj - 0.5 * ov;
    const Vec3 t = (lj * ref.ti[k] - li * ref.tj[k]) / (li + lj);
    if (c.law[k] == 1) {
      EXPECT_LT(t.norm(), 1e-12 * tscale) << "no rolling resistance between stone and ball, contact " << k;
    } else if (t.norm() > 1e-6 * tscale) {
      ++rolling;
    }
  }
  // Every law carries load, and rolling resistance acts on many contacts.
  for (int l = 0; l < 3; ++l) EXPECT_GT(loaded[l], 100u) << laws[l]->name();
  EXPECT_GT(rolling, 200u);
}

TEST(Rolling, HandKernelIsBitIdenticalToTheVectorisedOneWithRollingResistance) {
  // The AVX-512 kernel (contact/hertz_avx512.cpp) against the vectoriser's loop on the mixture's contacts, bit for
  // bit: the whole mixed run (epsd, constant and none, six history slots), and each law's row alone over all
  // contacts (epsd only; none, with six slots; the constant model only), from a start off a multiple of eight.
  if (!detail::hand_hertz_available()) GTEST_SKIP() << "no AVX-512 on this processor";
  const World w = mixed_bed();
  const ContactSet& c = w.particle_contacts();
  const auto& laws = w.interactions.laws();
  const std::size_t n = c.size();
  ASSERT_EQ(c.stride, 6);
  std::vector<double> rows(laws.size() * kFamilyRow);
  const PairFamily* family = nullptr;
  for (std::size_t l = 0; l < laws.size(); ++l) family = laws[l]->pair_family(rows.data() + kFamilyRow * l);
  for (int only : {-1, 0, 1, 2}) {  // -1: the mixture; else that law's row for every contact (1: none, stride 6)
    SCOPED_TRACE(testing::Message() << "law " << only);
    PairOut hand, loop;
    const std::int16_t* L = only < 0 ? c.law.data() : nullptr;
    const double* r = only < 0 ? rows.data() : rows.data() + kFamilyRow * only;
    const int nrows = only < 0 ? static_cast<int>(laws.size()) : 1;
    const PairBatch bh = hand.batch(w), bl = loop.batch(w);
    family->kernel(bh, 0, 5, L, r, nrows);
    family->kernel(bh, 5, n, L, r, nrows);
    detail::set_hand_kernels(false);
    family->kernel(bl, 0, 5, L, r, nrows);
    family->kernel(bl, 5, n, L, r, nrows);
    detail::set_hand_kernels(true);
    expect_same_pair_results(hand, loop);
    // not an empty comparison: rolling torques on many contacts (ti is not li n x F alone)
    std::size_t rolling = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (hand.act[k] != 1) continue;
      const Vec3 d = (w.particles.x[c.j[k]] - w.particles.x[c.i[k]]);
      const Vec3 lever = d.normalized().cross(hand.f[k]);
      const double li = hand.ti[k].dot(lever) / (lever.squaredNorm() + 1e-300);
      rolling += (hand.ti[k] - li * lever).norm() > 1e-9 * hand.ti[k].norm() + 1e-300;
    }
    if (only == 1)
      EXPECT_EQ(rolling, 0u) << "stone against ball has no rolling resistance";
    else
      EXPECT_GT(rolling, 100u);
  }
}
