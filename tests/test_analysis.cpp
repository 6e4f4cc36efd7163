// Analysis functions on synthetic inputs with known answers (docs/analysis.md).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "pavedem/analysis/compaction.hpp"
#include "pavedem/analysis/network.hpp"
#include "pavedem/analysis/rotation.hpp"
#include "pavedem/analysis/sensor_file.hpp"

using namespace pavedem;
using namespace pavedem::analysis;

namespace {

/// Amplitude of cycle k (1-based) of the synthetic sensor: falls linearly by 0.5 deg per cycle until cycle 13,
/// then stays at 4 deg.
double amplitude(int k) { return k <= 13 ? 10.0 - 0.5 * (k - 1) : 4.0; }

/// 30 rpm (2 s cycles) sampled at 100 Hz: angle_x = A_k sin(2 pi t / T) + 30 deg offset, angle_y = A_k / 2 cos(...)
/// and angle_z a steady drift of 1 deg per cycle (peak - valley within a cycle = 1 deg).
void synthetic(int cycles, std::vector<double>& t, std::array<std::vector<double>, 3>& a) {
  const double T = 2.0, dt = 0.01;
  for (int s = 0; s < static_cast<int>(cycles * T / dt); ++s) {
    const double time = s * dt;
    const int k = static_cast<int>(time / T) + 1;
    t.push_back(time);
    a[0].push_back(30.0 + amplitude(k) * std::sin(2.0 * kPi * time / T));
    a[1].push_back(0.5 * amplitude(k) * std::cos(2.0 * kPi * time / T));
    a[2].push_back(time / T);
  }
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("pavedem_test_analysis_" + name);
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

TEST(AnalysisRotation, SineWavePeakMinusValleyPerCycle) {
  std::vector<double> t;
  std::array<std::vector<double>, 3> a;
  synthetic(30, t, a);
  const auto cycles = relative_rotation(t, a, 2.0, 0.0);
  ASSERT_EQ(cycles.size(), 30u);
  for (const CycleRotation& c : cycles) {
    // Sampled sine: the extreme samples miss the true extremes by at most A (1 - cos(pi / 200)) ~ 1.2e-4 A.
    EXPECT_NEAR(c.rr[0], 2.0 * amplitude(c.cycle), 2e-3) << "cycle " << c.cycle;
    EXPECT_NEAR(c.rr[1], amplitude(c.cycle), 2e-3) << "cycle " << c.cycle;  // cosine: 2 x A/2
    EXPECT_NEAR(c.rr[2], 0.995, 1e-9);                                      // 199 sample steps of 0.005 deg
    EXPECT_NEAR(c.combined, std::sqrt(c.rr[0] * c.rr[0] + c.rr[1] * c.rr[1] + c.rr[2] * c.rr[2]), 1e-12);
    EXPECT_EQ(c.samples, 200);
  }
}

TEST(AnalysisRotation, UnwrapsAnglesThatCross180) {
  const std::vector<double> wrapped = {170.0, 178.0, -176.0, -170.0, 179.0, -179.0};
  const auto u = unwrap_degrees(wrapped);
  const std::vector<double> expected = {170.0, 178.0, 184.0, 190.0, 179.0, 181.0};
  for (std::size_t k = 0; k < u.size(); ++k) EXPECT_DOUBLE_EQ(u[k], expected[k]);
}

TEST(AnalysisRotation, CutOffLastCycleAndGapsAreLeftOut) {
  std::vector<double> t;
  std::array<std::vector<double>, 3> a;
  synthetic(10, t, a);
  // Remove 1 s of samples from cycle 4 and the second half of cycle 10.
  std::vector<double> t2;
  std::array<std::vector<double>, 3> a2;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if ((t[k] >= 6.5 && t[k] < 7.5) || t[k] >= 19.0) continue;
    t2.push_back(t[k]);
    for (int c = 0; c < 3; ++c) a2[c].push_back(a[c][k]);
  }
  const auto cycles = relative_rotation(t2, a2, 2.0, 0.0);
  ASSERT_EQ(cycles.size(), 8u);
  for (const CycleRotation& c : cycles) EXPECT_TRUE(c.cycle != 4 && c.cycle != 10);
}

TEST(AnalysisRotation, TwoSegmentFitReturnsTheBreakOfABilinearCurve) {
  for (double b : {12.0, 17.4, 5.5}) {
    std::vector<double> x, y;
    for (int k = 1; k <= 60; ++k) {
      x.push_back(k);
      y.push_back(k <= b ? 20.0 - 1.5 * (k - b) : 20.0 - 0.05 * (k - b));
    }
    const BreakFit f = two_segment_fit(x, y);
    ASSERT_TRUE(f.ok);
    EXPECT_NEAR(f.break_x, b, 1e-4) << b;
    EXPECT_NEAR(f.slope1, -1.5, 1e-6);
    EXPECT_NEAR(f.slope2, -0.05, 1e-6);
    EXPECT_NEAR(f.level, 20.0, 1e-6);
    EXPECT_LT(f.sse, 1e-12);
  }
  EXPECT_FALSE(two_segment_fit({1, 2, 3, 4}, {1, 2, 3, 4}).ok);
}

TEST(AnalysisRotation, SensorSummaryFindsTransitionStabilisedAndPercent) {
  std::vector<double> t;
  std::array<std::vector<double>, 3> a;
  synthetic(60, t, a);
  a[1].assign(a[1].size(), 0.0);
  a[2].assign(a[2].size(), 0.0);
  const SensorSummary s = summarise_sensor("1", t, a, 2.0, 0.0);
  ASSERT_EQ(s.cycles.size(), 60u);
  EXPECT_EQ(s.transition_cycle, 13);
  EXPECT_NEAR(s.stabilised_deg, 8.0, 2e-3);  // 2 x 4 deg after the transition
  EXPECT_NEAR(s.end_minimum_deg, 8.0, 2e-3);
  EXPECT_NEAR(s.percent.front(), 40.0, 0.05);  // 8 / 20
  EXPECT_NEAR(s.percent.back(), 100.0, 0.05);
}

TEST(AnalysisRotation, LineFitWithAdjustedR2) {
  const LineFit f = line_fit({0, 1, 2, 3, 4}, {1, 3, 5, 7, 9});
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.slope, 2.0, 1e-12);
  EXPECT_NEAR(f.intercept, 1.0, 1e-12);
  EXPECT_NEAR(f.r2_adjusted, 1.0, 1e-12);
  const LineFit g = line_fit({0, 1, 2, 3}, {0, 1, 0, 1});  // r = 0.4472, r2 = 0.2, adjusted 1 - 0.8 x 3/2 = -0.2
  EXPECT_NEAR(g.r2, 0.2, 1e-12);
  EXPECT_NEAR(g.r2_adjusted, -0.2, 1e-12);
}

TEST(AnalysisNetwork, IsotropicNormalsGiveAUnitSphereAndNoAnisotropy) {
  // Fibonacci points: near-uniform on the sphere.
  std::vector<ContactSample> c;
  const int n = 40000;
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - (k + 0.5) * 2.0 / n, r = std::sqrt(1.0 - z * z), phi = k * kPi * (3.0 - std::sqrt(5.0));
    c.push_back({Vec3(0, 0, 0.05), Vec3(r * std::cos(phi), r * std::sin(phi), z), 2.0});
  }
  const NetworkStats s = network_stats(c, 20000, 0.0, 0.1);
  EXPECT_NEAR(s.mean_fn, 2.0, 1e-12);
  EXPECT_NEAR(s.coordination, 4.0, 1e-12);
  EXPECT_LT(s.anisotropy, 1e-3);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.fabric_eigen[k], 1.0 / 3.0, 1e-4);
  for (int b = 0; b < s.bins.count(); ++b) {
    EXPECT_NEAR(s.directional[b], 1.0, 1e-12);
    // Equal solid angles: each bin holds 2n / bins contacts (+n and -n) within a few points.
    EXPECT_NEAR(static_cast<double>(s.directional_count[b]), 2.0 * n / s.bins.count(), 12.0);
  }
}

TEST(AnalysisNetwork, AlignedNormalsAndDirectionalForce) {
  std::vector<ContactSample> c;
  for (int k = 0; k < 100; ++k) c.push_back({Vec3(0, 0, 0.01 * (k % 10) + 0.005), Vec3(0, 0, 1), 1.0});
  NetworkStats s = network_stats(c, 50, 0.0, 0.1);
  EXPECT_NEAR(s.anisotropy, 7.5, 1e-9);  // F = diag(0, 0, 1): a = 15/2 (F - I/3), sqrt(3/2 a:a) = 7.5
  EXPECT_NEAR(s.fabric(2, 2), 1.0, 1e-12);
  // Vertical contacts carry 3 N, horizontal ones (along x) 1 N: the directional force is 1.5 and 0.5 of f_0 = 2.
  c.clear();
  for (int k = 0; k < 10; ++k)
    c.push_back({Vec3::Zero(), Vec3(0, 0, 1), 3.0}), c.push_back({Vec3::Zero(), Vec3(1, 0, 0), 1.0});
  s = network_stats(c, 10, -1.0, 1.0);
  EXPECT_NEAR(s.directional[s.bins.index(Vec3(0, 0, 1))], 1.5, 1e-12);
  EXPECT_NEAR(s.directional[s.bins.index(Vec3(0, 0, -1))], 1.5, 1e-12);
  EXPECT_NEAR(s.directional[s.bins.index(Vec3(1, 0, 0))], 0.5, 1e-12);
  EXPECT_NEAR(s.directional[s.bins.index(Vec3(-1, 0, 0))], 0.5, 1e-12);
  EXPECT_EQ(s.directional[s.bins.index(Vec3(0, 1, 0.1))], 0.0);  // empty bin
}

TEST(AnalysisNetwork, StrongShareByThirdAndPdf) {
  // Upper third: forces 1, 1, 4 (mean of all = 2); middle: 2, 2, 2; lower: 3, 3, 0.
  std::vector<ContactSample> c;
  auto add = [&](double z, double f) { c.push_back({Vec3(0, 0, z), Vec3(1, 0, 0), f}); };
  for (double f : {1.0, 1.0, 4.0}) add(0.9, f);
  for (double f : {2.0, 2.0, 2.0}) add(0.5, f);
  for (double f : {3.0, 3.0, 0.0}) add(0.1, f);
  const NetworkStats s = network_stats(c, 9, 0.0, 1.0);
  EXPECT_NEAR(s.mean_fn, 2.0, 1e-12);
  EXPECT_NEAR(s.strong_share[0], 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.strong_share[1], 0.0, 1e-12);
  EXPECT_NEAR(s.strong_share[2], 2.0 / 3.0, 1e-12);
  double integral = 0.0;
  for (std::size_t b = 0; b < s.pdf_density.size(); ++b)
    integral += s.pdf_density[b] * (s.pdf_edges[b + 1] - s.pdf_edges[b]);
  EXPECT_NEAR(integral, 1.0, 1e-12);
}

TEST(AnalysisCompaction, VolumetricsOfALogLinearCurve) {
  std::vector<GyrationPoint> p;
  for (int n : {1, 2, 5, 10, 20, 50, 100, 150, 160})
    p.push_back({n, 120.0 - 3.0 * std::log10(n), 82.0 + 5.0 * std::log10(n)});
  const Volumetrics v = volumetrics(p, 8, 100, 160);
  EXPECT_NEAR(v.gmm_ini, 82.0 + 5.0 * std::log10(8.0), 1e-9);  // between rows 5 and 10, linear in log N: exact
  EXPECT_NEAR(v.gmm_des, 92.0, 1e-12);
  EXPECT_NEAR(v.gmm_max, 82.0 + 5.0 * std::log10(160.0), 1e-12);
  EXPECT_NEAR(v.height_des_mm, 114.0, 1e-12);
  EXPECT_NEAR(v.slope_per_decade, 5.0, 1e-9);
  EXPECT_NEAR(v.slope_intercept, 82.0, 1e-9);
  EXPECT_TRUE(std::isnan(volumetrics(p, 8, 100, 200).gmm_max));
}

TEST(AnalysisCompaction, PaverMeasures) {
  std::vector<double> t, w;
  for (int k = 0; k <= 20000; ++k) t.push_back(2.0 * kPi * k / 20000), w.push_back(std::sin(t.back()));
  double net = 1.0;
  EXPECT_NEAR(effective_rotation(t, w, &net), 4.0, 1e-6);
  EXPECT_NEAR(net, 0.0, 1e-9);
  EXPECT_NEAR(compaction_increase_ratio(0.80, 0.51), (0.80 - 0.51) / 0.51 * 100.0, 1e-12);
  const Vec3 m = mean_angular_velocity({Vec3(1, 2, 3), Vec3(3, 2, -1)});
  EXPECT_TRUE(m.isApprox(Vec3(2, 2, 1)));
  EXPECT_NEAR(combined_angular_velocity(m), 3.0, 1e-12);
  // Per particle first (Liu et al. 2022): sqrt(14) and sqrt(14), whose mean is not the mean vector's length 3; two
  // particles turning oppositely have a mean vector of zero but turn all the same.
  EXPECT_NEAR(mean_combined_angular_velocity({Vec3(1, 2, 3), Vec3(3, 2, -1)}), std::sqrt(14.0), 1e-12);
  EXPECT_NEAR(mean_combined_angular_velocity({Vec3(0, 0, 2), Vec3(0, 0, -2)}), 2.0, 1e-12);
  EXPECT_EQ(combined_angular_velocity(mean_angular_velocity({Vec3(0, 0, 2), Vec3(0, 0, -2)})), 0.0);
  EXPECT_EQ(mean_combined_angular_velocity({}), 0.0);
}

TEST(AnalysisSensorFile, ReadsAGoodFileAndGroupsSensors) {
  const std::string p =
      write_temp("good.csv",
                 "# lab file\ntime,sensor,angle_x_deg,angle_y_deg,angle_z_deg,omega_x,omega_y,omega_z,extra\n"
                 "0.0,top,1,2,3,0.1,0.2,0.3,x\n0.0,bottom,4,5,6,0,0,0,y\n0.01,top,1.5,2,3,0,0,0,z\n");
  const SensorFile f = read_sensor_file(p);
  EXPECT_TRUE(f.warnings.empty());
  ASSERT_EQ(f.sensors.size(), 2u);
  EXPECT_EQ(f.sensors.at("top").t.size(), 2u);
  EXPECT_DOUBLE_EQ(f.sensors.at("top").angle[0][1], 1.5);
  EXPECT_DOUBLE_EQ(f.sensors.at("top").omega[2][0], 0.3);
  EXPECT_EQ(f.rows_used, 3u);
}

TEST(AnalysisSensorFile, MissingColumnIsAnInputErrorNamingIt) {
  const std::string p = write_temp("missing.csv", "time,angle_x_deg,angle_z_deg\n0,1,2\n");
  try {
    read_sensor_file(p);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("angle_y_deg"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(p + ":1"), std::string::npos) << e.what();
  }
}

TEST(AnalysisSensorFile, BadRowsAreReportedWithRowAndColumnAndSkipped) {
  const std::string p = write_temp("bad.csv",
                                   "time,angle_x_deg,angle_y_deg,angle_z_deg\n0,0,0,0\n0.01,abc,0,0\n0.02,1,1\n"
                                   "0.02,1,1,1\n0.02,2,2,2\n0.01,3,3,3\n0.03,,0,0\n0.04,4,4,4\n");
  const SensorFile f = read_sensor_file(p);
  EXPECT_EQ(f.rows_read, 8u);
  EXPECT_EQ(f.rows_used, 3u);  // rows 2, 5 and 9 of the file
  ASSERT_EQ(f.warnings.size(), 5u);
  EXPECT_NE(f.warnings[0].find(p + ":3: column 'angle_x_deg': 'abc' is not a number"), std::string::npos)
      << f.warnings[0];
  EXPECT_NE(f.warnings[1].find(p + ":4: 3 cells where the header has 4"), std::string::npos) << f.warnings[1];
  EXPECT_NE(f.warnings[2].find(p + ":6: column 'time': 0.02 repeats"), std::string::npos) << f.warnings[2];
  EXPECT_NE(f.warnings[3].find(p + ":7: column 'time': 0.01 is before"), std::string::npos) << f.warnings[3];
  EXPECT_NE(f.warnings[4].find(p + ":8: column 'angle_x_deg': '' is not a number"), std::string::npos) << f.warnings[4];
}

TEST(AnalysisSensorFile, NothingUsableIsAnInputError) {
  const std::string p = write_temp("none.csv", "time,angle_x_deg,angle_y_deg,angle_z_deg\nx,1,2,3\n");
  EXPECT_THROW(read_sensor_file(p), InputError);
  EXPECT_THROW(read_sensor_file("/nonexistent/lab.csv"), InputError);
}

TEST(AnalysisSensorFile, QuaternionColumnsGiveZyxAngles) {
  // R = Rz(30) Ry(20) Rx(10) as a quaternion.
  const Quat q = Eigen::AngleAxisd(30.0 * kPi / 180, Vec3::UnitZ()) *
                 Eigen::AngleAxisd(20.0 * kPi / 180, Vec3::UnitY()) *
                 Eigen::AngleAxisd(10.0 * kPi / 180, Vec3::UnitX());
  const std::string p = write_temp(
      "quat.csv", fmt::format("time,qw,qx,qy,qz\n0,{:.17g},{:.17g},{:.17g},{:.17g}\n", q.w(), q.x(), q.y(), q.z()));
  const SensorFile f = read_sensor_file(p);
  ASSERT_TRUE(f.from_quaternion);
  const SensorSeries& s = f.sensors.at("1");
  EXPECT_NEAR(s.angle[0][0], 10.0, 1e-9);
  EXPECT_NEAR(s.angle[1][0], 20.0, 1e-9);
  EXPECT_NEAR(s.angle[2][0], 30.0, 1e-9);
}

TEST(AnalysisSensorFile, GapsAreWarned) {
  std::string text = "time,angle_x_deg,angle_y_deg,angle_z_deg\n";
  for (int k = 0; k < 100; ++k) text += fmt::format("{},0,0,0\n", k < 50 ? 0.01 * k : 0.01 * k + 1.0);
  const SensorFile f = read_sensor_file(write_temp("gap.csv", text));
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_NE(f.warnings[0].find("a gap of 1.01 s after time 0.49 s"), std::string::npos) << f.warnings[0];
}

TEST(AnalysisNetwork, ParticleStressOfASphereSqueezedBetweenItsPoles) {
  // Forces F on the poles, pushing inwards: sigma_zz = 2 r F / V (compression positive), the rest 0.
  const double r = 0.01, F = 50.0, V = 4.0 / 3.0 * kPi * r * r * r;
  const Vec3 c(0.3, -0.2, 0.1);
  const ParticleStress s =
      particle_stress(c, r, {{c + Vec3(0, 0, r), Vec3(0, 0, -F)}, {c - Vec3(0, 0, r), Vec3(0, 0, F)}});
  EXPECT_NEAR(s.sigma(2, 2), 2.0 * r * F / V, 1e-9);
  EXPECT_NEAR(s.sigma(0, 0), 0.0, 1e-9);
  EXPECT_NEAR(s.sigma(0, 2), 0.0, 1e-9);
  EXPECT_NEAR(s.mean, 2.0 * r * F / V / 3.0, 1e-9);
  EXPECT_NEAR(s.von_mises, 2.0 * r * F / V, 1e-9);  // uniaxial: q = |sigma_zz|
  EXPECT_NEAR(s.principal[0], 2.0 * r * F / V, 1e-9);
  EXPECT_EQ(s.contacts, 2u);
  // Isotropic: six equal inward forces on the axes give sigma = (2 r F / V) I, no deviator.
  std::vector<ParticleLoad> six;
  for (int a = 0; a < 3; ++a)
    for (double sg : {1.0, -1.0}) {
      const Vec3 e = sg * Vec3::Unit(a);
      six.push_back({c + r * e, -F * e});
    }
  const ParticleStress iso = particle_stress(c, r, six);
  EXPECT_NEAR(iso.mean, 2.0 * r * F / V, 1e-9);
  EXPECT_NEAR(iso.von_mises, 0.0, 1e-6);
}
