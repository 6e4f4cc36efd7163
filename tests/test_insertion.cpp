// Particles added during a run (World::insert_sphere, for a particle factory): an inserted sphere falls as the
// closed form of free fall says from the step it was added, lands and rests on the floor or on another sphere with
// the walls carrying every weight; a checkpoint holding inserted spheres goes on bit for bit; the results do not
// depend on the thread count; a world not marked as growing refuses.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "pavedem/core/binary.hpp"
#include "util.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

constexpr double kR = 3e-3, kDt = 1e-5;

/// A growing world: steel floor at z = 0 in a 0.1 m box, stones (Hertz-Mindlin, e 0.3, friction 0.5), one stone at
/// rest in a corner so that the world has a particle (and a time step) from the start.
World growing_world() {
  World w;
  add_material(w, "stone", 2650, 1e8, 0.25);
  hertz_everywhere(w, 0.3, 0.5);
  w.settings.growing = true;
  w.settings.viscous_damping = 5.0;
  open_box(w, 0.1);
  w.add_sphere(Vec3(0.01, 0.01, kR), kR, 0);
  w.initialize(kDt);
  return w;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

/// Inserts a sphere every 50 steps on a 6 x 6 grid of columns, 8 mm up, until `count` are in, then runs on.
void pour(World& w, int count, int steps) {
  int added = 0;
  for (int s = 0; s < steps; ++s) {
    if (s % 50 == 0 && added < count) {
      const int c = added % 36;
      const Vec3 at(0.015 + 0.014 * (c % 6), 0.015 + 0.014 * (c / 6), 0.03 + 0.002 * (added / 36));
      w.insert_sphere(at, kR * (0.8 + 0.01 * (added % 20)), 0, Vec3(0.0, 0.0, -0.5));
      ++added;
    }
    w.step();
  }
}

}  // namespace

TEST(Insertion, AnInsertedSphereFallsAsTheClosedFormFromTheStepItWasAdded) {
  World w = growing_world();
  w.settings.viscous_damping = 0.0;
  for (int s = 0; s < 100; ++s) w.step();
  const double t0 = w.time();
  const Vec3 x0(0.05, 0.05, 0.05), v0(0.1, 0.05, -0.2);
  const std::size_t p = w.insert_sphere(x0, kR, 0, v0);
  const Vec3 g = w.settings.gravity;
  double worst = 0.0;
  while (w.particles.x[w.index_of_id(1)].z() > 2.0 * kR) {
    w.step();
    const double t = w.time() - t0;
    const Vec3 want = x0 + v0 * t + 0.5 * g * t * t;
    worst = std::max(worst, (w.particles.x[w.index_of_id(1)] - want).norm());
  }
  EXPECT_EQ(p, 1u);
  EXPECT_LT(worst, 1e-12);  // velocity Verlet is exact for a constant force
  // It lands and, damped, rests on the floor: the floor carries both weights.
  w.settings.viscous_damping = 20.0;
  for (int s = 0; s < 40000; ++s) w.step();
  EXPECT_NEAR(-w.walls[0].force.z(), (w.true_mass(0) + w.true_mass(1)) * 9.81, 1e-6 * 9.81 * w.true_mass(0));
}

TEST(Insertion, AnInsertedSphereLandsOnAnotherAndTheFloorCarriesBoth) {
  World w = growing_world();
  for (int s = 0; s < 100; ++s) w.step();
  w.insert_sphere(Vec3(0.01, 0.01, 4.0 * kR), kR, 0);  // straight above: it stays on top
  for (int s = 0; s < 60000; ++s) w.step();
  const std::size_t top = w.index_of_id(1);
  EXPECT_GT(w.particles.x[top].z(), 2.5 * kR) << "it rests on the other, not beside it";
  Vec3 load = Vec3::Zero();
  for (const Wall& wall : w.walls) load += wall.force;
  EXPECT_NEAR(-load.z(), 2.0 * w.true_mass(0) * 9.81, 1e-6 * 9.81 * w.true_mass(0));
  EXPECT_EQ(w.active_contacts(), 2u);  // the pair and the floor
}

TEST(Insertion, ACheckpointWithInsertedSpheresGoesOnBitForBit) {
  World straight = growing_world(), first = growing_world();
  pour(straight, 40, 3000);
  pour(first, 40, 3000);
  BinaryWriter out;
  first.save_state(out);
  World second = growing_world();
  BinaryReader in(out.data().data(), out.data().size());
  second.restore_state(in);
  ASSERT_EQ(second.particles.size(), 41u);
  for (int s = 0; s < 2000; ++s) straight.step(), second.step();
  EXPECT_TRUE(same_bits(straight.particles.x, second.particles.x));
  EXPECT_TRUE(same_bits(straight.particles.omega, second.particles.omega));
  // A world that does not grow refuses an image with more particles than its scene.
  World fixed = growing_world();
  fixed.settings.growing = false;
  BinaryReader again(out.data().data(), out.data().size());
  EXPECT_THROW(fixed.restore_state(again), InputError);
}

TEST(Insertion, InsertedSpheresGiveTheSameBitsOnOneAndTwoThreads) {
  RestoreThreadCount restore;
  std::vector<Vec3> x[2];
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    World w = growing_world();
    pour(w, 300, 18000);  // past 256 particles the step runs in parallel
    ASSERT_EQ(w.particles.size(), 301u);
    // In id order (the spatial sort renumbers particles).
    for (std::int64_t id = 0; id < 301; ++id) x[threads - 1].push_back(w.particles.x[w.index_of_id(id)]);
  }
  EXPECT_TRUE(same_bits(x[0], x[1]));
}

TEST(Insertion, AWorldNotMarkedAsGrowingRefuses) {
  World w = growing_world();
  w.settings.growing = false;
  EXPECT_THROW(w.insert_sphere(Vec3(0.05, 0.05, 0.05), kR, 0), std::logic_error);
}
