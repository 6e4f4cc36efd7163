#include "pavedem/calibration/modulus_outputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "pavedem/calibration/modulus_plots_py.hpp"
#include "pavedem/core/files.hpp"
#include "pavedem/core/subprocess.hpp"
#include "pavedem/core/types.hpp"
#include "pavedem/core/version.hpp"

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace pavedem::calibration {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kKeys[4] = {"maxwell_modulus", "maxwell_viscosity", "kelvin_modulus", "kelvin_viscosity"};
constexpr const char* kUnits[4] = {"Pa", "Pa s", "Pa", "Pa s"};
constexpr const char* kSymbols[4] = {"E1", "eta1", "E2", "eta2"};

json estimate_json(const Estimate& e) {
  return json{{"value", e.value}, {"standard_error", e.standard_error}, {"ci95", {e.lo95, e.hi95}}};
}

json shift_json(const ShiftPolynomial& s, const std::array<Estimate, 2>& est,
                const std::vector<TemperatureGroup>& groups) {
  json per = json::array();
  for (const TemperatureGroup& g : groups)
    per.push_back({{"temperature_c", g.temperature_c}, {"log10_a_T", s.log10_shift(g.temperature_c)}});
  return json{{"form", "log10 a_T = a1 (T - reference_c) + a2 (T - reference_c)^2"},
              {"reference_c", s.reference_c},
              {"degree", s.degree},
              {"a1", estimate_json(est[0])},
              {"a2", estimate_json(est[1])},
              {"temperatures", per}};
}

}  // namespace

json calibration_json(const ModulusCalibration& c, const ModulusData& data) {
  const BurgersFit& b = c.burgers;
  const MasterCurveFit& m = c.master;
  json j;
  j["pavedem"] = version_line();
  j["data"] = data.source;
  j["points"] = data.points.size();
  json temps = json::array();
  for (const TemperatureGroup& g : c.temperatures) temps.push_back(g.temperature_c);
  j["temperatures_c"] = temps;
  j["temperature_c"] = c.temperature_c;
  json se, ci, lse, units;
  for (int k = 0; k < 4; ++k) {
    j[kKeys[k]] = b.estimates[k].value;
    se[kKeys[k]] = b.estimates[k].standard_error;
    ci[kKeys[k]] = {b.estimates[k].lo95, b.estimates[k].hi95};
    lse[kKeys[k]] = b.log_standard_errors[k];
    units[kKeys[k]] = kUnits[k];
  }
  j["units"] = units;
  j["standard_errors"] = se;
  j["ci95"] = ci;
  j["log_standard_errors"] = lse;
  json corr = json::array();
  for (const auto& row : b.correlations) corr.push_back(row);
  j["correlations"] = {
      {"of", {"ln maxwell_modulus", "ln maxwell_viscosity", "ln kelvin_modulus", "ln kelvin_viscosity"}},
      {"matrix", corr}};
  j["fit"] = {{"model", "E*(omega) = 1 / (1/E1 + 1/(i omega eta1) + 1/(E2 + i omega eta2)), omega = 2 pi f_r"},
              {"residuals", "w_modulus ln(|E*|fit / |E*|) and w_phase (phase fit - phase) in radians, per point"},
              {"weight_modulus", b.weight_modulus},
              {"weight_phase", b.weight_phase},
              {"shift_factors", b.shifts_fitted ? "fitted with Burger's constants, from the master curve's"
                                                : "held at the master curve's"},
              {"s2", b.s2},
              {"dof", b.dof},
              {"t95", b.t95},
              {"rms_modulus_error", b.rms_modulus_error},
              {"rms_phase_deg", b.rms_phase_deg},
              {"starts", b.starts},
              {"converged_starts", b.converged_starts},
              {"iterations", b.iterations}};
  j["shift_factors"] = shift_json(b.shift, b.shift_estimates, c.temperatures);
  json sig_est;
  const char* sig_names[4] = {"delta", "alpha", "beta", "gamma"};
  for (int k = 0; k < 4; ++k) sig_est[sig_names[k]] = estimate_json(m.sigmoid_estimates[k]);
  j["master_curve"] = {{"form", "log10(|E*| / MPa) = delta + alpha / (1 + exp(beta + gamma log10(f_r / Hz)))"},
                       {"reference_c", c.temperature_c},
                       {"delta", m.sigmoid.delta},
                       {"alpha", m.sigmoid.alpha},
                       {"beta", m.sigmoid.beta},
                       {"gamma", m.sigmoid.gamma},
                       {"estimates", sig_est},
                       {"determined", m.determined},
                       {"rms_log10_residual", m.rms_log10},
                       {"shift_factors", shift_json(m.shift, m.shift_estimates, c.temperatures)},
                       {"starts", m.starts},
                       {"converged_starts", m.converged_starts},
                       {"iterations", m.iterations}};
  json res = json::array();
  for (const BurgersPoint& p : b.points) {
    const std::size_t i = p.index;
    res.push_back({{"line", p.point.line},
                   {"temperature_c", p.point.temperature_c},
                   {"frequency_hz", p.point.frequency_hz},
                   {"log10_a_T", p.log10_shift},
                   {"reduced_frequency_hz", p.reduced_frequency_hz},
                   {"modulus_mpa", p.point.modulus_mpa},
                   {"fitted_modulus_mpa", p.fitted_modulus_mpa},
                   {"modulus_error", p.modulus_error},
                   {"phase_angle_deg", p.point.phase_deg},
                   {"fitted_phase_angle_deg", p.fitted_phase_deg},
                   {"phase_error_deg", p.phase_error_deg},
                   {"departs", p.departs},
                   {"master_log10_a_T", m.shift.log10_shift(p.point.temperature_c)},
                   {"master_log10_residual", i < m.residuals_log10.size() ? m.residuals_log10[i] : 0.0}});
  }
  j["residuals"] = res;
  json bands = json::array();
  for (const DepartureBand& d : b.departures)
    bands.push_back({{"from_hz", d.from_hz},
                     {"to_hz", d.to_hz},
                     {"points", d.points},
                     {"max_modulus_error", d.max_modulus_error},
                     {"max_phase_error_deg", d.max_phase_error_deg}});
  j["departures"] = {
      {"modulus_tolerance", b.modulus_tolerance}, {"phase_tolerance_deg", b.phase_tolerance_deg}, {"bands", bands}};
  j["warnings"] = c.warnings;
  return j;
}

std::string burgers_toml(const ModulusCalibration& c, const ModulusData& data) {
  const BurgersFit& b = c.burgers;
  std::vector<std::string> temps;
  for (const TemperatureGroup& g : c.temperatures) temps.push_back(fmt::format("{:g}", g.temperature_c));
  std::string s = fmt::format(
      "# Burger's constants at {:g} C, fitted by `pavedem calibrate modulus` (docs/calibration.md) to\n"
      "#   {}\n"
      "# ({} points at {} C); rms misfit {:.2g} % in |E*| and {:.2g} degrees in phase angle.\n"
      "# The four keys of a Burger's interaction in its macro form (docs/contact-laws.md): paste them into an\n"
      "# [[interaction]] table with model = \"burgers\", beside its materials, mastic_poisson_ratio and friction.\n",
      c.temperature_c, data.source, data.points.size(), fmt::join(temps, ", "), 100.0 * b.rms_modulus_error,
      b.rms_phase_deg);
  for (int k = 0; k < 4; ++k) {
    const Estimate& e = b.estimates[k];
    s += fmt::format("{:<34} # {}, {}; 95 % interval {:.4g} to {:.4g}\n", fmt::format("{} = {:.6e}", kKeys[k], e.value),
                     kSymbols[k], kUnits[k], e.lo95, e.hi95);
  }
  return s;
}

std::string summary_lines(const ModulusCalibration& c) {
  const BurgersFit& b = c.burgers;
  std::vector<std::string> temps, shifts;
  std::size_t n = 0;
  for (const TemperatureGroup& g : c.temperatures) {
    temps.push_back(fmt::format("{:g}", g.temperature_c));
    shifts.push_back(fmt::format("{:.3f} at {:g} C", b.shift.log10_shift(g.temperature_c), g.temperature_c));
    n += g.indices.size();
  }
  std::string s = fmt::format("Burger's constants at {:g} C from {} points at {} C (95 % intervals):\n",
                              c.temperature_c, n, fmt::join(temps, ", "));
  for (int k = 0; k < 4; ++k) {
    const Estimate& e = b.estimates[k];
    s += fmt::format("  {:<18} = {:.5e} {:<4}  [{:.5e}, {:.5e}]  ({}, standard error {:.2g} %)\n", kKeys[k], e.value,
                     kUnits[k], e.lo95, e.hi95, kSymbols[k], 100.0 * b.log_standard_errors[k]);
  }
  s += fmt::format("shift factors ({}): log10 a_T = {:.5g} (T - {:g}) {:+.5g} (T - {:g})^2: {}\n",
                   b.shifts_fitted ? "fitted with Burger's constants" : "the master curve's", b.shift.a1,
                   c.temperature_c, b.shift.a2, c.temperature_c, fmt::join(shifts, ", "));
  const Sigmoid& m = c.master.sigmoid;
  s += fmt::format(
      "master curve at {:g} C: log10(|E*|/MPa) = {:.4f} + {:.4f} / (1 + exp({:.4f} {:+.4f} log10 f_r)), "
      "rms residual {:.3f} in log10\n",
      c.temperature_c, m.delta, m.alpha, m.beta, m.gamma, c.master.rms_log10);
  s += fmt::format("Burger's misfit: rms {:.2f} % in |E*|, {:.2f} degrees in phase angle\n",
                   100.0 * b.rms_modulus_error, b.rms_phase_deg);
  if (b.departures.empty())
    s += fmt::format("Burger's model follows every point within {:g} % in |E*| and {:g} degrees in phase angle\n",
                     100.0 * b.modulus_tolerance, b.phase_tolerance_deg);
  for (const DepartureBand& d : b.departures)
    s += fmt::format(
        "Burger's model departs from the data (beyond {:g} % or {:g} degrees) at reduced frequencies "
        "{:.3g} to {:.3g} Hz: {} point{}, up to {:.3g} % in |E*| and {:.3g} degrees in phase\n",
        100.0 * b.modulus_tolerance, b.phase_tolerance_deg, d.from_hz, d.to_hz, d.points, d.points > 1 ? "s" : "",
        100.0 * d.max_modulus_error, d.max_phase_error_deg);
  return s;
}

std::string curves_csv(const ModulusCalibration& c) {
  const BurgersFit& b = c.burgers;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const BurgersPoint& p : b.points)
    lo = std::min(lo, p.reduced_frequency_hz), hi = std::max(hi, p.reduced_frequency_hz);
  const double x0 = std::floor(std::log10(lo)) - 1.0, x1 = std::ceil(std::log10(hi)) + 1.0;
  std::string s = "reduced_frequency_hz,master_modulus_mpa,burgers_modulus_mpa,burgers_phase_deg\n";
  constexpr int kN = 241;
  for (int i = 0; i < kN; ++i) {
    const double x = x0 + (x1 - x0) * i / (kN - 1);
    const double f = std::pow(10.0, x);
    const std::complex<double> e = burgers_modulus(b.constants, 2.0 * kPi * f);
    s += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g}\n", f, std::pow(10.0, c.master.sigmoid.log10_modulus_mpa(x)),
                     std::abs(e) * 1e-6, phase_angle_deg(e));
  }
  return s;
}

CalibrateModulusResult calibrate_modulus_files(const CalibrateModulusOptions& o) {
  if (o.out_dir.empty()) throw InputError("pavedem calibrate modulus needs --out DIR");
  const ModulusData data = read_modulus_csv(o.data);
  CalibrateModulusResult res;
  res.calibration = calibrate_modulus(data, o.temperature_c, o.fit);
  res.warnings = res.calibration.warnings;
  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out))
    throw InputError(
        fmt::format("{}: cannot create the output folder ({})", o.out_dir, ec ? ec.message() : "not a folder"));
  auto put = [&](const std::string& name, const std::string& text) {
    write_atomic((out / name).string(), text);
    res.files.push_back(name);
  };
  put("burgers.json", calibration_json(res.calibration, data).dump(2) + "\n");
  put("burgers.toml", burgers_toml(res.calibration, data));
  put("modulus_curves.csv", curves_csv(res.calibration));
  if (o.plots) {
    const ScriptRun py =
        run_python_script(kModulusPlotsPy, (out / ".modulus_plots.py").string(), {out.string()}, o.interrupted);
    if (py.status == kChildInterrupted)
      throw InterruptedError(
          fmt::format("stopped by a signal while drawing the plots in {}; burgers.json and "
                      "burgers.toml are whole",
                      out.string()));
    res.plots_written = py.status == 0 && fs::exists(out / "master_curve.png") && fs::exists(out / "burgers_fit.png");
    if (res.plots_written)
      res.files.insert(res.files.end(), {"master_curve.png", "burgers_fit.png"});
    else
      res.warnings.push_back(fmt::format("the plots could not be made (needs {} with python3-matplotlib): {}",
                                         py.python, py.log.empty() ? "no output" : py.log));
  }
  return res;
}

}  // namespace pavedem::calibration
