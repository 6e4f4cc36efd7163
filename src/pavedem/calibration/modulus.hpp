// Burger's constants from a dynamic-modulus test (docs/calibration.md): the test's file (|E*| and phase angle at
// several temperatures and frequencies), the sigmoidal master curve with its time-temperature shift factors, and
// Burger's model fitted to the data shifted to one temperature. Pure functions of the data; Ceres Solver does the
// nonlinear least squares.
#pragma once

#include <array>
#include <complex>
#include <cstddef>
#include <string>
#include <vector>

namespace pavedem::calibration {

/// One row of a dynamic-modulus test.
struct ModulusPoint {
  double temperature_c = 0.0;
  double frequency_hz = 0.0;
  double modulus_mpa = 0.0;  ///< |E*|
  double phase_deg = 0.0;    ///< phase angle of E*, 0 (elastic) to 90 (viscous)
  std::size_t line = 0;      ///< its line in the file (1-based; 0 when not read from one)
};

/// A test's rows, in file order.
struct ModulusData {
  std::string source;  ///< the file, for messages
  std::vector<ModulusPoint> points;
  std::array<int, 4> columns{1, 2, 3, 4};  ///< where kModulusColumns stand in the file (1-based), for messages
};

/// The columns of a dynamic-modulus file, in any order (other columns are ignored).
inline constexpr std::array<const char*, 4> kModulusColumns = {"temperature_c", "frequency_hz", "modulus_mpa",
                                                               "phase_angle_deg"};

/// Reads a CSV file of the four columns (a header line naming them, then one row per measurement; blank lines and
/// lines starting with '#' are skipped) and checks it with check_fittable. Every problem is reported at once, each
/// with the file, the line and the column (InputError, exit code 2).
ModulusData read_modulus_csv(const std::string& path);
/// The same from the text of such a file; `source` names it in messages.
ModulusData parse_modulus_csv(const std::string& text, const std::string& source);

/// Points at the same temperature (to 0.01 C) form one temperature of the test.
struct TemperatureGroup {
  double temperature_c = 0.0;        ///< the mean of its rows' temperatures
  std::vector<std::size_t> indices;  ///< into ModulusData::points, in file order
};
std::vector<TemperatureGroup> temperature_groups(const ModulusData& data);

/// Degree of the shift polynomial for n temperatures: min(2, n - 1).
int shift_degree(std::size_t temperatures);
/// Rows at least for each temperature (3: a segment with a shape to be shifted against the others), and in all
/// (twice the master curve's 4 + shift_degree parameters: 10 for two temperatures, 12 for three or more).
inline constexpr std::size_t kMinPointsPerTemperature = 3;
std::size_t min_points(std::size_t temperatures);
/// Throws InputError (file, line, column) for non-physical values (|E*| <= 0, phase outside [0, 90], frequency
/// <= 0), one temperature only, fewer than kMinPointsPerTemperature rows at a temperature, or fewer than
/// min_points rows in all.
void check_fittable(const ModulusData& data);

/// Burger's model: a Maxwell spring E1 and dashpot eta1 in series with a Kelvin spring E2 || dashpot eta2. SI units,
/// as the `burgers` law's macro keys (docs/contact-laws.md).
struct BurgersConstants {
  double maxwell_modulus = 0.0;    ///< E1, Pa
  double maxwell_viscosity = 0.0;  ///< eta1, Pa s
  double kelvin_modulus = 0.0;     ///< E2, Pa
  double kelvin_viscosity = 0.0;   ///< eta2, Pa s
};
/// E*(omega) = 1 / (1/E1 + 1/(i omega eta1) + 1/(E2 + i omega eta2)), Pa; omega in rad/s.
std::complex<double> burgers_modulus(const BurgersConstants& b, double omega);
/// The phase angle of a complex modulus, degrees.
double phase_angle_deg(std::complex<double> modulus);

/// The sigmoidal master curve log10|E*| = delta + alpha / (1 + exp(beta + gamma log10 f_r)), |E*| in MPa, f_r the
/// reduced frequency in Hz.
struct Sigmoid {
  double delta = 0.0, alpha = 0.0, beta = 0.0, gamma = 0.0;
  double log10_modulus_mpa(double log10_reduced_frequency_hz) const;
};

/// The shift factors: log10 a_T(t) = a1 (t - reference) + a2 (t - reference)^2, so that a_T(reference) = 1 and the
/// reduced frequency at the reference temperature is f_r = f a_T(t) for a row at temperature t.
struct ShiftPolynomial {
  double reference_c = 0.0;
  double a1 = 0.0;  ///< 1/C
  double a2 = 0.0;  ///< 1/C^2 (0 for two temperatures)
  int degree = 2;
  double log10_shift(double t_c) const {
    return a1 * (t_c - reference_c) + a2 * (t_c - reference_c) * (t_c - reference_c);
  }
};

struct FitOptions {
  int max_iterations = 200;          ///< per start of each fit (Ceres' Levenberg-Marquardt iterations)
  bool master_shifts = false;        ///< hold the master curve's shift factors in Burger's fit (else fitted with it)
  double modulus_tolerance = 0.10;   ///< a point departs when Burger's |E*| is off by more than this fraction...
  double phase_tolerance_deg = 5.0;  ///< ...or its phase angle by more than this
};

/// A parameter with its standard error and 95 % interval (Student's t with the fit's degrees of freedom).
struct Estimate {
  double value = 0.0;
  double standard_error = 0.0;  ///< NaN when the data do not determine it
  double lo95 = 0.0, hi95 = 0.0;
};

struct MasterCurveFit {
  Sigmoid sigmoid;                            ///< at the calibration temperature
  ShiftPolynomial shift;                      ///< referred to the calibration temperature
  std::array<Estimate, 4> sigmoid_estimates;  ///< delta, alpha, beta, gamma
  std::array<Estimate, 2> shift_estimates;    ///< a1, a2 (a2 = 0 without error for one free coefficient)
  bool determined = false;                    ///< the standard errors exist (J^T J regular)
  bool lower_asymptote_at_bound = false;      ///< delta at its bound, 2 decades below the smallest |E*|
  bool upper_asymptote_at_bound = false;      ///< alpha at its bound
  double rms_log10 = 0.0;                     ///< rms residual of log10|E*|
  std::vector<double> residuals_log10;        ///< fitted - measured, per point in file order
  int starts = 0, converged_starts = 0, iterations = 0;
};

/// One point of Burger's fit, at its reduced frequency at the calibration temperature.
struct BurgersPoint {
  ModulusPoint point;
  std::size_t index = 0;              ///< of the point in ModulusData::points
  double log10_shift = 0.0;           ///< log10 a_T of its temperature
  double reduced_frequency_hz = 0.0;  ///< f a_T
  double fitted_modulus_mpa = 0.0;
  double fitted_phase_deg = 0.0;
  double modulus_error = 0.0;    ///< fitted / measured - 1
  double phase_error_deg = 0.0;  ///< fitted - measured
  bool departs = false;          ///< beyond FitOptions' tolerances
};

/// A band of reduced frequency over which Burger's model does not follow the data: consecutive points (in reduced
/// frequency) that all depart.
struct DepartureBand {
  double from_hz = 0.0, to_hz = 0.0;  ///< reduced frequencies of its first and last point
  std::size_t points = 0;
  double max_modulus_error = 0.0;    ///< largest |fitted / measured - 1| in it
  double max_phase_error_deg = 0.0;  ///< largest |fitted - measured| in it
};

struct BurgersFit {
  BurgersConstants constants;
  /// maxwell_modulus, maxwell_viscosity, kelvin_modulus, kelvin_viscosity (Pa, Pa s). Fitted as logarithms: the
  /// standard error is value x that of the logarithm, the interval exp(ln value +- t se_ln) (not symmetric).
  std::array<Estimate, 4> estimates;
  std::array<double, 4> log_standard_errors{};          ///< of ln(constant)
  std::array<std::array<double, 4>, 4> correlations{};  ///< of the logarithms
  ShiftPolynomial shift;                                ///< the shift factors the data were shifted by
  std::array<Estimate, 2> shift_estimates;              ///< a1, a2 (held: standard error 0)
  bool shifts_fitted = true;                            ///< false: the master curve's (FitOptions::master_shifts)
  double weight_modulus = 1.0;                          ///< residual weights: 1 / rms of ln|E*| ...
  double weight_phase = 1.0;                            ///< ... and of the phase angle in radians (the first pass's)
  double s2 = 0.0;                                      ///< residual variance of the weighted residuals
  int dof = 0;                                          ///< 2 x points - free parameters
  double t95 = 0.0;                                     ///< Student's t quantile of the intervals
  double rms_modulus_error = 0.0;                       ///< rms of ln(fitted / measured)
  double rms_phase_deg = 0.0;                           ///< rms of fitted - measured phase
  std::vector<BurgersPoint> points;                     ///< sorted by reduced frequency
  std::vector<DepartureBand> departures;
  double modulus_tolerance = 0.0, phase_tolerance_deg = 0.0;
  int starts = 0, converged_starts = 0, iterations = 0;
};

struct ModulusCalibration {
  double temperature_c = 0.0;
  std::vector<TemperatureGroup> temperatures;
  MasterCurveFit master;
  BurgersFit burgers;
  std::vector<std::string> warnings;  ///< extrapolated shifts, non-monotone shifts, poorly determined constants
};

/// The sigmoid and the shift polynomial fitted together to log10|E*| (the master curve at `temperature_c`).
/// Throws FitError when no start converges.
MasterCurveFit fit_master_curve(const ModulusData& data, double temperature_c, const FitOptions& options = {});
/// Burger's constants fitted to the data shifted to `temperature_c`, ln|E*| and phase (rad) together, with the
/// shift polynomial (starting from the master curve's, or held at it). Throws FitError when no start converges or
/// the data do not determine the constants.
BurgersFit fit_burgers(const ModulusData& data, double temperature_c, const MasterCurveFit& master,
                       const FitOptions& options = {});
/// Both, with the warnings.
ModulusCalibration calibrate_modulus(const ModulusData& data, double temperature_c, const FitOptions& options = {});

}  // namespace pavedem::calibration
