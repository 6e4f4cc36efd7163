#include "pavedem/fusion/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "pavedem/analysis/rotation.hpp"
#include "pavedem/core/files.hpp"
#include "pavedem/fusion/fusion.hpp"

namespace pavedem::fusion {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// The samples of `s` within [t0, t1].
analysis::SensorSeries within(const analysis::SensorSeries& s, double t0, double t1) {
  analysis::SensorSeries out;
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    if (s.t[k] < t0 || s.t[k] > t1) continue;
    out.t.push_back(s.t[k]);
    for (int a = 0; a < 3; ++a) out.angle[a].push_back(s.angle[a][k]);
  }
  return out;
}

LabSeries as_lab_series(const analysis::SensorSeries& s, double shift) {
  LabSeries l;
  for (double t : s.t) l.t.push_back(t - shift);
  l.angle = s.angle;
  return l;
}

/// Root mean square over the model's samples (within the measurement's time span) of the angle difference, combined
/// over the three axes: sqrt(mean(dx^2 + dy^2 + dz^2)), deg.
double rms_angle_error(const analysis::SensorSeries& model, const LabSeries& meas) {
  double sum = 0.0;
  std::size_t n = 0;
  if (meas.t.size() < 2) return std::nan("");
  for (std::size_t k = 0; k < model.t.size(); ++k) {
    if (model.t[k] < meas.t.front() || model.t[k] > meas.t.back()) continue;
    const Vec3 m = meas.angle_at(model.t[k]);
    for (int a = 0; a < 3; ++a) sum += (model.angle[a][k] - m[a]) * (model.angle[a][k] - m[a]);
    ++n;
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : std::nan("");
}

}  // namespace

void analyze_fusion(RunAnalysis& ra) {
  if (!ra.timing) return;
  const AnalyzeOptions& o = ra.options;
  const analysis::StressCalibration* cal = ra.calibration;
  const json& run_summary = ra.summary;
  const double cycle = ra.timing->cycle_s, t0 = ra.timing->t0_s;
  json& j = ra.result;
  ra.baseline_used = true;
  const json& fu = run_summary["fusion"];
  const fs::path run = ra.run;
  std::vector<std::string> names, labs;
  if (fu.contains("sensors")) names = fu["sensors"].get<std::vector<std::string>>();
  if (fu.contains("lab_sensors")) labs = fu["lab_sensors"].get<std::vector<std::string>>();
  const double offset = fu.value("time_offset_s", 0.0);
  // The measurement: the lab file when there was one (all its samples), else what fusion.csv recorded of a stream.
  std::map<std::string, analysis::SensorSeries> meas;
  std::string meas_source;
  const std::string lab_file = o.sensor_file.empty() ? fu.value("lab_file", std::string()) : o.sensor_file;
  if (!lab_file.empty() && fs::exists(lab_file)) {
    meas = analysis::read_sensor_file(lab_file, cal).sensors;
    meas_source = lab_file;
  } else if (fs::exists(run / "fusion.csv")) {
    meas_source = (run / "fusion.csv").string() + " (measured_deg at the updates)";
    std::ifstream in(run / "fusion.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {  // time,sensor,axis,predicted,measured,...
      std::vector<std::string> c;
      std::stringstream ls(line);
      for (std::string cell; std::getline(ls, cell, ',');) c.push_back(cell);
      if (c.size() < 5) continue;
      analysis::SensorSeries& s = meas[c[1]];
      const int a = c[2] == "x" ? 0 : (c[2] == "y" ? 1 : 2);
      if (a == 0) s.t.push_back(std::strtod(c[0].c_str(), nullptr) + offset);
      if (s.angle[a].size() < s.t.size()) s.angle[a].push_back(std::strtod(c[4].c_str(), nullptr));
    }
    labs = names;  // fusion.csv names the model's sensors
  }
  std::map<std::string, analysis::SensorSeries> fused, original;
  if (fs::exists(run / "sensors.csv")) fused = analysis::read_sensor_file((run / "sensors.csv").string()).sensors;
  double bcycle = cycle, bt0 = t0;
  if (!o.baseline.empty()) {
    const fs::path b(o.baseline);
    if (!fs::exists(b / "sensors.csv")) {
      ra.warnings.push_back(fmt::format("--baseline {}: no sensors.csv", o.baseline));
    } else {
      original = analysis::read_sensor_file((b / "sensors.csv").string()).sensors;
      const std::optional<CycleTiming> bt = ra.timing_of ? ra.timing_of(b) : std::nullopt;
      if (bt)
        bcycle = bt->cycle_s, bt0 = bt->t0_s;
      else
        ra.warnings.push_back(fmt::format("--baseline {}: no gyration timing; the fused run's is used", o.baseline));
    }
  }
  json out;
  out["measurement"] = meas_source;
  out["baseline"] = o.baseline.empty() ? json(nullptr) : json(o.baseline);
  std::string rows;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    const std::string lab = k < labs.size() ? labs[k] : name;
    auto mi = meas.find(lab);
    if (mi == meas.end() && meas.size() == 1) mi = meas.begin();
    if (mi == meas.end() || !fused.count(name)) {
      ra.warnings.push_back(fmt::format("fusion comparison: no measurement or model record of sensor {}", name));
      continue;
    }
    // The measurement on the run's lab clock.
    analysis::SensorSeries m = mi->second;
    for (double& t : m.t) t -= offset;
    const LabSeries ml = as_lab_series(mi->second, offset);
    const analysis::SensorSummary sm = analysis::summarise_sensor(name, m.t, m.angle, cycle, t0);
    // The models over the measurement's span only: after it ends, fusion stops and the comparison would mix fused
    // and unfused cycles.
    if (m.t.empty()) continue;
    const double lo = m.t.front() - 1e-9, hi = m.t.back() + 1e-9;
    const analysis::SensorSeries fs = within(fused[name], lo, hi);
    const analysis::SensorSummary sf = analysis::summarise_sensor(name, fs.t, fs.angle, cycle, t0);
    json e;
    e["lab_sensor"] = mi->first;
    e["measured"] = sensor_json(sm);
    e["fused"] = sensor_json(sf);
    e["rms_angle_error_deg"]["fused"] = json_number(rms_angle_error(fs, ml));
    e["measured_span_s"] = {m.t.front(), m.t.back()};
    std::optional<analysis::SensorSummary> so;
    if (original.count(name)) {
      const analysis::SensorSeries os = within(original[name], lo, hi);
      so = analysis::summarise_sensor(name, os.t, os.angle, bcycle, bt0);
      e["original"] = sensor_json(*so);
      e["rms_angle_error_deg"]["original"] = json_number(rms_angle_error(os, ml));
      const double a = rms_angle_error(fs, ml), b = rms_angle_error(os, ml);
      e["rms_error_fused_over_original"] = json_number(a / b);
      e["transition_cycle_error"] = {{"fused", sf.transition_cycle - sm.transition_cycle},
                                     {"original", so->transition_cycle - sm.transition_cycle}};
    }
    out["sensors"][name] = e;
    auto find = [](const analysis::SensorSummary& s, int c, bool percent) -> std::string {
      for (std::size_t q = 0; q < s.cycles.size(); ++q)
        if (s.cycles[q].cycle == c) return fmt::format("{:.9g}", percent ? s.percent[q] : s.cycles[q].combined);
      return "";
    };
    int last = 0;
    for (const auto* s : {&sm, &sf}) last = std::max(last, s->cycles.empty() ? 0 : s->cycles.back().cycle);
    if (so && !so->cycles.empty()) last = std::max(last, so->cycles.back().cycle);
    for (int c = 1; c <= last; ++c)
      rows += fmt::format("{},{},{},{},{},{},{},{}\n", name, c, find(sm, c, false), find(sf, c, false),
                          so ? find(*so, c, false) : "", find(sm, c, true), find(sf, c, true),
                          so ? find(*so, c, true) : "");
  }
  j["fusion"] = out;
  write_atomic((ra.out / "fusion_comparison.csv").string(),
               "sensor,gyration,rr_measured_deg,rr_fused_deg,rr_original_deg,percent_rr_measured,percent_rr_fused,"
               "percent_rr_original\n" +
                   rows);
}

}  // namespace pavedem::fusion
