// Mix design: size classes, sphere draws and volumetrics, against hand calculations and Chen, Huang and Shu's Table 2.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "pavedem/core/types.hpp"
#include "pavedem/mix/mix.hpp"

namespace {

using namespace pavedem;

// Wang et al. 2025, Table 1: the dense-graded asphalt concrete's sieves (m) and percent passing.
const std::vector<double> kWang2025Sieves = {19e-3,   12.5e-3, 9.5e-3, 4.75e-3, 2.36e-3,
                                             1.18e-3, 0.6e-3,  0.3e-3, 0.15e-3, 0.075e-3};
const std::vector<double> kWang2025Passing = {100, 98, 88, 54, 35, 21, 14, 10, 8, 6.3};

TEST(Mix, SieveTableGivesClassesRetainedBetweenSieves) {
  const auto c = classes_from_sieves(kWang2025Sieves, kWang2025Passing, 2.36e-3);
  ASSERT_EQ(c.size(), 10u);                      // 9 intervals and the pan
  EXPECT_NEAR(c[0].mass_fraction, 0.02, 1e-12);  // 12.5-19
  EXPECT_NEAR(c[2].mass_fraction, 0.34, 1e-12);  // 4.75-9.5
  EXPECT_NEAR(c[3].mass_fraction, 0.19, 1e-12);  // 2.36-4.75
  EXPECT_FALSE(c[3].fine);
  EXPECT_TRUE(c[4].fine);
  EXPECT_NEAR(c.back().mass_fraction, 0.063, 1e-12);  // the pan
  EXPECT_EQ(c.back().d_min, 0.0);
  double sum = 0.0;
  for (const auto& k : c) sum += k.mass_fraction;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_EQ(c[2].name(), "4.75-9.5 mm");
}

TEST(Mix, ClassStraddlingTheCutoffIsSplitInProportionToSize) {
  // 3 mm lies in 2.36-4.75: (4.75 - 3) / (4.75 - 2.36) of its 19 % stays coarse.
  const auto c = classes_from_sieves(kWang2025Sieves, kWang2025Passing, 3e-3);
  ASSERT_EQ(c.size(), 11u);
  EXPECT_DOUBLE_EQ(c[3].d_min, 3e-3);
  EXPECT_NEAR(c[3].mass_fraction, 0.19 * 1.75 / 2.39, 1e-12);
  EXPECT_NEAR(c[4].mass_fraction, 0.19 * 0.64 / 2.39, 1e-12);
  EXPECT_TRUE(c[4].fine);
}

TEST(Mix, BadGradationsAreRefusedWithTheReason) {
  auto msg = [](auto f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::vector<double> rising = kWang2025Passing;
  rising[5] = 40;  // 1.18 mm passes more than 2.36 mm
  EXPECT_NE(msg([&] { classes_from_sieves(kWang2025Sieves, rising, 2.36e-3); }).find("passing rises"),
            std::string::npos);
  std::vector<double> top = kWang2025Passing;
  top[0] = 99;
  EXPECT_NE(msg([&] { classes_from_sieves(kWang2025Sieves, top, 2.36e-3); }).find("must pass 100"), std::string::npos);
  EXPECT_NE(msg([&] {
              classes_from_bins({0, 3e-3}, {3e-3, 5e-3}, {27, 10}, 3e-3);
            }).find("sum to 37 %"),
            std::string::npos);
  EXPECT_NE(msg([&] { classes_from_bins({5e-3}, {3e-3}, {100}, 3e-3); }).find("not a size range"), std::string::npos);
}

TEST(Mix, SmartRockStudyBinsSumToOne) {
  // SmartRock study 2021, Table 5: 0-3 27 %, 3-5 10 %, 5-10 19 %, 10-15 15 %, 15-25 26 %, mineral powder (< 0.075) 3 %.
  const auto c = classes_from_bins({0, 3e-3, 5e-3, 10e-3, 15e-3, 0}, {3e-3, 5e-3, 10e-3, 15e-3, 25e-3, 0.075e-3},
                                   {27, 10, 19, 15, 26, 3}, 3e-3);
  ASSERT_EQ(c.size(), 6u);
  EXPECT_DOUBLE_EQ(c[0].d_max, 25e-3);  // sorted coarse to fine
  double coarse = 0.0;
  for (const auto& k : c)
    if (!k.fine) coarse += k.mass_fraction;
  EXPECT_NEAR(coarse, 0.70, 1e-12);
}

TEST(Mix, DrawnDiametersSpreadTheMassEvenlyOverTheClass) {
  // With p(d) ~ d^-3 the mass density d^3 p(d) is flat: each half of [a, b] by size holds half the mass.
  Rng rng(5);
  const double a = 4.75e-3, b = 9.5e-3, mid = 0.5 * (a + b);
  double lower = 0.0, total = 0.0, cube = 0.0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double d = draw_diameter(a, b, rng);
    ASSERT_GE(d, a);
    ASSERT_LE(d, b);
    total += d * d * d;
    if (d < mid) lower += d * d * d;
    cube += d * d * d;
  }
  EXPECT_NEAR(lower / total, 0.5, 0.01);
  EXPECT_NEAR(cube / n / mean_cube_diameter(a, b), 1.0, 0.01);
}

MixDesign wang2025_mix(FinesMode fines) {
  MixDesign m;
  m.classes = classes_from_sieves(kWang2025Sieves, kWang2025Passing, 2.36e-3);
  m.binder_fraction = 0.058;
  m.gmm = m.gmm_without_absorption();
  m.mass = 0.3;
  m.fines = fines;
  m.mastic_volume_fraction = 0.10;
  return m;
}

TEST(Mix, SpecimenVolumesFollowTheMixDesign) {
  const MixDesign m = wang2025_mix(FinesMode::Mastic);
  Rng rng(3);
  const SpecimenSpheres s = draw_specimen(m, rng);
  // Coarse spheres: the volume of the aggregate coarser than 2.36 mm (65 % of the aggregate), within one stone.
  const double coarse = 0.65 * (1.0 - 0.058) * 0.3 / 2650.0;
  EXPECT_NEAR(s.coarse_volume, coarse, kPi / 6.0 * std::pow(19e-3, 3));
  // Mastic balls fill 10 % of the particle volume.
  EXPECT_NEAR((s.total_volume - s.coarse_volume) / s.total_volume, 0.10, 0.002);
  EXPECT_TRUE(std::is_sorted(s.diameter.rbegin(), s.diameter.rend()));
  EXPECT_NEAR(static_cast<double>(s.diameter.size()), expected_sphere_count(m), 0.05 * s.diameter.size());
  // Each class's spheres lie in its size range.
  for (std::size_t k = 0; k < s.diameter.size(); ++k) {
    if (!s.group_coarse[s.group[k]]) {
      EXPECT_DOUBLE_EQ(s.diameter[k], 2e-3);
      continue;
    }
    const SizeClass& c = m.classes[s.group[k]];
    EXPECT_GE(s.diameter[k], c.d_min);
    EXPECT_LE(s.diameter[k], c.d_max);
  }
  // The same seed draws the same specimen.
  Rng again(3);
  EXPECT_EQ(draw_specimen(m, again).diameter, s.diameter);
}

TEST(Mix, GmmWithoutAbsorption) {
  const MixDesign m = wang2025_mix(FinesMode::Mastic);
  EXPECT_NEAR(m.gmm, 100.0 / (94.2 / 2.65 + 5.8 / 1.03), 1e-12);
}

TEST(Mix, MassHeightVolumetrics) {
  // 1.2 kg in a 100 mm mould, 63.5 mm tall, Gmm 2.45: 100 x 1.2 / (pi 0.05^2 0.0635) / 2450.
  const Volumetrics v = volumetrics_mass_height(1.2, 2.45, 0.05, 0.0635);
  EXPECT_NEAR(v.gmm_percent, 100.0 * 1.2 / (kPi * 0.0025 * 0.0635) / 2450.0, 1e-9);
  EXPECT_NEAR(v.gmm_percent + v.air_voids_percent, 100.0, 1e-12);
}

TEST(Mix, CoarseEstimateReproducesChenHuangShuTable2) {
  // Chen, Huang and Shu, Table 2: coarse packing (volume %) of its five gradations and the fine and binder volumes it
  // derived. Their 2.36 mm passing (ASTM D3515 19 mm upper 49, mid 36, lower 23; SMA 20; Superpave 26, see
  // examples/chen_huang_shu_*.toml) and 5.1 % binder (Gsb 2.65, Gb 1.03) give the fine and binder columns back.
  struct Row {
    double passing, coarse, fine, binder, voids;
  };
  const Row rows[] = {{49, 69.03, 66.41, 18.70, -54.13},
                      {36, 69.77, 39.25, 15.00, -24.02},
                      {23, 69.38, 20.84, 12.39, -2.61},
                      {20, 67.13, 16.78, 11.58, 4.52},
                      {26, 64.23, 22.57, 11.96, 1.24}};
  for (const Row& r : rows) {
    MixDesign m;
    m.classes = {{2.36e-3, 25e-3, 1.0 - r.passing / 100.0, false}, {0.0, 2.36e-3, r.passing / 100.0, true}};
    m.binder_fraction = 0.051;
    m.gsb = 2.65;
    m.gb = 1.03;
    m.mass = 1.0;
    m.fines = FinesMode::Omit;
    const Volumetrics v = volumetrics_coarse_estimate(m, r.coarse / 100.0);
    EXPECT_NEAR(v.fine_percent, r.fine, 0.01 * r.fine + 0.15) << "passing " << r.passing;
    EXPECT_NEAR(v.binder_percent, r.binder, 0.02 * r.binder) << "passing " << r.passing;
    EXPECT_NEAR(v.air_voids_percent, r.voids, 1.0) << "passing " << r.passing;
    EXPECT_NEAR(v.gmm_percent, 100.0 - v.air_voids_percent, 1e-12);
  }
}

TEST(Mix, CoarseEstimateLimitIsWhereTheEstimateReadsOneHundred) {
  // Chen, Huang and Shu's ASTM upper limit (49 % passing 2.36 mm, 5.1 % binder): fines and binder are
  // 0.49 / 0.51 + (0.051 / 0.949 / 0.51) (2.65 / 1.03) = 1.2319 of the coarse volume, so the estimate reads 100 %Gmm
  // at a coarse packing of 1 / 2.2319 = 44.8 %: far below its Table 2 packing of 69 %, hence "air voids" of -54 %.
  MixDesign m;
  m.classes = {{2.36e-3, 25e-3, 0.51, false}, {0.0, 2.36e-3, 0.49, true}};
  m.binder_fraction = 0.051;
  m.gsb = 2.65;
  m.gb = 1.03;
  m.mass = 1.0;
  m.fines = FinesMode::Omit;
  const double by_hand = 1.0 / (1.0 + 0.49 / 0.51 + 0.051 / (0.949 * 0.51) * 2.65 / 1.03);
  EXPECT_NEAR(coarse_estimate_limit(m), by_hand, 1e-12);
  EXPECT_NEAR(volumetrics_coarse_estimate(m, coarse_estimate_limit(m)).gmm_percent, 100.0, 1e-9);
  EXPECT_GT(volumetrics_coarse_estimate(m, 0.69).gmm_percent, 100.0);
  // Without fines or binder the stones alone: 100 %Gmm only at a packing of 1.
  m.classes = {{2.36e-3, 25e-3, 1.0, false}};
  m.binder_fraction = 0.0;
  EXPECT_DOUBLE_EQ(coarse_estimate_limit(m), 1.0);
}

}  // namespace
