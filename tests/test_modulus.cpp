// `pavedem calibrate modulus` (calibration/modulus.*, docs/calibration.md): Burger's complex modulus against its
// limits and a point worked by hand; the master curve recovered from data made from a sigmoid; Burger's constants
// recovered from data made from known constants, with noise (the 95 % intervals' coverage over seeds) and without
// (Chen, Huang and Shu's five mixes); where Burger's model cannot follow a mix-like master curve; a fit that does not
// converge; the Student-t quantiles of the intervals; the bad-input files of tests/data/modulus/.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pavedem/calibration/fit.hpp"
#include "pavedem/calibration/modulus.hpp"
#include "pavedem/core/rng.hpp"
#include "pavedem/core/types.hpp"
#include "util.hpp"

namespace {

namespace fs = std::filesystem;
using namespace pavedem::calibration;

constexpr double kPi = 3.14159265358979323846;

/// Chen, Huang and Shu's Table 1 (docs/contact-laws.md), MPa and MPa s, in Pa and Pa s.
struct Mix {
  const char* name;
  BurgersConstants b;
};
const std::vector<Mix> kChenHuangShu = {
    {"upper limit", {23.086e6, 1466.088e6, 26.129e6, 5.705e6}},
    {"mid value", {21.025e6, 1170.580e6, 22.261e6, 4.622e6}},
    {"low limit", {18.650e6, 810.537e6, 15.789e6, 2.235e6}},
    {"Superpave", {19.960e6, 1030.856e6, 19.255e6, 3.717e6}},
    {"SMA", {15.996e6, 652.714e6, 10.891e6, 1.898e6}},
};

/// The test plan of the synthetic data: temperatures, frequencies and the true shift factors (referred to 20 C).
struct Plan {
  std::vector<double> temperatures = {5.0, 20.0, 30.0};
  std::vector<double> frequencies = {0.01, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 25.0};
  ShiftPolynomial shift{20.0, -0.13, 0.0008, 2};
};

/// Data made from Burger's constants through the plan's shift factors, with multiplicative Gaussian noise of
/// `modulus_noise` on |E*| and additive Gaussian noise of `phase_noise_deg` on the phase (clipped to [0, 90]).
ModulusData burgers_data(const BurgersConstants& b, const Plan& plan, double modulus_noise, double phase_noise_deg,
                         std::uint64_t seed) {
  pavedem::Rng rng(seed);
  ModulusData d;
  d.source = "synthetic";
  std::size_t line = 1;
  for (double t : plan.temperatures)
    for (double f : plan.frequencies) {
      const std::complex<double> e = burgers_modulus(b, 2.0 * kPi * f * std::pow(10.0, plan.shift.log10_shift(t)));
      const double modulus = std::abs(e) * 1e-6 * std::exp(modulus_noise * rng.normal());
      const double phase = std::clamp(phase_angle_deg(e) + phase_noise_deg * rng.normal(), 0.0, 90.0);
      d.points.push_back(ModulusPoint{t, f, modulus, phase, ++line});
    }
  return d;
}

// ---- Burger's complex modulus ----------------------------------------------------------------------------------

TEST(Modulus, BurgersModulusAtItsLimits) {
  const BurgersConstants b{20e6, 1000e6, 20e6, 4e6};
  // omega -> 0: the Maxwell dashpot flows, E* ~ i omega eta1: |E*| -> omega eta1 -> 0, phase -> 90 degrees, which it
  // misses by omega eta1 (1/E1 + 1/E2) radians (the compliance's real part over its imaginary part).
  for (double w : {1e-6, 1e-8}) {
    const std::complex<double> e = burgers_modulus(b, w);
    EXPECT_NEAR(std::abs(e) / (w * b.maxwell_viscosity), 1.0, 1e-6) << w;
    const double miss = w * b.maxwell_viscosity * (1.0 / b.maxwell_modulus + 1.0 / b.kelvin_modulus);
    EXPECT_NEAR((90.0 - phase_angle_deg(e)) * kPi / 180.0, miss, 1e-6 * miss) << w;
  }
  // omega -> infinity: both dashpots rigid, only the Maxwell spring: |E*| -> E1, phase -> 0, which it exceeds by
  // E1 (1/eta1 + 1/eta2) / omega radians.
  for (double w : {1e8, 1e10}) {
    const std::complex<double> e = burgers_modulus(b, w);
    EXPECT_NEAR(std::abs(e) / b.maxwell_modulus, 1.0, 1e-6) << w;
    const double over = b.maxwell_modulus * (1.0 / b.maxwell_viscosity + 1.0 / b.kelvin_viscosity) / w;
    EXPECT_NEAR(phase_angle_deg(e) * kPi / 180.0, over, 1e-6 * over) << w;
  }
}

TEST(Modulus, BurgersModulusAtAPointWorkedByHand) {
  // E1 = 2, eta1 = 1, E2 = 1, eta2 = 1, omega = 1: J* = 1/2 + 1/i + 1/(1 + i) = 1/2 - i + (1 - i)/2 = 1 - 1.5 i, so
  // E* = (1 + 1.5 i) / 3.25: |E*| = 1 / sqrt(3.25), phase = atan(1.5) = 56.3099 degrees.
  const std::complex<double> e = burgers_modulus(BurgersConstants{2.0, 1.0, 1.0, 1.0}, 1.0);
  EXPECT_NEAR(e.real(), 1.0 / 3.25, 1e-15);
  EXPECT_NEAR(e.imag(), 1.5 / 3.25, 1e-15);
  EXPECT_NEAR(std::abs(e), 1.0 / std::sqrt(3.25), 1e-15);
  EXPECT_NEAR(phase_angle_deg(e), std::atan(1.5) * 180.0 / kPi, 1e-12);
  EXPECT_NEAR(phase_angle_deg(e), 56.309932474020215, 1e-12);
}

// ---- the statistics --------------------------------------------------------------------------------------------

TEST(Modulus, StudentTQuantilesMatchTheTables) {
  // Two-sided 95 % points of Student's t (any statistics table; 1 and 2 degrees of freedom in closed form:
  // tan(pi (p - 1/2)) and (2p - 1) sqrt(2 / (1 - (2p - 1)^2)) at p = 0.975).
  EXPECT_NEAR(student_t_quantile(0.975, 1), std::tan(kPi * 0.475), 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 0.95 * std::sqrt(2.0 / (1.0 - 0.95 * 0.95)), 1e-9);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228138852, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 54), 2.004879288, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), 1.959963985, 1e-6);  // the normal's
  EXPECT_NEAR(student_t_quantile(0.025, 10), -2.228138852, 1e-8);
}

TEST(Modulus, CovarianceOfAStraightLineIsTheTextbooks) {
  // y = a + b x at x = 0, 1, 2, 3 with residuals r: s^2 = r.r / 2, var(b) = s^2 / Sxx with Sxx = 5, var(a) = s^2
  // (1/n + xbar^2 / Sxx) = s^2 (1/4 + 2.25/5).
  Eigen::MatrixXd j(4, 2);
  j << 1, 0, 1, 1, 1, 2, 1, 3;
  Eigen::VectorXd r(4);
  r << 0.1, -0.2, 0.15, -0.05;
  const Covariance c = covariance(j, r);
  ASSERT_TRUE(c.determined);
  const double s2 = r.squaredNorm() / 2.0;
  EXPECT_EQ(c.dof, 2);
  EXPECT_NEAR(c.s2, s2, 1e-15);
  EXPECT_NEAR(c.cov(1, 1), s2 / 5.0, 1e-14);
  EXPECT_NEAR(c.cov(0, 0), s2 * (0.25 + 2.25 / 5.0), 1e-14);
  // A second column that repeats the first: not determined.
  Eigen::MatrixXd k(4, 2);
  k << 1, 1, 1, 1, 1, 1, 1, 1;
  EXPECT_FALSE(covariance(k, r).determined);
}

// ---- the master curve ------------------------------------------------------------------------------------------

/// A mix-like master curve at 20 C (|E*| from 10^1.5 to 10^4.5 MPa) and quadratic shift factors, at four temperatures.
const Sigmoid kMixSigmoid{1.5, 3.0, -0.8, -0.55};
const Plan kMixPlan{{0.0, 10.0, 20.0, 35.0}, {0.1, 0.5, 1.0, 5.0, 10.0, 25.0}, {20.0, -0.14, 0.0009, 2}};

/// Data on the sigmoid `s` through the plan's shift factors, without noise: the phase 30 deg, or (`kramers_kronig`)
/// that of the approximate Kramers-Kronig relation, phase = 90 d log10|E*| / d log10 f.
ModulusData sigmoid_data(const Sigmoid& s, const Plan& plan, const std::string& source, bool kramers_kronig) {
  ModulusData d;
  d.source = source;
  for (double t : plan.temperatures)
    for (double f : plan.frequencies) {
      const double x = std::log10(f) + plan.shift.log10_shift(t), z = std::exp(s.beta + s.gamma * x);
      const double phase = kramers_kronig ? 90.0 * (-s.alpha * s.gamma * z / ((1.0 + z) * (1.0 + z))) : 30.0;
      d.points.push_back({t, f, std::pow(10.0, s.log10_modulus_mpa(x)), phase, 0});
    }
  return d;
}

TEST(Modulus, MasterCurveRecoveredFromDataMadeFromASigmoid) {
  // A mix-like master curve at 20 C (|E*| from 10^1.5 to 10^4.5 MPa) and quadratic shift factors, at four
  // temperatures: the fit must return the sigmoid and the shift polynomial (data without noise: to 1e-6).
  const Sigmoid truth = kMixSigmoid;
  const Plan plan = kMixPlan;
  const ModulusData d = sigmoid_data(truth, plan, "sigmoid", false);
  const MasterCurveFit m = fit_master_curve(d, 20.0);
  EXPECT_NEAR(m.sigmoid.delta, truth.delta, 1e-6);
  EXPECT_NEAR(m.sigmoid.alpha, truth.alpha, 1e-6);
  EXPECT_NEAR(m.sigmoid.beta, truth.beta, 1e-6);
  EXPECT_NEAR(m.sigmoid.gamma, truth.gamma, 1e-6);
  EXPECT_NEAR(m.shift.a1, plan.shift.a1, 1e-7);
  EXPECT_NEAR(m.shift.a2, plan.shift.a2, 1e-8);
  EXPECT_LT(m.rms_log10, 1e-8);
  // Referred to another temperature, the same curve: the shifts move by log10 a_T(25) and beta by gamma times it.
  const MasterCurveFit m25 = fit_master_curve(d, 25.0);
  const double s25 = plan.shift.log10_shift(25.0);
  EXPECT_NEAR(m25.shift.log10_shift(0.0), plan.shift.log10_shift(0.0) - s25, 1e-6);
  EXPECT_NEAR(m25.sigmoid.beta, truth.beta + truth.gamma * s25, 1e-6);
}

// ---- Burger's constants recovered --------------------------------------------------------------------------------

TEST(Modulus, ChenHuangShuMixesRecoveredFromDataMadeFromThem) {
  // Each of the five mixes' constants, taken to hold at 20 C, make data at 5, 20 and 30 C and ten frequencies
  // (0.01-25 Hz, their test plan) through quadratic shift factors; without noise the fit must return the
  // constants and the shift factors exactly (1e-6 relative): the multi-start reaches the global optimum.
  const Plan plan;
  for (const Mix& mix : kChenHuangShu) {
    const ModulusData d = burgers_data(mix.b, plan, 0.0, 0.0, 1);
    const ModulusCalibration c = calibrate_modulus(d, 20.0);
    const BurgersConstants& f = c.burgers.constants;
    EXPECT_NEAR(f.maxwell_modulus / mix.b.maxwell_modulus, 1.0, 1e-6) << mix.name;
    EXPECT_NEAR(f.maxwell_viscosity / mix.b.maxwell_viscosity, 1.0, 1e-6) << mix.name;
    EXPECT_NEAR(f.kelvin_modulus / mix.b.kelvin_modulus, 1.0, 1e-6) << mix.name;
    EXPECT_NEAR(f.kelvin_viscosity / mix.b.kelvin_viscosity, 1.0, 1e-6) << mix.name;
    EXPECT_NEAR(c.burgers.shift.a1, plan.shift.a1, 1e-7) << mix.name;
    EXPECT_NEAR(c.burgers.shift.a2, plan.shift.a2, 1e-8) << mix.name;
    EXPECT_LT(c.burgers.rms_modulus_error, 1e-7) << mix.name;
    EXPECT_LT(c.burgers.rms_phase_deg, 1e-5) << mix.name;
    EXPECT_TRUE(c.burgers.departures.empty()) << mix.name;
  }
}

TEST(Modulus, NoisyDataRecoveredWithinTheIntervals) {
  // Known constants (not a paper's) at four temperatures through known shift factors, with 2.5 % multiplicative
  // noise on |E*| and 1 degree on the phase, for seeds 1-20. The 95 % intervals are linearised (from the Jacobian),
  // so their coverage is about, not exactly, 95 %: each constant must lie within its interval for at least 16 of the
  // 20 seeds (a binomial with p = 0.95 falls below that 1.6 % of the time; intervals half as wide as they should be
  // would cover about 68 %, 13-14 of 20), never more than 4 standard errors off, and each standard error must stay
  // below 10 % (intervals that cannot fail would be wide).
  const BurgersConstants truth{30e6, 500e6, 12e6, 8e6};
  const Plan plan{{5.0, 15.0, 25.0, 35.0}, Plan{}.frequencies, {20.0, -0.12, 0.0006, 2}};
  const double t[4] = {truth.maxwell_modulus, truth.maxwell_viscosity, truth.kelvin_modulus, truth.kelvin_viscosity};
  int inside[4] = {0, 0, 0, 0};
  constexpr int kSeeds = 20;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const ModulusData d = burgers_data(truth, plan, 0.025, 1.0, static_cast<std::uint64_t>(seed));
    const BurgersFit b = calibrate_modulus(d, 20.0).burgers;
    EXPECT_EQ(b.dof, 80 - 6);
    for (int k = 0; k < 4; ++k) {
      const Estimate& e = b.estimates[k];
      inside[k] += e.lo95 <= t[k] && t[k] <= e.hi95;
      EXPECT_LT(std::fabs(std::log(e.value / t[k])), 4.0 * b.log_standard_errors[k]) << "seed " << seed << " k " << k;
      EXPECT_LT(b.log_standard_errors[k], 0.10) << "seed " << seed << " k " << k;
      // The interval is exp(ln value +- t se): its ends over the value are reciprocal.
      EXPECT_NEAR(e.hi95 / e.value, e.value / e.lo95, 1e-9 * e.hi95 / e.value);
    }
    EXPECT_TRUE(b.departures.empty()) << "seed " << seed;
    EXPECT_NEAR(b.rms_modulus_error, 0.025, 0.01) << "seed " << seed;
    EXPECT_NEAR(b.rms_phase_deg, 1.0, 0.4) << "seed " << seed;
  }
  for (int k = 0; k < 4; ++k) EXPECT_GE(inside[k], 16) << "constant " << k << ": " << inside[k] << " of " << kSeeds;
}

TEST(Modulus, MasterShiftsHeldCarryTheSigmoidsBiasIntoBurgersConstants) {
  // With the shift factors held at the master curve's (--master-shifts), Burger's constants inherit the sigmoid's
  // error on data that a sigmoid does not describe (Burger's own, at the example's plan and noise, seeds 1-5): the
  // maxwell viscosity is then more than 5 standard errors off, while the fit with the shifts free recovers it within
  // 2 (the reason for the default).
  const Mix& mid = kChenHuangShu[1];
  auto z = [&](const BurgersFit& b) {
    return std::fabs(std::log(b.constants.maxwell_viscosity / mid.b.maxwell_viscosity)) / b.log_standard_errors[1];
  };
  FitOptions held;
  held.master_shifts = true;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const ModulusData d = burgers_data(mid.b, Plan{}, 0.025, 1.0, seed);
    const BurgersFit h = calibrate_modulus(d, 20.0, held).burgers;
    const BurgersFit f = calibrate_modulus(d, 20.0).burgers;
    EXPECT_FALSE(h.shifts_fitted);
    EXPECT_EQ(h.dof, 60 - 4);
    EXPECT_GT(z(h), 5.0) << "seed " << seed;
    EXPECT_LT(z(f), 2.0) << "seed " << seed;
  }
}

TEST(Modulus, AnotherTemperatureScalesTheViscositiesByItsShiftFactor) {
  // Time-temperature superposition: E*(omega a_T) at the reference is E*(omega) at T, and Burger's E* depends on
  // omega only through omega eta1 and omega eta2. Referred to 30 C instead of 20 C, the moduli stay and both
  // viscosities are multiplied by a_T(30 C) of the 20 C reference (the same fit, to 1e-6).
  const ModulusData d = burgers_data(kChenHuangShu[3].b, Plan{}, 0.025, 1.0, 3);
  const ModulusCalibration c20 = calibrate_modulus(d, 20.0), c30 = calibrate_modulus(d, 30.0);
  const double a = std::pow(10.0, c20.burgers.shift.log10_shift(30.0));
  EXPECT_NEAR(c30.burgers.constants.maxwell_modulus / c20.burgers.constants.maxwell_modulus, 1.0, 1e-6);
  EXPECT_NEAR(c30.burgers.constants.kelvin_modulus / c20.burgers.constants.kelvin_modulus, 1.0, 1e-6);
  EXPECT_NEAR(c30.burgers.constants.maxwell_viscosity / c20.burgers.constants.maxwell_viscosity / a, 1.0, 1e-6);
  EXPECT_NEAR(c30.burgers.constants.kelvin_viscosity / c20.burgers.constants.kelvin_viscosity / a, 1.0, 1e-6);
  EXPECT_NEAR(c30.burgers.shift.log10_shift(20.0), -c20.burgers.shift.log10_shift(30.0), 1e-6);
  EXPECT_NEAR(c30.burgers.rms_modulus_error, c20.burgers.rms_modulus_error, 1e-9);
  // Within the tested temperatures no warning of extrapolation; beyond them, one.
  auto extrapolated = [](const ModulusCalibration& c) {
    for (const std::string& w : c.warnings)
      if (w.find("outside the tested temperatures") != std::string::npos) return true;
    return false;
  };
  EXPECT_FALSE(extrapolated(c30));
  EXPECT_TRUE(extrapolated(calibrate_modulus(d, 40.0)));
}

// ---- where Burger's model cannot follow ------------------------------------------------------------------------

TEST(Modulus, DepartureBandsWhereBurgersCannotFollowAMix) {
  // A mix-like master curve (|E*| over three decades) with the phase angle of the approximate Kramers-Kronig
  // relation, phase = 90 d log10|E*| / d log10 f: Burger's model, one relaxation time per element, cannot follow it,
  // and the bands must be exactly the runs of consecutive points (in reduced frequency) beyond the tolerances.
  const ModulusData d = sigmoid_data(kMixSigmoid, kMixPlan, "mix", true);
  const BurgersFit b = calibrate_modulus(d, 20.0).burgers;
  ASSERT_FALSE(b.departures.empty());
  std::size_t in_bands = 0;
  for (const DepartureBand& band : b.departures) in_bands += band.points;
  std::size_t departing = 0;
  for (const BurgersPoint& p : b.points) {
    const bool beyond = std::fabs(p.fitted_modulus_mpa / p.point.modulus_mpa - 1.0) > 0.10 ||
                        std::fabs(p.fitted_phase_deg - p.point.phase_deg) > 5.0;
    EXPECT_EQ(p.departs, beyond);
    departing += beyond;
    // A departing point lies in exactly one band; a point that follows lies in none.
    int bands_holding = 0;
    for (const DepartureBand& band : b.departures)
      bands_holding += band.from_hz <= p.reduced_frequency_hz && p.reduced_frequency_hz <= band.to_hz;
    EXPECT_EQ(bands_holding, beyond ? 1 : 0) << p.reduced_frequency_hz;
  }
  EXPECT_EQ(in_bands, departing);
  for (std::size_t i = 1; i < b.points.size(); ++i)
    EXPECT_LE(b.points[i - 1].reduced_frequency_hz, b.points[i].reduced_frequency_hz);
}

// ---- failures ------------------------------------------------------------------------------------------------------

TEST(Modulus, AFitThatDoesNotConvergeIsAFitError) {
  const ModulusData d = burgers_data(kChenHuangShu[1].b, Plan{}, 0.025, 1.0, 1);
  FitOptions one;
  one.max_iterations = 1;
  try {
    calibrate_modulus(d, 20.0, one);
    ADD_FAILURE() << "a fit of one iteration converged";
  } catch (const FitError& e) {
    EXPECT_NE(std::string(e.what()).find("did not converge"), std::string::npos) << e.what();
  }
}

TEST(Modulus, MinimumPointsAreTwiceTheMasterCurvesParameters) {
  EXPECT_EQ(shift_degree(2), 1);
  EXPECT_EQ(shift_degree(3), 2);
  EXPECT_EQ(shift_degree(7), 2);
  EXPECT_EQ(min_points(2), 10u);
  EXPECT_EQ(min_points(3), 12u);
  EXPECT_EQ(min_points(5), 12u);
}

const fs::path kBadFiles = fs::path(PAVEDEM_SOURCE_DIR) / "tests" / "data" / "modulus";

TEST(Modulus, BadFilesAreRefusedWithTheirStatedErrors) {
  // Each file of tests/data/modulus/ states at its top, in lines "# expect: LINE: MESSAGE", the errors it must give
  // ("..." for any text), as the scene corpus of tests/data/bad_inputs/ does.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(kBadFiles)) {
    if (entry.path().extension() != ".csv") continue;
    ++files;
    const std::string path = entry.path().string();
    std::vector<std::string> expected;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line) && line.rfind("# expect: ", 0) == 0;)
      expected.push_back(line.substr(10));
    EXPECT_FALSE(expected.empty()) << path << " states no expected error";
    try {
      read_modulus_csv(path);
      ADD_FAILURE() << path << ": read, but an InputError was expected";
    } catch (const pavedem::InputError& e) {
      for (const std::string& x : expected)
        EXPECT_TRUE(pavedem::test::reports(e.what(), path + ":", x)) << "expected\n  " << path << ":" << x << "\nin\n"
                                                                     << e.what();
    }
  }
  EXPECT_GE(files, 9);
  // A file that is not there.
  EXPECT_THROW(read_modulus_csv((kBadFiles / "no_such_file.csv").string()), pavedem::InputError);
}

TEST(Modulus, TheExampleFileIsReadWithItsCommentsAndColumns) {
  const ModulusData d =
      read_modulus_csv((fs::path(PAVEDEM_SOURCE_DIR) / "examples" / "modulus" / "chen_huang_shu_mid.csv").string());
  EXPECT_EQ(d.points.size(), 30u);
  const auto groups = temperature_groups(d);
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_DOUBLE_EQ(groups[0].temperature_c, 5.0);
  EXPECT_DOUBLE_EQ(groups[2].temperature_c, 30.0);
  EXPECT_EQ(groups[1].indices.size(), 10u);
}

}  // namespace
