// The engine's fast paths against their brute-force twins, determinism across thread counts, wall geometry and
// motion against closed forms, the force servo.
#include <gtest/gtest.h>
#include <omp.h>

#include <string>

#include "pavedem/scenario/fill.hpp"
#include "util.hpp"
#include "pavedem/core/thread_slots.hpp"
#include "pavedem/contact/hertz_hand.hpp"
#include "pavedem/contact/hertz_mindlin.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

/// A polydisperse cloud (radius ratio 10:1, as 1.9 - 19 mm aggregate) in a box, with some close pairs.
void polydisperse_cloud(std::vector<Vec3>& x, std::vector<double>& r, std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  FillRegion box;
  box.min = Vec3::Zero();
  box.max = Vec3(0.06, 0.06, 0.06);
  RadiusDistribution d;
  d.kind = RadiusDistribution::Kind::Discrete;
  d.values = {0.00095, 0.0019, 0.0047, 0.0095};
  d.fractions = {0.25, 0.25, 0.25, 0.25};
  d.by_volume = true;
  r = d.draw(n, rng);
  x = random_fill(box, r, {}, {}, rng);
  ASSERT_EQ(x.size(), r.size());
}

/// A settling bed: `n` spheres poured into a box with five walls, Hertz-Mindlin with friction.
World poured_bed(std::size_t n, NeighborMethod method, double height = 0.025, double skin = 0.0) {
  World w;
  w.settings.neighbor = method;
  w.settings.skin = skin;
  add_material(w, "m", 2500, 5e7, 0.25);
  hertz_everywhere(w, 0.5, 0.5);
  const double L = 0.04;
  open_box(w, L);
  Rng rng(42);
  FillRegion box;
  box.min = Vec3::Zero();
  box.max = Vec3(L, L, height);
  const Cloud c = uniform_cloud(box, n, 0.001, 0.002, rng);
  for (std::size_t k = 0; k < c.x.size(); ++k)
    w.particles.add_sphere(c.x[k], c.r[k], 2500, 0, Vec3(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), -0.3));
  w.initialize(0.2 * w.critical_time_step());
  return w;
}

/// Positions, velocities, spins and wall forces of two runs of the same scene, bit for bit (`what` names the run).
void expect_bit_identical(const World& a, const World& b, const std::string& what) {
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.x[i], b.particles.x[i]) << i << ", " << what;
    ASSERT_EQ(a.particles.v[i], b.particles.v[i]) << i << ", " << what;
    ASSERT_EQ(a.particles.omega[i], b.particles.omega[i]) << i << ", " << what;
  }
  for (std::size_t k = 0; k < a.walls.size(); ++k) ASSERT_EQ(a.walls[k].force, b.walls[k].force) << what;
}

/// The 1200-particle bed of the thread tests after `steps` steps on `threads` threads; with `shares`, those
/// thread shares are pinned for the first half of the run and adapt again for the second.
World threads_bed(int threads, int steps, const std::vector<double>& shares = {}) {
  omp_set_num_threads(threads);
  World w = poured_bed(1200, NeighborMethod::Cells, 0.03);
  w.pin_thread_shares(shares);
  for (int s = 0; s < steps; ++s) {
    if (s == steps / 2) w.pin_thread_shares({});
    w.step();
  }
  return w;
}

}  // namespace

TEST(Neighbor, CellListsFindExactlyTheBruteForcePairs) {
  std::vector<Vec3> x;
  std::vector<double> r;
  polydisperse_cloud(x, r, 3000, 3);
  NeighborSearch fast, slow;
  for (double extra : {1e-4, 1e-3, 4e-3}) {
    std::vector<PairKey> a, b;
    fast.particle_pairs(NeighborMethod::Cells, x, r, extra, a);
    slow.particle_pairs(NeighborMethod::Brute, x, r, extra, b);
    EXPECT_GT(b.size(), 0u);
    EXPECT_EQ(a, b) << "extra = " << extra;
  }
}

TEST(Neighbor, CellListsFindExactlyTheBruteForcePairsInADenseBed) {
  World w = poured_bed(800, NeighborMethod::Cells, 0.04);
  while (w.time() < 0.1) w.step();  // settle into contact
  NeighborSearch fast, slow;
  std::vector<PairKey> a, b;
  fast.particle_pairs(NeighborMethod::Cells, w.particles.x, w.particles.radius, 1e-4, a);
  slow.particle_pairs(NeighborMethod::Brute, w.particles.x, w.particles.radius, 1e-4, b);
  EXPECT_GT(a.size(), w.particles.size());
  EXPECT_EQ(a, b);
}

TEST(Neighbor, CellListsAndWallPairsAreTheSameOnAnyThreadCount) {
  // The binning and the wall pairs are split between threads: 1, 2 and 3 threads find the brute-force pairs, and the
  // same wall pairs in the same order.
  std::vector<Vec3> x;
  std::vector<double> r;
  polydisperse_cloud(x, r, 3000, 7);
  std::vector<PairKey> brute, walls1;
  NeighborSearch().particle_pairs(NeighborMethod::Brute, x, r, 1e-3, brute);
  World w = poured_bed(800, NeighborMethod::Cells, 0.04);
  const int before = omp_get_max_threads();
  for (int t : {1, 2, 3}) {
    omp_set_num_threads(t);
    NeighborSearch s;
    std::vector<PairKey> a, wp;
    s.particle_pairs(NeighborMethod::Cells, x, r, 1e-3, a);
    EXPECT_EQ(a, brute) << t << " threads";
    s.wall_pairs(w.particles.x, w.particles.radius, w.walls, 2e-3, wp);
    if (t == 1) walls1 = wp;
    EXPECT_GT(wp.size(), 0u);
    EXPECT_EQ(wp, walls1) << t << " threads";
  }
  omp_set_num_threads(before);
}

TEST(Neighbor, ThreadSlotsKeepTheSerialOrder) {
  // Two threads, three items: thread 0 has 2, 0, 1 entries, thread 1 has 1, 3, 0. The first item's slots 0-1 go to
  // thread 0 and slot 2 to thread 1, the second's slots 3-5 to thread 1, the third's slot 6 to thread 0 (thread 1 has
  // none there: its slot would be 7).
  std::uint32_t counts[6] = {2, 0, 1, 1, 3, 0}, start[4];
  EXPECT_EQ(thread_slots(counts, 2, 3, start), 7u);
  const std::uint32_t first[6] = {0, 3, 6, 2, 3, 7}, item[4] = {0, 3, 6, 7};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(counts[k], first[k]) << k;
  for (int k = 0; k < 4; ++k) EXPECT_EQ(start[k], item[k]) << k;
}

TEST(Neighbor, ListsAreRebuiltBeforeAnyTwoParticlesTogetherMoveTheSkin) {
  // No two particles may together move more than the skin from where they were at the last rebuild before the lists
  // are rebuilt (World::needs_rebuild), else a pair closing in from outside the lists would be missed. A pour at
  // 0.3 m/s with a fixed skin of 20 um rebuilds every few steps; the reference positions are taken, by id, after
  // each step that rebuilt (nothing moves a particle after the rebuild within a step).
  const RestoreThreadCount restore;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    const double skin = 2e-5;
    World w = poured_bed(600, NeighborMethod::Cells, 0.02, skin);
    const std::size_t n = w.particles.size();
    std::vector<Vec3> ref(n);
    auto take_ref = [&] {
      for (std::size_t id = 0; id < n; ++id) ref[id] = w.particles.x[w.index_of_id(static_cast<std::int64_t>(id))];
    };
    take_ref();
    double worst = 0.0;
    for (int s = 0; s < 3000; ++s) {
      const std::uint64_t before = w.rebuilds();
      w.step();
      if (w.rebuilds() != before) {
        take_ref();
        continue;
      }
      double first = 0.0, second = 0.0;
      for (std::size_t id = 0; id < n; ++id) {
        const double d = (w.particles.x[w.index_of_id(static_cast<std::int64_t>(id))] - ref[id]).norm();
        if (d > first)
          second = first, first = d;
        else if (d > second)
          second = d;
      }
      worst = std::max(worst, first + second);
    }
    EXPECT_GT(w.rebuilds(), 100u) << threads << " threads";
    EXPECT_LE(worst, skin) << threads << " threads";
    EXPECT_GT(worst, 0.6 * skin) << threads << " threads: the bound is loose";
  }
}

TEST(Neighbor, OneFastParticleGoesTheWholeSkinBetweenRebuilds) {
  // Two spheres far apart in empty space, one at rest and one at 1 m/s: nothing can meet the fast one but what it
  // approaches, so the lists are rebuilt once it has moved the skin (less the other's zero displacement), not half
  // the skin: 1 m/s x 4000 steps of 1e-6 s = 4 mm with a skin of 0.1 mm is 40 rebuilds (80 at half the skin).
  World w;
  add_material(w, "glass", 2500, 1e7, 0.25);
  w.interactions.set(0, 0, std::make_unique<HertzMindlinLaw>(w.materials[0], w.materials[0], 0.5, 0.5));
  w.particles.add_sphere(Vec3(0, 0, 0), 0.001, 2500, 0, Vec3(1.0, 0, 0), Vec3::Zero());
  w.particles.add_sphere(Vec3(0, 0.05, 0), 0.001, 2500, 0, Vec3::Zero(), Vec3::Zero());
  w.settings.gravity = Vec3::Zero();
  w.settings.skin = 1e-4;
  w.initialize(1e-6);
  const std::uint64_t start = w.rebuilds();
  for (int s = 0; s < 4000; ++s) w.step();
  EXPECT_NEAR(static_cast<double>(w.rebuilds() - start), 40.0, 1.0);
}

TEST(Neighbor, SmallParticlesDoNotScanTheWholeCellOfALargeOne) {
  // With a 10:1 size ratio the cell is sized by the mean diameter (two of them), not the largest: a small
  // particle's box spans one or two cells, so candidate tests stay proportional to the number of neighbours.
  std::vector<Vec3> x;
  std::vector<double> r;
  polydisperse_cloud(x, r, 3000, 5);
  NeighborSearch fast;
  std::vector<PairKey> a;
  fast.particle_pairs(NeighborMethod::Cells, x, r, 1e-4, a);
  EXPECT_LT(fast.cell_size(), 2.5 * *std::max_element(r.begin(), r.end()));
}

TEST(Determinism, FastPathEqualsBruteForceTwinBitForBit) {
  World a = poured_bed(300, NeighborMethod::Cells, 0.012), b = poured_bed(300, NeighborMethod::Brute, 0.012);
  for (int s = 0; s < 4000; ++s) a.step(), b.step();
  ASSERT_GT(a.active_contacts(), 100u);
  expect_bit_identical(a, b, "cells against brute force");
}

TEST(Determinism, OneTwoAndThreeThreadsGiveIdenticalResults) {
  // 1200 particles, not Morton-sorted (below sort_min_particles): many contacts (i, j) span two threads' ranges of
  // particles, so compute_forces defers many sums past its barrier; one thread takes two chunks of particles.
  const RestoreThreadCount restore;
  const World a = threads_bed(1, 4000);
  ASSERT_GT(a.active_contacts(), 500u);
  for (int threads : {2, 3}) {
    const World b = threads_bed(threads, 4000);
    EXPECT_EQ(a.rebuilds(), b.rebuilds()) << threads << " threads";
    expect_bit_identical(a, b, std::to_string(threads) + " threads");
  }
}

TEST(Determinism, AnyThreadSplitGivesIdenticalResults) {
  // The threads' ranges follow timings (World::balance_threads); results must not. Three threads with fixed, very
  // uneven shares (one thread with 5 %, one with 85 %), and unpinned again half way, against one thread.
  const RestoreThreadCount restore;
  const World a = threads_bed(1, 3000);
  ASSERT_GT(a.active_contacts(), 500u);
  for (const std::vector<double>& shares :
       {std::vector<double>{0.0, 0.05, 0.15, 1.0}, std::vector<double>{0.0, 0.85, 0.95, 1.0}}) {
    const World b = threads_bed(3, 3000, shares);
    expect_bit_identical(a, b, "3 threads, first share " + std::to_string(shares[1]));
  }
}

TEST(Contacts, HistorySurvivesNeighbourListRebuilds) {
  // A sphere rolling down a slope is held back by the static friction of its tangential spring. With a tiny skin
  // the contact list is rebuilt every few steps: if the spring were lost at a rebuild the sphere would slip and
  // accelerate faster than (5/7) g sin(theta). The run must equal, bit for bit, one with no rebuilds at all.
  auto run = [](double skin) {
    World w;
    w.settings.skin = skin;
    add_material(w, "m", 2500, 1e7, 0.25);
    linear_everywhere(w, 1e5, 1e5, 0.3, 0.8);
    const double th = 10.0 * kPi / 180.0, R = 0.01, m = sphere_mass(2500, R);
    const Vec3 n(std::sin(th), 0, std::cos(th));
    w.walls.push_back(plane(Vec3::Zero(), n));
    w.particles.add_sphere((R - m * 9.81 * std::cos(th) / 1e5) * n, R, 2500, 0);
    w.initialize(1e-5);
    for (int s = 0; s < 20000; ++s) w.step();
    return w;
  };
  const World a = run(1e-7), b = run(1.0);
  EXPECT_GT(a.rebuilds(), 1000u);
  EXPECT_EQ(b.rebuilds(), 1u);
  EXPECT_EQ(a.particles.x[0], b.particles.x[0]);
  const double th = 10.0 * kPi / 180.0, t = a.time(), acc = 5.0 / 7.0 * 9.81 * std::sin(th);
  EXPECT_NEAR(a.particles.v[0].norm() / (acc * t), 1.0, 5e-3);
}

TEST(Walls, ProbeDistancesOfPlaneDiscAndCylinder) {
  double ov;
  Vec3 n;
  Wall p = plane(Vec3(0, 0, 1), Vec3::UnitZ());
  ASSERT_TRUE(p.probe(Vec3(5, -3, 1.004), 0.005, 0.0, ov, n));
  EXPECT_NEAR(ov, 0.001, 1e-12);
  EXPECT_EQ(n, Vec3(0, 0, -1));
  EXPECT_FALSE(p.probe(Vec3(0, 0, 1.01), 0.005, 0.001, ov, n));
  EXPECT_TRUE(p.probe(Vec3(0, 0, 1.0055), 0.005, 0.001, ov, n));

  Wall d = p;
  d.shape = WallShape::Disc;
  d.radius = 0.05;
  ASSERT_TRUE(d.probe(Vec3(0.01, 0, 0.997), 0.005, 0.0, ov, n));  // below the disc: two-sided
  EXPECT_NEAR(ov, 0.002, 1e-12);
  EXPECT_NEAR(n.z(), 1.0, 1e-12);
  ASSERT_TRUE(d.probe(Vec3(0.053, 0, 1.0), 0.005, 0.0, ov, n));  // at the rim
  EXPECT_NEAR(ov, 0.002, 1e-12);
  EXPECT_NEAR(n.x(), -1.0, 1e-12);
  EXPECT_FALSE(d.probe(Vec3(0.06, 0, 1.0), 0.005, 0.0, ov, n));

  Wall c;
  c.shape = WallShape::Cylinder;
  c.point0 = c.point = Vec3(1, 1, 0);
  c.axis0 = c.axis = Vec3::UnitZ();
  c.radius = 0.05;
  c.height = 0.1;
  ASSERT_TRUE(c.probe(Vec3(1.047, 1, 0.05), 0.005, 0.0, ov, n));
  EXPECT_NEAR(ov, 0.002, 1e-12);
  EXPECT_NEAR(n.x(), 1.0, 1e-12);  // towards the wall, outwards
  EXPECT_FALSE(c.probe(Vec3(1.0, 1, 0.05), 0.005, 0.0, ov, n));
  EXPECT_FALSE(c.probe(Vec3(1.047, 1, 0.2), 0.005, 0.0, ov, n));  // beyond the end
  c.outer = true;
  ASSERT_TRUE(c.probe(Vec3(1.053, 1, 0.05), 0.005, 0.0, ov, n));
  EXPECT_NEAR(ov, 0.002, 1e-12);
  EXPECT_NEAR(n.x(), -1.0, 1e-12);
}

TEST(Walls, PrescribedMotionsFollowTheirClosedForms) {
  Wall w = plane(Vec3(0, 0, 0.1), Vec3::UnitZ());
  MotionComponent vib;
  vib.kind = MotionComponent::Kind::Vibration;
  vib.amplitude = 0.002;
  vib.frequency = 30.0;
  vib.direction = Vec3::UnitZ();
  w.motion.components.push_back(vib);
  for (double t : {0.0, 0.004, 0.01, 0.0123}) {
    w.update_pose(t);
    EXPECT_NEAR(w.point.z(), 0.1 + 0.002 * std::sin(2 * kPi * 30 * t), 1e-15);
    EXPECT_NEAR(w.velocity.z(), 0.002 * 2 * kPi * 30 * std::cos(2 * kPi * 30 * t), 1e-12);
  }
  // Rotation about a pivot, after a translation: a point and its velocity.
  Wall r = plane(Vec3(1, 0, 0), Vec3::UnitZ());
  MotionComponent lin;
  lin.kind = MotionComponent::Kind::Velocity;
  lin.velocity = Vec3(0, 0, 0.5);
  lin.end = 2.0;
  MotionComponent rot;
  rot.kind = MotionComponent::Kind::Rotation;
  rot.pivot = Vec3::Zero();
  rot.axis = Vec3::UnitY();
  rot.angular_velocity = 0.3;
  r.motion.components = {lin, rot};
  const double t = 1.5, phi = 0.3 * t;
  r.update_pose(t);
  // Before rotation the point is at (1, 0, 0.75); rotated about y by phi.
  const Vec3 p0(1, 0, 0.5 * t);
  const Vec3 expect(std::cos(phi) * p0.x() + std::sin(phi) * p0.z(), 0,
                    -std::sin(phi) * p0.x() + std::cos(phi) * p0.z());
  EXPECT_NEAR((r.point - expect).norm(), 0.0, 1e-14);
  EXPECT_NEAR((r.axis - Vec3(std::sin(phi), 0, std::cos(phi))).norm(), 0.0, 1e-14);
  EXPECT_NEAR((r.omega - Vec3(0, 0.3, 0)).norm(), 0.0, 1e-14);
  // Velocity by finite differences of the pose.
  Wall a = r, b = r;
  a.update_pose(t - 1e-6);
  b.update_pose(t + 1e-6);
  EXPECT_NEAR(((b.point - a.point) / 2e-6 - r.velocity).norm(), 0.0, 1e-8);
  // After `end` the translation stops.
  r.update_pose(3.0);
  Wall q = r;
  q.update_pose(3.0 + 1e-6);
  EXPECT_NEAR(((q.point - r.point) / 1e-6 - Vec3(0, 0.3, 0).cross(r.point)).norm(), 0.0, 1e-7);
}

TEST(Walls, VibratingFloorLaunchesASphereAboveOneG) {
  // A sphere on a plate vibrating at a peak acceleration A (2 pi f)^2 > g leaves the plate; below g it never does.
  for (double ratio : {0.5, 2.0}) {
    World w;
    add_material(w, "m", 2500, 1e7, 0.25);
    linear_everywhere(w, 1e5, 2e4, 0.5, 0.5);
    const double f = 20.0, A = ratio * 9.81 / std::pow(2 * kPi * f, 2);
    Wall floor = plane(Vec3::Zero(), Vec3::UnitZ());
    MotionComponent vib;
    vib.kind = MotionComponent::Kind::Vibration;
    vib.amplitude = A;
    vib.frequency = f;
    floor.motion.components.push_back(vib);
    w.walls.push_back(floor);
    const double m = sphere_mass(2500, 0.005);
    w.particles.add_sphere(Vec3(0, 0, 0.005 - m * 9.81 / 1e5), 0.005, 2500, 0);
    w.initialize(2e-5);
    bool left = false;
    while (w.time() < 0.5) {
      w.step();
      if (w.time() > 0.05 && w.wall_contacts().size() && !w.wall_contacts().active[0]) left = true;
    }
    EXPECT_EQ(left, ratio > 1.0) << ratio;
  }
}

TEST(Walls, ServoHoldsTheTargetForce) {
  // Three spheres stacked in a mould on a floor; a lid above them is servo-controlled to press with 5 N. At rest the
  // lid's reaction equals the target and the floor carries the target plus the weight.
  World w;
  add_material(w, "m", 2500, 5e7, 0.25);
  hertz_everywhere(w, 0.3, 0.3);
  const double R = 0.005, m = sphere_mass(2500, R);
  servo_mould(w, 1.01 * R, 0.1, 0.04, 5.0, 0.05);
  for (int k = 0; k < 3; ++k) w.particles.add_sphere(Vec3(0, 0, R + 2.2 * R * k), R, 2500, 0);
  w.initialize(0.2 * w.critical_time_step());
  while (w.time() < 0.6) w.step();
  EXPECT_EQ(w.walls[2].contacts, 1);
  EXPECT_NEAR(w.walls[2].force.z(), 5.0, 5e-3);
  EXPECT_NEAR(-w.walls[0].force.z(), 5.0 + 3 * m * 9.81, 1e-2);
}

TEST(Walls, CylinderMouldHoldsARestingColumn) {
  // Spheres in a cylinder on a floor: at rest, floor + mould friction carry the weight.
  World w;
  add_material(w, "m", 2500, 5e7, 0.25);
  hertz_everywhere(w, 0.3, 0.3);
  w.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  Wall c;
  c.shape = WallShape::Cylinder;
  c.radius = 0.01;
  c.height = 0.1;
  w.walls.push_back(c);
  Rng rng(1);
  FillRegion reg;
  reg.kind = FillRegion::Kind::Cylinder;
  reg.radius = 0.01;
  reg.height = 0.05;
  const std::vector<double> r(150, 0.0015);
  const auto x = random_fill(reg, r, {}, {}, rng);
  ASSERT_EQ(x.size(), r.size());
  double weight = 0.0;
  for (const auto& p : x) weight += sphere_mass(2500, 0.0015) * 9.81, w.particles.add_sphere(p, 0.0015, 2500, 0);
  w.initialize(0.2 * w.critical_time_step());
  while (w.time() < 0.8) w.step();
  for (const auto& p : w.particles.x) {
    ASSERT_LT(std::hypot(p.x(), p.y()), 0.01 - 0.0015 + 1e-4);
    ASSERT_GT(p.z(), 0.0015 - 1e-4);
  }
  const Energy e = w.energy();
  EXPECT_LT(e.kinetic, 1e-6 * weight * 0.01);
  EXPECT_NEAR(w.walls[0].force.z() + w.walls[1].force.z(), -weight, 1e-3 * weight);
}

TEST(Determinism, SpatialSortingDoesNotChangeThePhysics) {
  // Particles are renumbered along a Morton curve at rebuilds; contact history follows its pair, mirrored where i
  // and j swap. Summation order changes, so results agree to round-off, not bit for bit (measured 5e-15 m after
  // 1000 steps; a pour is chaotic, so round-off grows later on); a lost or unmirrored tangential spring would
  // show at once on this frictional bed.
  auto run = [](int sort_every) {
    World w;
    w.settings.sort_every = sort_every;
    w.settings.sort_min_particles = 100;
    w.settings.skin = 5e-5;  // frequent rebuilds, so frequent renumbering
    add_material(w, "m", 2500, 5e7, 0.25);
    hertz_everywhere(w, 0.5, 0.5);
    const double L = 0.03;
    open_box(w, L);
    Rng rng(9);
    FillRegion box;
    box.max = Vec3(L, L, 0.012);
    const std::vector<double> r(400, 0.0012);
    for (const auto& p : random_fill(box, r, {}, {}, rng))
      w.particles.add_sphere(p, 0.0012, 2500, 0, Vec3(0.2, 0, -0.3));
    w.initialize(0.2 * w.critical_time_step());
    for (int s = 0; s < 1000; ++s) w.step();
    return w;
  };
  const World a = run(1), b = run(0);
  EXPECT_GT(a.sorts(), 100u);
  EXPECT_EQ(b.sorts(), 0u);
  ASSERT_GT(a.active_contacts(), 150u);
  double worst = 0.0;
  for (std::int64_t id = 0; id < static_cast<std::int64_t>(a.particles.size()); ++id) {
    const auto ia = a.index_of_id(id), ib = b.index_of_id(id);
    ASSERT_EQ(a.particles.id[ia], id);
    worst = std::max(worst, (a.particles.x[ia] - b.particles.x[ib]).norm());
    worst = std::max(worst, (a.particles.omega[ia] - b.particles.omega[ib]).norm() * 1e-3);
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Neighbor, SlabOrderKeepsPartnersAndTheThreadBoundaryNearInMemory) {
  // A jittered lattice of touching spheres, 40 x 12 x 12, longest along x: after the renumbering of the first
  // rebuild, in slabs one mean diameter thick across x (about 144 spheres each: a lattice column can fall either
  // side of a slab's edge), every pair of the lists lies within about two slabs in memory (three allowed), and so
  // does every pair that a cut of the particles into two thread ranges separates
  // (World::spatial_sort: the lines crossing between cores are few and packed). The 3D Morton order, the control,
  // sends some pairs half the bed apart.
  auto lattice = [](SpatialOrder order) {
    World w;
    w.settings.spatial_order = order;
    w.settings.gravity = Vec3::Zero();
    add_material(w, "m", 2500, 5e7, 0.25);
    hertz_everywhere(w, 0.5, 0.5);
    Rng rng(3);
    const double r = 0.001;
    for (int z = 0; z < 12; ++z)
      for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 40; ++x) {
          const Vec3 jitter(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
          w.particles.add_sphere(2.0 * r * Vec3(x, y, z) + 2e-5 * jitter, r, 2500, 0);
        }
    w.initialize(0.2 * w.critical_time_step());
    return w;
  };
  const std::size_t per_slab = 144, n = 40 * per_slab;
  const World slabs = lattice(SpatialOrder::Slabs);
  ASSERT_EQ(slabs.sorts(), 1u);
  const ContactSet& c = slabs.particle_contacts();
  ASSERT_GT(c.size(), 2 * n);  // about three pairs per sphere
  const std::size_t cut = n / 2 + 37;
  std::size_t reach = 0, across = 0, reach_across = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    reach = std::max<std::size_t>(reach, c.j[k] - c.i[k]);
    if (c.i[k] < cut && c.j[k] >= cut)
      ++across, reach_across = std::max<std::size_t>(reach_across, std::max(cut - c.i[k], c.j[k] + 1 - cut));
  }
  EXPECT_LE(reach, 3 * per_slab);
  EXPECT_GT(across, per_slab / 2);  // the cut runs through the bed
  EXPECT_LE(reach_across, 3 * per_slab);
  const World morton = lattice(SpatialOrder::Morton);
  const ContactSet& m = morton.particle_contacts();
  std::size_t reach_morton = 0;
  for (std::size_t k = 0; k < m.size(); ++k) reach_morton = std::max<std::size_t>(reach_morton, m.j[k] - m.i[k]);
  EXPECT_GT(reach_morton, n / 4);
}

TEST(Contacts, HandKernelIsBitIdenticalToTheVectorisedOne) {
  // The AVX-512 kernel (contact/hertz_avx512.cpp) against the vectoriser's loop of hertz_kernel.cpp on the contacts
  // of a settling bed, bit for bit: one law and a mixture of two (rows per contact), with and without stiffness and
  // damping, over a range that starts and ends off a multiple of eight (the loop takes the tails); and with R* and
  // m* read from the contact list's arrays (as in a run) instead of computed.
  if (!detail::hand_hertz_available()) GTEST_SKIP() << "no AVX-512 on this processor";
  World w = poured_bed(1500, NeighborMethod::Cells, 0.03);
  for (int s = 0; s < 3000; ++s) w.step();
  const ContactSet& c = w.particle_contacts();
  const auto& law = static_cast<const HertzMindlinLaw&>(*w.interactions.laws()[0]);
  const std::size_t n = c.size();
  ASSERT_GT(n, 1000u);
  double rows[2 * kFamilyRow];
  const PairFamily* family = law.pair_family(rows);
  std::copy_n(rows, kFamilyRow, rows + kFamilyRow);
  rows[kFamilyRow + 0] *= 1.7;  // E*
  rows[kFamilyRow + 4] *= 0.3;  // friction: more sliding contacts
  std::vector<std::int16_t> L(n);
  Rng rng(5);
  for (auto& l : L) l = static_cast<std::int16_t>(rng.uniform() < 0.4);
  struct Out {
    std::vector<double> h, fn, sn, cn, en;
    std::vector<Vec3> f, ti, tj;
    std::vector<std::uint8_t> act;
  };
  ASSERT_EQ(c.radius_eff.size(), n);
  ASSERT_EQ(c.mass_eff.size(), n);
  // cached: the kernel reads R* and m* from the list's arrays (World::rebuild_lists), as in a run, instead of
  // computing them from the particles' radii and masses
  auto run = [&](bool hand, bool loads, bool mixed, bool cached = false) {
    Out o{c.history,
          std::vector<double>(n, 7.0),
          std::vector<double>(n, 7.0),
          std::vector<double>(n, 7.0),
          std::vector<double>(n, 7.0),
          std::vector<Vec3>(n, Vec3::Constant(7.0)),
          std::vector<Vec3>(n, Vec3::Constant(7.0)),
          std::vector<Vec3>(n, Vec3::Constant(7.0)),
          c.active};
    const Particles& P = w.particles;
    const PairBatch b{P.x.data(),
                      P.v.data(),
                      P.omega.data(),
                      P.radius.data(),
                      P.mass.data(),
                      c.i.data(),
                      c.j.data(),
                      o.h.data(),
                      c.stride,
                      o.f.data(),
                      o.ti.data(),
                      o.tj.data(),
                      o.fn.data(),
                      loads ? o.sn.data() : nullptr,
                      loads ? o.cn.data() : nullptr,
                      o.en.data(),
                      o.act.data(),
                      w.dt(),
                      cached ? c.radius_eff.data() : nullptr,
                      cached ? c.mass_eff.data() : nullptr};
    detail::set_hand_kernels(hand);
    // three calls, as a thread's chunks would make them: [0, 3), [3, n - 5), [n - 5, n)
    for (auto [lo, hi] : {std::pair<std::size_t, std::size_t>{0, 3}, {3, n - 5}, {n - 5, n}})
      family->kernel(b, lo, hi, mixed ? L.data() : nullptr, rows, mixed ? 2 : 1);
    detail::set_hand_kernels(true);
    return o;
  };
  for (bool loads : {false, true})
    for (bool mixed : {false, true}) {
      SCOPED_TRACE(testing::Message() << "loads " << loads << ", mixed " << mixed);
      const Out a = run(true, loads, mixed), b = run(false, loads, mixed), k = run(true, loads, mixed, true);
      expect_same_pair_results(a, b);
      expect_same_pair_results(k, b);
      if (loads) {
        EXPECT_TRUE(same_bits(a.sn, b.sn));
        EXPECT_TRUE(same_bits(a.cn, b.cn));
        EXPECT_TRUE(same_bits(k.sn, b.sn));
        EXPECT_TRUE(same_bits(k.cn, b.cn));
      }
      // the comparison is not empty: contacts in touch, some sliding (the spring set back to the cap)
      std::size_t touching = 0, sliding = 0;
      for (std::size_t k = 0; k < n; ++k) {
        if (a.act[k] != 1) continue;
        ++touching;
        const Vec3 normal = (w.particles.x[c.j[k]] - w.particles.x[c.i[k]]).normalized();
        const Vec3 tangential = a.f[k] + a.fn[k] * normal;  // force on i = tangential - F_n n
        const double mu = rows[(mixed ? kFamilyRow * L[k] : 0) + 4];
        sliding += a.fn[k] > 0.0 && tangential.norm() >= (1.0 - 1e-9) * mu * a.fn[k];
      }
      EXPECT_GT(touching, 500u);
      EXPECT_GT(sliding, 10u);
    }
}

TEST(Contacts, VectorHertzKernelMatchesTheScalarTwin) {
  // HertzMindlinLaw::pair_batch (written for the vectoriser) against the generic loop over evaluate(), on the
  // contacts of a settling bed: the same forces, torques and springs to round-off.
  World w = poured_bed(1500, NeighborMethod::Cells, 0.03);
  for (int s = 0; s < 3000; ++s) w.step();
  const ContactSet& c = w.particle_contacts();
  const auto& law = static_cast<const HertzMindlinLaw&>(*w.interactions.laws()[0]);
  const std::size_t n = c.size();
  struct Out {
    std::vector<double> h, fn, sn, cn, en;
    std::vector<Vec3> f, ti, tj;
    std::vector<std::uint8_t> act;
  };
  auto run = [&](bool vector) {
    Out o{c.history,
          std::vector<double>(n),
          std::vector<double>(n),
          std::vector<double>(n),
          std::vector<double>(n),
          std::vector<Vec3>(n),
          std::vector<Vec3>(n),
          std::vector<Vec3>(n),
          c.active};
    const Particles& P = w.particles;
    const PairBatch b{P.x.data(),  P.v.data(),  P.omega.data(), P.radius.data(), P.mass.data(), c.i.data(),
                      c.j.data(),  o.h.data(),  c.stride,       o.f.data(),      o.ti.data(),   o.tj.data(),
                      o.fn.data(), o.sn.data(), o.cn.data(),    o.en.data(),     o.act.data(),  w.dt()};
    if (vector)
      law.pair_batch(b, 0, n);
    else
      law.scalar_pair_batch(b, 0, n);
    return o;
  };
  const Out a = run(true), b = run(false);
  std::size_t loaded = 0;
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(a.act[k] == 1, b.act[k] == 1) << k;
    if (b.act[k] != 1) {
      ASSERT_EQ(a.f[k], Vec3::Zero());
      continue;
    }
    ++loaded;
    const double scale = b.f[k].norm() + 1e-30;
    ASSERT_LT((a.f[k] - b.f[k]).norm(), 1e-12 * scale) << k;
    ASSERT_LT((a.ti[k] - b.ti[k]).norm(), 1e-12 * scale * 0.002) << k;
    ASSERT_NEAR(a.fn[k], b.fn[k], 1e-12 * scale);
    ASSERT_NEAR(a.en[k], b.en[k], 1e-10 * std::abs(b.en[k]) + 1e-30);
    for (int d = 0; d < 3; ++d) ASSERT_NEAR(a.h[3 * k + d], b.h[3 * k + d], 1e-12 * 1e-3);
  }
  EXPECT_GT(loaded, 500u);
}

TEST(Integrate, SeriesRotationMatchesTrigonometryUpToItsLimit) {
  // small_rotation()'s series against Eigen's angle-axis rotation, for angles from 1e-9 rad to its limit of 0.1 rad
  // about random axes: the same quaternion to a few units in the last place (tolerance 4e-16 per coefficient).
  // Below 1e-3 rad it is the series to a^4 bit for bit, as the integrator used before the series grew.
  Rng rng(7);
  double worst = 0.0;
  for (int k = 0; k <= 80; ++k) {
    const double a = 1e-9 * std::pow(1e8, k / 80.0);
    const Vec3 axis = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    const Vec3 theta = a * axis;
    const Quat s = small_rotation(theta), t = rotation_from_vector(theta);
    for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(s.coeffs()[c] - t.coeffs()[c]));
    if (a < 1e-3) {
      const double a2 = theta.squaredNorm();
      const Quat old(1.0 - a2 / 8.0 + a2 * a2 / 384.0, (0.5 - a2 / 48.0 + a2 * a2 / 3840.0) * theta.x(),
                     (0.5 - a2 / 48.0 + a2 * a2 / 3840.0) * theta.y(),
                     (0.5 - a2 / 48.0 + a2 * a2 / 3840.0) * theta.z());
      ASSERT_EQ(s.coeffs(), old.coeffs()) << a;
    }
  }
  EXPECT_LT(worst, 4e-16);
  EXPECT_GT(small_rotation(Vec3(0.2, 0.0, 0.0)).w(), 0.0);  // beyond the limit: trigonometry
  EXPECT_NEAR(small_rotation(Vec3(0.2, 0.0, 0.0)).w(), std::cos(0.1), 1e-16);
}

TEST(Integrate, FastSpinnerTurnsByOmegaTimesTime) {
  // A free sphere spinning at 0.05 rad per step (the old series' limit was 1e-3) about a tilted axis: after 2000
  // steps its orientation is the rotation by 100 rad about that axis, to 1e-10.
  World w;
  w.settings.gravity = Vec3::Zero();
  add_material(w, "m", 2500, 5e7, 0.25);
  hertz_everywhere(w, 0.5, 0.5);
  const Vec3 axis = Vec3(1.0, -2.0, 0.5).normalized();
  const double dt = 1e-5, per_step = 0.05;
  w.particles.add_sphere(Vec3::Zero(), 0.002, 2500, 0, Vec3::Zero(), axis * (per_step / dt));
  w.initialize(dt);
  for (int s = 0; s < 2000; ++s) w.step();
  const Quat expect(Eigen::AngleAxisd(std::fmod(2000 * per_step, 4 * kPi), axis));
  EXPECT_LT(w.particles.q[0].angularDistance(expect), 1e-10);
}

namespace {
/// What a wall batch writes, for comparing two ways of computing the same contacts: springs given, every result
/// set to 7 beforehand so that a contact left unwritten shows.
struct WallOut {
  std::vector<double> h, fn, sn, cn, en;
  std::vector<Vec3> f, ti, tj;
  std::vector<std::uint8_t> act;
  WallOut(std::vector<double> history, std::vector<std::uint8_t> states)
      : h(std::move(history)),
        fn(states.size(), 7.0),
        sn(states.size(), 7.0),
        cn(states.size(), 7.0),
        en(states.size(), 7.0),
        f(states.size(), Vec3::Constant(7.0)),
        ti(states.size(), Vec3::Constant(7.0)),
        tj(states.size(), Vec3::Constant(7.0)),
        act(std::move(states)) {}
  WallBatch batch(const Particles& P, const std::vector<std::uint32_t>& ci, const std::vector<std::uint32_t>& cw,
                  const std::vector<Wall>& walls, int stride, double dt) {
    return WallBatch{P.x.data(), P.v.data(),   P.omega.data(), P.radius.data(), P.mass.data(), ci.data(),
                     cw.data(),  walls.data(), h.data(),       stride,          f.data(),      ti.data(),
                     tj.data(),  fn.data(),    sn.data(),      cn.data(),       en.data(),     act.data(),
                     dt};
  }
};
}  // namespace

TEST(Contacts, HertzWallBlocksAreBitIdenticalToTheScalarLoop) {
  // The blocked wall kernel of contact/hertz_wall.cpp against the generic loop over evaluate() (its twin), bit for
  // bit in every result and spring: the spheres of a bed settled in a cylindrical mould on a floor, each paired
  // with the floor, the mould (narrowed a little, so that the rim presses) and a disc lid set just into the bed's
  // top, all three tilted a little; the walls moving and spinning (so that the wall's velocity at the contact point
  // counts); springs of several sizes, states 0, 1 and 2; ranges that start and end off the kernel's blocks of 64;
  // history strides 3 and 6 (a world whose other laws keep more history).
  World w;
  add_material(w, "m", 2500, 5e7, 0.25);
  hertz_everywhere(w, 0.5, 0.3);
  Wall floor = plane(Vec3::Zero(), Vec3::UnitZ());
  Wall mould;
  mould.shape = WallShape::Cylinder;
  mould.radius = 0.02;
  mould.height = 0.06;
  w.walls = {floor, mould};
  Rng rng(11);
  FillRegion box;
  box.kind = FillRegion::Kind::Cylinder;
  box.radius = 0.0195;
  box.height = 0.03;
  const Cloud cloud = uniform_cloud(box, 1400, 0.001, 0.0016, rng);
  for (std::size_t k = 0; k < cloud.x.size(); ++k)
    w.particles.add_sphere(cloud.x[k], cloud.r[k], 2500, 0, Vec3(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), -0.2));
  w.initialize(0.2 * w.critical_time_step());
  for (int s = 0; s < 1500; ++s) w.step();
  const Particles& P = w.particles;
  const std::size_t np = P.size();
  ASSERT_GT(np, 500u);
  double top = 0.0;
  for (std::size_t p = 0; p < np; ++p) top = std::max(top, P.x[p].z() + P.radius[p]);
  std::vector<Wall> walls = w.walls;
  // Tilted a little, so that no component of a normal is zero (the order of a dot product's terms then shows).
  walls[0].axis = Vec3(0.03, -0.02, 1.0).normalized();
  walls[1].axis = Vec3(-0.01, 0.015, 1.0).normalized();
  walls[1].radius = 0.0196;
  walls[1].velocity = Vec3(0.01, -0.02, 0.005);
  walls[1].omega = Vec3(0.3, 0.1, 2.0);
  Wall lid;
  lid.shape = WallShape::Disc;
  lid.point0 = lid.point = Vec3(0, 0, top - 0.0015);
  lid.axis0 = lid.axis = -Vec3(0.02, 0.01, 1.0).normalized();
  lid.radius = 0.02;
  lid.velocity = Vec3(0.0, 0.0, -0.05);
  lid.omega = Vec3(-0.5, 0.2, 0.0);
  walls.push_back(lid);
  // Every sphere against every wall, sorted by sphere, as the engine's lists are.
  std::vector<std::uint32_t> ci, cw;
  for (std::size_t p = 0; p < np; ++p)
    for (std::uint32_t k = 0; k < 3; ++k) ci.push_back(static_cast<std::uint32_t>(p)), cw.push_back(k);
  const std::size_t n = ci.size();
  std::vector<std::uint8_t> act(n);
  for (auto& a : act) a = static_cast<std::uint8_t>(rng.uniform() * 3.0);
  const auto& law = static_cast<const HertzMindlinLaw&>(*w.interactions.laws()[0]);
  for (int stride : {3, 6}) {
    std::vector<double> hist(n * stride);
    for (std::size_t k = 0; k < n; ++k)
      if (k % 3 != 0)
        for (int s = 0; s < stride; ++s) hist[k * stride + s] = rng.uniform(-2e-5, 2e-5);
    auto run = [&](bool blocked) {
      WallOut o(hist, act);
      const WallBatch b = o.batch(P, ci, cw, walls, stride, w.dt());
      for (auto [lo, hi] : {std::pair<std::size_t, std::size_t>{0, 5}, {5, n - 70}, {n - 70, n}}) {
        if (blocked)
          law.wall_batch(b, lo, hi);
        else
          law.ContactLawImpl<HertzMindlinLaw>::wall_batch(b, lo, hi);
      }
      return o;
    };
    SCOPED_TRACE(testing::Message() << "stride " << stride);
    const WallOut a = run(true), b = run(false);
    expect_same_pair_results(a, b);
    EXPECT_TRUE(same_bits(a.sn, b.sn));
    EXPECT_TRUE(same_bits(a.cn, b.cn));
    // the comparison is not empty: contacts in touch with each wall, some of them sliding, and cleared ones
    std::size_t touching[3] = {0, 0, 0}, sliding = 0, cleared = 0;
    for (std::size_t k = 0; k < n; ++k) {
      cleared += act[k] != 0 && a.act[k] == 0;
      if (a.act[k] != 1) continue;
      ++touching[cw[k]];
      // force on the sphere -F_n n + F_t with F_t normal to n: |F_t|^2 = |F|^2 - F_n^2, capped at (mu F_n)^2
      const double ft2 = a.f[k].squaredNorm() - a.fn[k] * a.fn[k];
      sliding += a.fn[k] > 0.0 && ft2 >= (1.0 - 1e-6) * 0.09 * a.fn[k] * a.fn[k];
    }
    EXPECT_GT(touching[0], 20u);
    EXPECT_GT(touching[1], 20u);
    EXPECT_GT(touching[2], 20u);
    EXPECT_GT(sliding, 10u);
    EXPECT_GT(cleared, 100u);
  }
}

TEST(Contacts, HertzWallBlocksOfSeveralLawsAreEachLawsOwn) {
  // HertzMindlinLaw::wall_batch_mixed over a range whose contacts alternate between two Hertz-Mindlin laws (stones
  // and mastic on the same steel, as in the gyratory mould), each contact's constants taken from its own law:
  // bit for bit what each law's own wall_batch() gives that contact alone, in every result and spring. Spheres of
  // two materials in a tilted cylinder on a tilted floor, all overlapping a little or in reach, with springs set;
  // ranges off the kernel's blocks of 64.
  World w;
  add_material(w, "stone", 2650, 5e7, 0.25);
  add_material(w, "mastic", 2150, 2e7, 0.35);
  add_material(w, "steel", 7800, 2e11, 0.3);
  const HertzMindlinLaw stone(w.materials[0], w.materials[2], 0.5, 0.4),
      mastic(w.materials[1], w.materials[2], 0.3, 0.6);
  Wall floor = plane(Vec3::Zero(), Vec3(0.03, -0.02, 1.0).normalized());
  Wall mould;
  mould.shape = WallShape::Cylinder;
  mould.radius = 0.0192;  // the cloud reaches 0.0195: the outer spheres press on the rim
  mould.height = 0.06;
  mould.axis0 = mould.axis = Vec3(-0.01, 0.015, 1.0).normalized();
  mould.velocity = Vec3(0.01, -0.02, 0.005);
  mould.omega = Vec3(0.3, 0.1, 2.0);
  const std::vector<Wall> walls{floor, mould};
  Rng rng(5);
  FillRegion box;
  box.kind = FillRegion::Kind::Cylinder;
  box.radius = 0.0195;
  box.height = 0.01;
  const Cloud cloud = uniform_cloud(box, 600, 0.001, 0.0016, rng);
  Particles& P = w.particles;
  for (std::size_t k = 0; k < cloud.x.size(); ++k)
    P.add_sphere(cloud.x[k] - Vec3(0, 0, 0.0004), cloud.r[k], 2500, static_cast<int>(k % 3 == 0),
                 Vec3(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), -0.2),
                 Vec3(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)));
  std::vector<std::uint32_t> ci, cw;
  std::vector<std::int16_t> law;
  for (std::size_t p = 0; p < P.size(); ++p)
    for (std::uint32_t k = 0; k < 2; ++k) {
      ci.push_back(static_cast<std::uint32_t>(p)), cw.push_back(k);
      law.push_back(static_cast<std::int16_t>(P.material[p]));
    }
  const HertzMindlinLaw* laws[2] = {&stone, &mastic};
  const std::size_t n = ci.size();
  std::vector<double> hist(3 * n);
  for (std::size_t k = 0; k < n; ++k)
    if (k % 4 != 0)
      for (int s = 0; s < 3; ++s) hist[3 * k + s] = rng.uniform(-2e-5, 2e-5);
  auto run = [&](bool mixed) {
    WallOut o(hist, std::vector<std::uint8_t>(n, 1));
    const WallBatch b = o.batch(P, ci, cw, walls, 3, 1e-6);
    if (mixed) {
      for (auto [lo, hi] : {std::pair<std::size_t, std::size_t>{0, 7}, {7, n - 70}, {n - 70, n}})
        HertzMindlinLaw::wall_batch_mixed(b, lo, hi, law.data(), laws);
    } else {
      for (std::size_t k = 0; k < n; ++k) laws[law[k]]->wall_batch(b, k, k + 1);
    }
    return o;
  };
  const WallOut a = run(true), b = run(false);
  expect_same_pair_results(a, b);
  EXPECT_TRUE(same_bits(a.sn, b.sn));
  EXPECT_TRUE(same_bits(a.cn, b.cn));
  // not an empty comparison: both laws in touch with both walls, and the laws alternating along the list
  std::size_t touching[2][2] = {{0, 0}, {0, 0}}, switches = 0;
  for (std::size_t k = 0; k < n; ++k) {
    switches += k > 0 && law[k] != law[k - 1];
    if (a.act[k] == 1) ++touching[law[k]][cw[k]];
  }
  EXPECT_GT(switches, n / 4);
  for (int l = 0; l < 2; ++l)
    for (int k = 0; k < 2; ++k) EXPECT_GT(touching[l][k], 10u) << "law " << l << ", wall " << k;
}

TEST(Stability, AnOverlapBeyondTheLimitNamesBothParticlesAndTheirContactLaw) {
  // The stop message is what a user acts on: which particles (material and size), and which interaction to stiffen.
  World w;
  w.settings.gravity = Vec3::Zero();
  add_material(w, "stone", 2650.0, 1e9, 0.25);
  add_material(w, "mastic", 2000.0, 5e8, 0.35);
  hertz_everywhere(w, 0.5, 0.5);
  const double big = 5e-3, small = 1e-3, overlap = 0.6 * small;
  w.particles.add_sphere(Vec3(0, 0, 0), big, 2650.0, 0);
  w.particles.add_sphere(Vec3(big + small - overlap, 0, 0), small, 2000.0, 1);
  w.initialize(1e-7);
  EXPECT_EQ(w.stability_problem(0.7), "");  // 60 % is within a 70 % limit
  const std::string m = w.stability_problem(0.5);
  EXPECT_NE(m.find("particles 0 (stone, radius 5 mm) and 1 (mastic, radius 1 mm) overlap by 0.0006 m (60 % of the "
                   "smaller radius, limit 50 %)"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("the hertz_mindlin contact between stone and mastic is likely too soft for the load it carries"),
            std::string::npos)
      << m;
}
