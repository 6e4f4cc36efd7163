// World::save_state / restore_state: a world stopped, saved and restored into a fresh copy of the same scene goes on
// bit for bit as if never stopped, on 1 and 2 threads; a damaged image is refused.
#include <gtest/gtest.h>
#include <omp.h>

#include "pavedem/scenario/fill.hpp"
#include "util.hpp"

using namespace pavedem;
using namespace pavedem::test;

namespace {

/// A frictional polydisperse pour under a servo lid, 2600 spheres (above the Morton renumbering threshold).
World make_world() {
  World w;
  w.settings.skin = 1e-4;
  add_material(w, "m", 2500, 5e7, 0.25);
  hertz_everywhere(w, 0.5, 0.5);
  servo_mould(w, 0.02, 0.2, 0.05, 2.0, 0.1);
  Rng rng(5);
  FillRegion reg;
  reg.kind = FillRegion::Kind::Cylinder;
  reg.radius = 0.02;
  reg.height = 0.045;
  const Cloud c = uniform_cloud(reg, 2600, 0.0008, 0.0011, rng);
  for (std::size_t k = 0; k < c.x.size(); ++k) w.particles.add_sphere(c.x[k], c.r[k], 2500, 0, Vec3(0, 0, -0.3));
  return w;
}

void expect_identical(const World& a, const World& b) {
  ASSERT_EQ(a.steps(), b.steps());
  ASSERT_EQ(a.rebuilds(), b.rebuilds());
  for (std::size_t p = 0; p < a.particles.size(); ++p) {
    ASSERT_EQ(a.particles.id[p], b.particles.id[p]);
    ASSERT_EQ(a.particles.x[p], b.particles.x[p]) << p;
    ASSERT_EQ(a.particles.v[p], b.particles.v[p]) << p;
    ASSERT_EQ(a.particles.omega[p], b.particles.omega[p]) << p;
  }
  for (std::size_t k = 0; k < a.walls.size(); ++k) ASSERT_EQ(a.walls[k].point, b.walls[k].point);
}

}  // namespace

TEST(Checkpoint, RestoredWorldContinuesBitForBitOnOneAndTwoThreads) {
  const RestoreThreadCount restore;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    World straight = make_world();
    const double dt = 0.2 * straight.critical_time_step();
    straight.initialize(dt);
    for (int s = 0; s < 3000; ++s) straight.step();

    World first = make_world();
    first.initialize(dt);
    for (int s = 0; s < 1500; ++s) first.step();
    BinaryWriter out;
    first.save_state(out);
    // Resume on the other thread count.
    omp_set_num_threads(3 - threads);
    World second = make_world();
    BinaryReader in(out.data().data(), out.data().size());
    second.restore_state(in);
    EXPECT_TRUE(in.at_end());
    for (int s = 0; s < 1500; ++s) second.step();
    EXPECT_GT(second.sorts(), 1u);
    expect_identical(straight, second);
  }
}

TEST(Checkpoint, DamagedImagesAreRefused) {
  World w = make_world();
  w.initialize(0.2 * w.critical_time_step());
  for (int s = 0; s < 50; ++s) w.step();
  BinaryWriter out;
  w.save_state(out);
  const std::string& img = out.data();
  {
    World fresh = make_world();
    BinaryReader in(img.data(), img.size() / 2);  // truncated
    EXPECT_THROW(fresh.restore_state(in), InputError);
  }
  {
    World other = make_world();
    other.walls.pop_back();  // another scene: one wall fewer
    BinaryReader in(img.data(), img.size());
    EXPECT_THROW(other.restore_state(in), InputError);
  }
  {
    std::string bad = img;
    bad[0] ^= 0x55;  // not a world image
    World fresh = make_world();
    BinaryReader in(bad.data(), bad.size());
    EXPECT_THROW(fresh.restore_state(in), InputError);
  }
}
