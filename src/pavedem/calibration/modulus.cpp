#include "pavedem/calibration/modulus.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>

#include "pavedem/calibration/fit.hpp"
#include "pavedem/calibration/cells.hpp"
#include "pavedem/core/types.hpp"

namespace pavedem::calibration {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLn10 = 2.30258509299404568402;
constexpr double kDegree = kPi / 180.0;
/// What is wrong with value `v` of column k of kModulusColumns, or "" when it is physical.
std::string value_problem(int k, double v) {
  switch (k) {
    case 1:
      return v > 0.0 ? "" : fmt::format("{:g} Hz: a frequency must be > 0", v);
    case 2:
      return v > 0.0 ? "" : fmt::format("{:g} MPa: a dynamic modulus |E*| must be > 0", v);
    case 3:
      return v >= 0.0 && v <= 90.0 ? "" : fmt::format("{:g} degrees: a phase angle must lie in [0, 90]", v);
    default:
      return "";
  }
}

std::string column_name(const ModulusData& d, int k) {
  return fmt::format("column '{}' (column {})", kModulusColumns[k], d.columns[k]);
}

// ---- the fits --------------------------------------------------------------------------------------------------

/// The shift polynomial's variable u = (t - tm) / 10 C, centred on the test's temperatures so that its two
/// coefficients are of like size and little correlated whatever the calibration temperature; log10 of the shift
/// relative to the calibration temperature T is p(u) - p(u_T), p(u) = c1 u + c2 u^2.
struct Basis {
  double tm = 0.0;  // mean of the test's temperatures, C
  double T = 0.0;   // calibration temperature, C
  double u(double t) const { return (t - tm) / 10.0; }
  double uT() const { return u(T); }
  /// The basis of a test at these temperatures, referred to `temperature`.
  static Basis of(const std::vector<TemperatureGroup>& groups, double temperature) {
    Basis b;
    for (const TemperatureGroup& g : groups) b.tm += g.temperature_c / static_cast<double>(groups.size());
    b.T = temperature;
    return b;
  }
  /// The polynomial in t - T of p(u) - p(u_T): a1 = c1 / 10 + c2 (T - tm) / 50, a2 = c2 / 100.
  ShiftPolynomial polynomial(double c1, double c2, int degree) const {
    return ShiftPolynomial{T, c1 / 10.0 + c2 * (T - tm) / 50.0, c2 / 100.0, degree};
  }
  /// d(a1, a2) / d(c1, c2).
  Eigen::Matrix2d polynomial_jacobian() const {
    Eigen::Matrix2d g;
    g << 0.1, (T - tm) / 50.0, 0.0, 0.01;
    return g;
  }
};

/// log10|E*| of the sigmoid at the test's mean temperature tm: parameters s = {delta, ln alpha, beta, gamma},
/// shift c = {c1, c2}.
struct SigmoidResidual {
  double log10_f, u, log10_modulus;
  template <class T>
  bool operator()(const T* s, const T* c, T* r) const {
    const T x = T(log10_f) + c[0] * u + c[1] * (u * u);
    const T z = s[2] + s[3] * x;
    // 1 / (1 + e^z), written so that neither it nor its derivative overflows for large |z|.
    const T w = z > T(0.0) ? exp(-z) / (T(1.0) + exp(-z)) : T(1.0) / (T(1.0) + exp(z));
    r[0] = s[0] + exp(s[1]) * w - T(log10_modulus);
    return true;
  }
};

/// ln|E*| and phase (rad) of Burger's model against one point, each weighted: q = ln of E1, eta1, E2, eta2 (MPa,
/// MPa s), c = {c1, c2}. The compliance J* = 1/E1 + 1/(i w eta1) + 1/(E2 + i w eta2) = J' - i J'' gives
/// ln|E*| = -ln|J*| and phase = atan2(J'', J').
struct BurgersResidual {
  double ln_omega, du, du2;  // ln(2 pi f); u - u_T and u^2 - u_T^2 of the point's temperature
  double ln_modulus, phase_rad, w_modulus, w_phase;
  template <class T>
  bool operator()(const T* q, const T* c, T* r) const {
    const T omega = exp(T(ln_omega) + (c[0] * du + c[1] * du2) * kLn10);
    const T e1 = exp(q[0]), eta1 = exp(q[1]), e2 = exp(q[2]), eta2 = exp(q[3]);
    const T wn2 = omega * eta2;
    const T den = e2 * e2 + wn2 * wn2;
    const T jr = T(1.0) / e1 + e2 / den;
    const T ji = T(1.0) / (omega * eta1) + wn2 / den;
    r[0] = T(w_modulus) * (T(-0.5) * log(jr * jr + ji * ji) - T(ln_modulus));
    r[1] = T(w_phase) * (atan2(ji, jr) - T(phase_rad));
    return true;
  }
};

enum class ShiftMode { free, linear, held };
constexpr double kShiftBound = 10.0;
constexpr double kAsymptoteReach =
    2.0;  // decades: how far beyond the data the sigmoid's asymptotes may lie  // on c1, c2: decades per 10 C and per
          // (10 C)^2  // c1 and c2 fitted; c2 held at 0; both held

using Costs = std::vector<std::unique_ptr<ceres::CostFunction>>;

struct Optimum {
  std::array<double, 4> a{};
  std::array<double, 2> c{};
  double cost = std::numeric_limits<double>::infinity();
  int starts = 0, converged = 0, iterations = 0;
  std::string last_failure;  // Ceres' message for the last start that did not converge
};

struct Start {
  std::array<double, 4> a;
  std::array<double, 2> c;
};

/// Bounds on the four parameters of `a` (none by default).
struct Bounds {
  std::array<double, 4> lo{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  std::array<double, 4> hi{HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL};
};

/// Levenberg-Marquardt from each start; the converged optimum of least cost.
Optimum solve(const Costs& costs, ShiftMode mode, const std::vector<Start>& starts, int max_iterations,
              const Bounds& bounds = {}) {
  // Ceres reports through glog: steps that leave the model's domain (non-finite residuals, which the trust region
  // then shortens) and starts that fail are logged, which is not the user's business: a start that fails is
  // counted, and a fit none of whose starts converges says so with Ceres' message (FitError).
  FLAGS_minloglevel = std::max(FLAGS_minloglevel, 3);
  Optimum best;
  for (const Start& s : starts) {
    std::array<double, 4> a = s.a;
    std::array<double, 2> c = s.c;
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (const auto& f : costs) problem.AddResidualBlock(f.get(), nullptr, a.data(), c.data());
    if (mode == ShiftMode::held)
      problem.SetParameterBlockConstant(c.data());
    else if (mode == ShiftMode::linear)
      problem.SetManifold(c.data(), new ceres::SubsetManifold(2, {1}));
    for (int k = 0; k < 4; ++k) {
      if (std::isfinite(bounds.lo[k])) problem.SetParameterLowerBound(a.data(), k, bounds.lo[k]);
      if (std::isfinite(bounds.hi[k])) problem.SetParameterUpperBound(a.data(), k, bounds.hi[k]);
    }
    if (mode != ShiftMode::held)
      for (int k = 0; k < 2; ++k) {
        // Ten decades of frequency per 10 C (and its square) bound the shift polynomial far beyond any material,
        // so that a segment that the data leave free (a plateau) cannot carry the shifts to overflow.
        problem.SetParameterLowerBound(c.data(), k, -kShiftBound);
        problem.SetParameterUpperBound(c.data(), k, kShiftBound);
      }
    ceres::Solver::Options so;
    so.minimizer_type = ceres::TRUST_REGION;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = max_iterations;
    so.function_tolerance = 1e-12;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-12;
    so.logging_type = ceres::SILENT;
    so.num_threads = 1;
    ceres::Solver::Summary sum;
    ceres::Solve(so, &problem, &sum);
    ++best.starts;
    best.iterations += static_cast<int>(sum.iterations.size());
    const bool finite = std::isfinite(sum.final_cost) &&
                        std::all_of(a.begin(), a.end(), [](double x) { return std::isfinite(x); }) &&
                        std::isfinite(c[0]) && std::isfinite(c[1]);
    if (sum.termination_type != ceres::CONVERGENCE || !finite) {
      best.last_failure = sum.message;
      continue;
    }
    ++best.converged;
    if (sum.final_cost < best.cost) {
      best.cost = sum.final_cost;
      best.a = a;
      best.c = c;
    }
  }
  return best;
}

/// The residuals and the dense Jacobian at an optimum over the free parameters: a (4), then c1 unless held, then
/// c2 when free.
Eigen::MatrixXd jacobian(const Costs& costs, ShiftMode mode, const Optimum& o, Eigen::VectorXd& r) {
  int rows = 0;
  for (const auto& f : costs) rows += f->num_residuals();
  const int cols = 4 + (mode == ShiftMode::free ? 2 : mode == ShiftMode::linear ? 1 : 0);
  Eigen::MatrixXd j(rows, cols);
  r.resize(rows);
  int row = 0;
  for (const auto& f : costs) {
    const int k = f->num_residuals();
    std::vector<double> res(k), ja(4 * k), jc(2 * k);
    const double* params[2] = {o.a.data(), o.c.data()};
    double* jac[2] = {ja.data(), jc.data()};
    f->Evaluate(params, res.data(), jac);
    for (int i = 0; i < k; ++i) {
      r(row + i) = res[i];
      for (int m = 0; m < 4; ++m) j(row + i, m) = ja[4 * i + m];
      for (int m = 0; m + 4 < cols; ++m) j(row + i, 4 + m) = jc[2 * i + m];
    }
    row += k;
  }
  return j;
}

Estimate estimate(double value, double se, double t) { return Estimate{value, se, value - t * se, value + t * se}; }

double sq(double x) { return x * x; }

}  // namespace

// ---- the file --------------------------------------------------------------------------------------------------

ModulusData read_modulus_csv(const std::string& path) {
  return parse_modulus_csv(read_text(path, "dynamic-modulus file"), path);
}

ModulusData parse_modulus_csv(const std::string& text, const std::string& source) {
  ModulusData d;
  d.source = source;
  ErrorList errors;
  auto error = [&](std::size_t line, const std::string& msg) {
    errors.add(fmt::format("{}: {}", at(source, line), msg));
  };
  const CellTable table = read_cells(text);
  const std::vector<std::string>& header = table.header;
  if (header.empty())
    throw InputError(fmt::format("{}: no header line; a dynamic-modulus file starts with the columns {}", source,
                                 fmt::join(kModulusColumns, ",")));
  std::vector<std::string> missing;
  for (int k = 0; k < 4; ++k)
    if (!(d.columns[k] = column_of(header, kModulusColumns[k]))) missing.push_back(kModulusColumns[k]);
  if (!missing.empty())
    throw InputError(
        fmt::format("{}: missing column{} '{}' (the header has: {}); a dynamic-modulus file needs "
                    "the columns {}",
                    at(source, table.header_line), missing.size() > 1 ? "s" : "", fmt::join(missing, "', '"),
                    fmt::join(header, ", "), fmt::join(kModulusColumns, ",")));
  for (const CellTable::Row& row : table.rows) {
    if (!row.problem.empty()) {
      error(row.line, row.problem);
      continue;
    }
    ModulusPoint p;
    p.line = row.line;
    double* value[4] = {&p.temperature_c, &p.frequency_hz, &p.modulus_mpa, &p.phase_deg};
    bool ok = true;
    for (int k = 0; k < 4; ++k) {
      const std::string& cell = row.cells[d.columns[k] - 1];
      if (!parse_number(cell, *value[k])) {
        error(row.line, fmt::format("{}: '{}' is not a number", column_name(d, k), cell));
        ok = false;
      } else if (const std::string why = value_problem(k, *value[k]); !why.empty()) {
        error(row.line, fmt::format("{}: {}", column_name(d, k), why));
        ok = false;
      }
    }
    if (ok) d.points.push_back(p);
  }
  errors.throw_if_any();
  check_fittable(d);
  return d;
}

std::vector<TemperatureGroup> temperature_groups(const ModulusData& data) {
  std::vector<std::size_t> order(data.points.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto key = [&](std::size_t i) { return std::llround(data.points[i].temperature_c * 100.0); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<TemperatureGroup> groups;
  for (std::size_t i : order) {
    if (groups.empty() || key(groups.back().indices.front()) != key(i)) groups.emplace_back();
    groups.back().indices.push_back(i);
  }
  for (TemperatureGroup& g : groups) {
    std::sort(g.indices.begin(), g.indices.end());
    double sum = 0.0;
    for (std::size_t i : g.indices) sum += data.points[i].temperature_c;
    g.temperature_c = sum / static_cast<double>(g.indices.size());
  }
  return groups;
}

int shift_degree(std::size_t temperatures) { return temperatures >= 3 ? 2 : temperatures == 2 ? 1 : 0; }

std::size_t min_points(std::size_t temperatures) {
  return 2 * static_cast<std::size_t>(4 + shift_degree(std::max<std::size_t>(temperatures, 2)));
}

void check_fittable(const ModulusData& d) {
  ErrorList errors;
  auto error = [&](std::size_t line, const std::string& msg) {
    errors.add(fmt::format("{}: {}", at(d.source, line), msg));
  };
  for (const ModulusPoint& p : d.points) {
    const double v[4] = {p.temperature_c, p.frequency_hz, p.modulus_mpa, p.phase_deg};
    for (int k = 0; k < 4; ++k) {
      if (!std::isfinite(v[k]))
        error(p.line, fmt::format("{}: {} is not a finite number", column_name(d, k), v[k]));
      else if (const std::string why = value_problem(k, v[k]); !why.empty())
        error(p.line, fmt::format("{}: {}", column_name(d, k), why));
    }
  }
  errors.throw_if_any();
  if (d.points.empty()) throw InputError(fmt::format("{}: no data rows after the header", d.source));
  auto lines = [&](const std::vector<std::size_t>& idx) {
    const std::size_t a = d.points[idx.front()].line, b = d.points[idx.back()].line;
    return a == b ? fmt::format("line {}", a) : fmt::format("lines {}-{}", a, b);
  };
  std::vector<std::size_t> all(d.points.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  const auto groups = temperature_groups(d);
  if (groups.size() == 1)
    error(d.points.front().line,
          fmt::format("{}: every row ({} rows, {}) is at {:g} C; the shift factors of the master curve need a test "
                      "at 2 temperatures or more (3 or more for the quadratic shift polynomial)",
                      column_name(d, 0), d.points.size(), lines(all), groups[0].temperature_c));
  for (const TemperatureGroup& g : groups)
    if (g.indices.size() < kMinPointsPerTemperature)
      error(d.points[g.indices.front()].line,
            fmt::format("{}: {:g} C has {} row{} ({}); each temperature needs at least {} frequencies to be shifted "
                        "against the others",
                        column_name(d, 0), g.temperature_c, g.indices.size(), g.indices.size() > 1 ? "s" : "",
                        lines(g.indices), kMinPointsPerTemperature));
  const std::size_t need = min_points(groups.size());
  if (d.points.size() < need) {
    const int deg = shift_degree(std::max<std::size_t>(groups.size(), 2));
    error(d.points.back().line,
          fmt::format("{} data rows ({}), but the fit needs at least {}: twice the master curve's {} parameters "
                      "(the sigmoid's 4 and {} of the shift factors)",
                      d.points.size(), lines(all), need, 4 + deg, deg));
  }
  errors.throw_if_any();
}

// ---- the models ------------------------------------------------------------------------------------------------

std::complex<double> burgers_modulus(const BurgersConstants& b, double omega) {
  using C = std::complex<double>;
  const C i(0.0, 1.0);
  const C compliance = 1.0 / b.maxwell_modulus + 1.0 / (i * omega * b.maxwell_viscosity) +
                       1.0 / (b.kelvin_modulus + i * omega * b.kelvin_viscosity);
  return 1.0 / compliance;
}

double phase_angle_deg(std::complex<double> modulus) { return std::arg(modulus) / kDegree; }

double Sigmoid::log10_modulus_mpa(double x) const { return delta + alpha / (1.0 + std::exp(beta + gamma * x)); }

// ---- the master curve ------------------------------------------------------------------------------------------

MasterCurveFit fit_master_curve(const ModulusData& data, double temperature_c, const FitOptions& options) {
  check_fittable(data);
  const auto groups = temperature_groups(data);
  const int degree = shift_degree(groups.size());
  const Basis basis = Basis::of(groups, temperature_c);
  const ShiftMode mode = degree == 2 ? ShiftMode::free : ShiftMode::linear;

  Costs costs;
  double ymin = std::numeric_limits<double>::infinity(), ymax = -ymin, xmean = 0.0;
  for (const ModulusPoint& p : data.points) {
    const double y = std::log10(p.modulus_mpa), x = std::log10(p.frequency_hz), u = basis.u(p.temperature_c);
    costs.emplace_back(new ceres::AutoDiffCostFunction<SigmoidResidual, 1, 4, 2>(new SigmoidResidual{x, u, y}));
    ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    xmean += x / static_cast<double>(data.points.size());
  }
  // Starts: the sigmoid spanning a little more than the data, three slopes, three midpoints, two shift slopes
  // (0.5 and 1.5 decades per 10 C, falling with temperature).
  const double range = ymax - ymin;
  std::vector<Start> starts;
  for (double gamma : {-0.4, -1.0, -2.5})
    for (double mid : {-1.5, 0.0, 1.5})
      for (double c1 : {-0.5, -1.5})
        starts.push_back(
            Start{{ymin - 0.25 * range - 0.05, std::log(1.5 * range + 0.1), -gamma * (xmean + mid), gamma}, {c1, 0.0}});
  // The asymptotes within two decades beyond the data: data without a plateau at one end (Burger's model has none
  // at low frequency, where |E*| ~ omega eta1) would otherwise send delta to -infinity and alpha to +infinity
  // together, along a valley the fit never finishes.
  Bounds bounds;
  bounds.lo[0] = ymin - kAsymptoteReach, bounds.hi[0] = ymax;
  bounds.lo[1] = std::log(0.01), bounds.hi[1] = std::log(range + 2.0 * kAsymptoteReach);
  for (Start& st : starts) st.a[0] = std::max(st.a[0], bounds.lo[0] + 0.01);
  const Optimum o = solve(costs, mode, starts, options.max_iterations, bounds);
  if (!o.converged)
    throw FitError(
        fmt::format("{}: the master curve's fit (sigmoid and shift factors) did not converge from any "
                    "of its {} starting points in {} iterations each (Ceres: {})",
                    data.source, o.starts, options.max_iterations, o.last_failure));
  MasterCurveFit m;
  m.lower_asymptote_at_bound = o.a[0] < bounds.lo[0] + 1e-6 * kAsymptoteReach;
  m.upper_asymptote_at_bound = o.a[1] > bounds.hi[1] - 1e-6;
  m.starts = o.starts, m.converged_starts = o.converged, m.iterations = o.iterations;
  Eigen::VectorXd r;
  const Eigen::MatrixXd jac = jacobian(costs, mode, o, r);
  const Covariance cv = covariance(jac, r);
  m.determined = cv.determined;
  m.residuals_log10.assign(r.data(), r.data() + r.size());
  m.rms_log10 = std::sqrt(r.squaredNorm() / static_cast<double>(r.size()));

  // Internal (delta, ln alpha, beta, gamma, c1, c2) to reported (delta, alpha, beta_T, gamma, a1, a2).
  const double alpha = std::exp(o.a[1]), gamma = o.a[3], uT = basis.uT();
  const double pT = o.c[0] * uT + o.c[1] * uT * uT;
  m.sigmoid = Sigmoid{o.a[0], alpha, o.a[2] + gamma * pT, gamma};
  m.shift = basis.polynomial(o.c[0], o.c[1], degree);
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(6, 6);
  const int p = static_cast<int>(cv.cov.rows());
  full.topLeftCorner(p, p) = cv.cov;
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(6, 6);
  g(0, 0) = 1.0;
  g(1, 1) = alpha;
  g(2, 2) = 1.0, g(2, 3) = pT, g(2, 4) = gamma * uT, g(2, 5) = gamma * uT * uT;
  g(3, 3) = 1.0;
  g.bottomRightCorner(2, 2) = basis.polynomial_jacobian();
  const Eigen::MatrixXd rep = g * full * g.transpose();
  const double t = cv.dof > 0 ? student_t_quantile(0.975, cv.dof) : std::numeric_limits<double>::quiet_NaN();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double values[6] = {m.sigmoid.delta, m.sigmoid.alpha, m.sigmoid.beta, m.sigmoid.gamma, m.shift.a1, m.shift.a2};
  for (int k = 0; k < 6; ++k) {
    const double se = cv.determined ? std::sqrt(std::max(rep(k, k), 0.0)) : nan;
    (k < 4 ? m.sigmoid_estimates[k] : m.shift_estimates[k - 4]) = estimate(values[k], se, t);
  }
  return m;
}

// ---- Burger's model --------------------------------------------------------------------------------------------

BurgersFit fit_burgers(const ModulusData& data, double temperature_c, const MasterCurveFit& master,
                       const FitOptions& options) {
  check_fittable(data);
  const auto groups = temperature_groups(data);
  const int degree = shift_degree(groups.size());
  const Basis basis = Basis::of(groups, temperature_c);
  const ShiftMode mode = options.master_shifts ? ShiftMode::held : degree == 2 ? ShiftMode::free : ShiftMode::linear;
  // The master curve's shift in the basis: c2 = 100 a2, c1 = 10 (a1 - c2 (T - tm) / 50).
  const double c2m = 100.0 * master.shift.a2;
  const std::array<double, 2> cm = {10.0 * (master.shift.a1 - c2m * (temperature_c - basis.tm) / 50.0), c2m};
  const std::size_t n = data.points.size();

  auto make_costs = [&](double w_modulus, double w_phase) {
    Costs costs;
    for (const ModulusPoint& p : data.points) {
      const double u = basis.u(p.temperature_c), uT = basis.uT();
      costs.emplace_back(new ceres::AutoDiffCostFunction<BurgersResidual, 2, 4, 2>(
          new BurgersResidual{std::log(2.0 * kPi * p.frequency_hz), u - uT, u * u - uT * uT, std::log(p.modulus_mpa),
                              p.phase_deg * kDegree, w_modulus, w_phase}));
    }
    return costs;
  };

  // Starts from the data at the master curve's reduced frequencies: E1 at or above the largest |E*|; eta1 from the
  // lowest frequency, where |E*| ~ omega eta1 once the Maxwell dashpot flows, or stiffer; E2 around E1; the Kelvin
  // time eta2 / E2 within two decades and a half of the middle of the frequencies.
  double emax = 0.0, wmin = std::numeric_limits<double>::infinity(), wmax = 0.0, e_at_wmin = 0.0;
  for (const ModulusPoint& p : data.points) {
    const double w = 2.0 * kPi * p.frequency_hz * std::pow(10.0, master.shift.log10_shift(p.temperature_c));
    emax = std::max(emax, p.modulus_mpa);
    wmax = std::max(wmax, w);
    if (w < wmin) wmin = w, e_at_wmin = p.modulus_mpa;
  }
  const double wmid = std::sqrt(wmin * wmax);
  // The master curve's shift factors, and (unless they are held) four linear ones from 0.5 to 2.5 decades per
  // 10 C: |E*| alone leaves a segment on a plateau free to slide, where the phase angle pins it.
  std::vector<std::array<double, 2>> shift_starts = {cm};
  if (mode != ShiftMode::held)
    for (double c1 : {-0.5, -1.0, -1.5, -2.5}) shift_starts.push_back({c1, 0.0});
  std::vector<Start> starts;
  for (double e1 : {emax, 2.0 * emax})
    for (double eta1 : {e_at_wmin / wmin, 30.0 * e_at_wmin / wmin})
      for (double e2 : {0.3 * e1, e1, 3.0 * e1})
        for (double tau2 : {0.03 / wmid, 1.0 / wmid, 30.0 / wmid})
          for (const std::array<double, 2>& c : shift_starts)
            starts.push_back(Start{{std::log(e1), std::log(eta1), std::log(e2), std::log(e2 * tau2)}, c});

  // First pass: ln|E*| and the phase in radians weighted alike (the residual of ln E*, whose real part is ln|E*| and
  // imaginary part the phase angle).
  const Costs first = make_costs(1.0, 1.0);
  const Optimum o1 = solve(first, mode, starts, options.max_iterations);
  if (!o1.converged)
    throw FitError(
        fmt::format("{}: Burger's fit did not converge from any of its {} starting points in {} "
                    "iterations each (Ceres: {})",
                    data.source, o1.starts, options.max_iterations, o1.last_failure));
  // Second pass: each kind weighted by 1 / its own rms residual of the first pass (n - P/2 degrees of freedom
  // each), so that |E*| and phase count by their scatter.
  const int free_params = 4 + (mode == ShiftMode::free ? 2 : mode == ShiftMode::linear ? 1 : 0);
  Eigen::VectorXd r1;
  jacobian(first, mode, o1, r1);
  double ss_mod = 0.0, ss_ph = 0.0;
  for (std::size_t i = 0; i < n; ++i) ss_mod += sq(r1(2 * i)), ss_ph += sq(r1(2 * i + 1));
  const double per_kind_dof = std::max(1.0, static_cast<double>(n) - 0.5 * free_params);
  // A floor far below any measurement's scatter keeps the weights finite for data without noise.
  const double s_mod = std::max(std::sqrt(ss_mod / per_kind_dof), 1e-6);
  const double s_ph = std::max(std::sqrt(ss_ph / per_kind_dof), 1e-6);
  const Costs second = make_costs(1.0 / s_mod, 1.0 / s_ph);
  const Optimum o = solve(second, mode, {Start{o1.a, o1.c}}, options.max_iterations);
  if (!o.converged)
    throw FitError(fmt::format("{}: Burger's fit did not converge in its weighted pass ({} iterations; Ceres: {})",
                               data.source, options.max_iterations, o.last_failure));

  BurgersFit b;
  b.starts = o1.starts + o.starts, b.converged_starts = o1.converged + o.converged;
  b.iterations = o1.iterations + o.iterations;
  b.weight_modulus = 1.0 / s_mod, b.weight_phase = 1.0 / s_ph;
  b.shifts_fitted = mode != ShiftMode::held;
  b.modulus_tolerance = options.modulus_tolerance, b.phase_tolerance_deg = options.phase_tolerance_deg;
  Eigen::VectorXd r;
  const Eigen::MatrixXd jac = jacobian(second, mode, o, r);
  const Covariance cv = covariance(jac, r);
  if (!cv.determined)
    throw FitError(
        fmt::format("{}: the data do not determine Burger's four constants{} (J^T J is singular at the "
                    "optimum): the test's reduced frequencies must reach where each element acts",
                    data.source, b.shifts_fitted ? " and the shift factors" : ""));
  b.s2 = cv.s2, b.dof = cv.dof;
  b.t95 = student_t_quantile(0.975, cv.dof);
  double* out[4] = {&b.constants.maxwell_modulus, &b.constants.maxwell_viscosity, &b.constants.kelvin_modulus,
                    &b.constants.kelvin_viscosity};
  for (int k = 0; k < 4; ++k) {
    const double v = std::exp(o.a[k]) * 1e6, se_ln = cv.standard_error(k);  // MPa, MPa s to Pa, Pa s
    *out[k] = v;
    b.log_standard_errors[k] = se_ln;
    b.estimates[k] = Estimate{v, v * se_ln, v * std::exp(-b.t95 * se_ln), v * std::exp(b.t95 * se_ln)};
    for (int m = 0; m < 4; ++m) b.correlations[k][m] = cv.correlation(k, m);
  }
  b.shift = basis.polynomial(o.c[0], o.c[1], degree);
  Eigen::Matrix2d cc = Eigen::Matrix2d::Zero();
  if (mode == ShiftMode::free)
    cc = cv.cov.bottomRightCorner(2, 2);
  else if (mode == ShiftMode::linear)
    cc(0, 0) = cv.cov(4, 4);
  const Eigen::Matrix2d g = basis.polynomial_jacobian();
  const Eigen::Matrix2d sc = g * cc * g.transpose();
  b.shift_estimates[0] = estimate(b.shift.a1, std::sqrt(std::max(sc(0, 0), 0.0)), b.t95);
  b.shift_estimates[1] = estimate(b.shift.a2, std::sqrt(std::max(sc(1, 1), 0.0)), b.t95);

  // Each point against the fitted model, in order of reduced frequency, and the bands where it departs.
  double ss_e = 0.0, ss_p = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const ModulusPoint& p = data.points[i];
    BurgersPoint bp;
    bp.point = p;
    bp.index = i;
    bp.log10_shift = b.shift.log10_shift(p.temperature_c);
    bp.reduced_frequency_hz = p.frequency_hz * std::pow(10.0, bp.log10_shift);
    const std::complex<double> e = burgers_modulus(b.constants, 2.0 * kPi * bp.reduced_frequency_hz);
    bp.fitted_modulus_mpa = std::abs(e) * 1e-6;
    bp.fitted_phase_deg = phase_angle_deg(e);
    bp.modulus_error = bp.fitted_modulus_mpa / p.modulus_mpa - 1.0;
    bp.phase_error_deg = bp.fitted_phase_deg - p.phase_deg;
    bp.departs = std::fabs(bp.modulus_error) > options.modulus_tolerance ||
                 std::fabs(bp.phase_error_deg) > options.phase_tolerance_deg;
    ss_e += sq(std::log(bp.fitted_modulus_mpa / p.modulus_mpa));
    ss_p += sq(bp.phase_error_deg);
    b.points.push_back(bp);
  }
  b.rms_modulus_error = std::sqrt(ss_e / static_cast<double>(n));
  b.rms_phase_deg = std::sqrt(ss_p / static_cast<double>(n));
  std::stable_sort(b.points.begin(), b.points.end(), [](const BurgersPoint& x, const BurgersPoint& y) {
    return x.reduced_frequency_hz < y.reduced_frequency_hz;
  });
  for (std::size_t i = 0; i < b.points.size(); ++i) {
    const BurgersPoint& bp = b.points[i];
    if (!bp.departs) continue;
    if (i == 0 || !b.points[i - 1].departs) b.departures.push_back(DepartureBand{bp.reduced_frequency_hz, 0, 0, 0, 0});
    DepartureBand& band = b.departures.back();
    band.to_hz = bp.reduced_frequency_hz;
    ++band.points;
    band.max_modulus_error = std::max(band.max_modulus_error, std::fabs(bp.modulus_error));
    band.max_phase_error_deg = std::max(band.max_phase_error_deg, std::fabs(bp.phase_error_deg));
  }
  return b;
}

ModulusCalibration calibrate_modulus(const ModulusData& data, double temperature_c, const FitOptions& options) {
  if (!std::isfinite(temperature_c))
    throw InputError(fmt::format("--temperature {}: not a finite temperature", temperature_c));
  ModulusCalibration c;
  c.temperature_c = temperature_c;
  c.temperatures = temperature_groups(data);
  c.master = fit_master_curve(data, temperature_c, options);
  c.burgers = fit_burgers(data, temperature_c, c.master, options);
  const double tlo = c.temperatures.front().temperature_c, thi = c.temperatures.back().temperature_c;
  const bool outside = temperature_c < tlo - 1e-9 || temperature_c > thi + 1e-9;
  if (outside)
    c.warnings.push_back(
        fmt::format("the calibration temperature {:g} C lies outside the tested temperatures "
                    "({:g} to {:g} C): its shift factors are the shift polynomial extrapolated",
                    temperature_c, tlo, thi));
  // Shift factors fall as the temperature rises: d log10 a_T / dT = a1 + 2 a2 (t - T) < 0 over the span used (it is
  // linear in t, so its two ends suffice).
  const double lo = std::min(tlo, temperature_c), hi = std::max(thi, temperature_c);
  auto check_monotone = [&](const ShiftPolynomial& s, const char* which) {
    for (double t : {lo, hi})
      if (s.a1 + 2.0 * s.a2 * (t - s.reference_c) >= 0.0) {
        c.warnings.push_back(
            fmt::format("the shift factors of {} rise with temperature near {:g} C (d log10 a_T / "
                        "dT = {:.3g} /C there): a shift factor should fall as the temperature "
                        "rises; the test's temperatures or the shift polynomial do not fit",
                        which, t, s.a1 + 2.0 * s.a2 * (t - s.reference_c)));
        return;
      }
  };
  check_monotone(c.master.shift, "the master curve");
  if (c.burgers.shifts_fitted) check_monotone(c.burgers.shift, "Burger's fit");
  if (c.master.lower_asymptote_at_bound || c.master.upper_asymptote_at_bound)
    c.warnings.push_back(
        fmt::format("the master curve's {} asymptote sits at its bound, {:g} decades beyond the "
                    "data: the data show no plateau there (as Burger's model has none at low "
                    "frequency), and the sigmoid's constants are not those of a mix",
                    c.master.lower_asymptote_at_bound ? "lower" : "upper", kAsymptoteReach));
  if (!c.master.determined)
    c.warnings.push_back(
        "the data do not determine the master curve's constants (J^T J is singular at its "
        "optimum): no standard errors for them; Burger's fit started from its shift factors");
  const char* names[4] = {"maxwell_modulus (E1)", "maxwell_viscosity (eta1)", "kelvin_modulus (E2)",
                          "kelvin_viscosity (eta2)"};
  for (int k = 0; k < 4; ++k)
    if (c.burgers.log_standard_errors[k] > 0.5)
      c.warnings.push_back(fmt::format(
          "{} is poorly determined: the standard error of its logarithm is {:.3g} (its "
          "95 % interval spans a factor {:.3g}): {}",
          names[k], c.burgers.log_standard_errors[k], c.burgers.estimates[k].hi95 / c.burgers.estimates[k].lo95,
          outside && k % 2 == 1 ? "a viscosity moves with the shift factor, whose extrapolation to the calibration "
                                  "temperature is this uncertain"
                                : "the test's reduced frequencies hardly reach where that element acts"));
  return c;
}

}  // namespace pavedem::calibration
