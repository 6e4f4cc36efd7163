#include "pavedem/scenarios/gyratory/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "pavedem/analysis/compaction.hpp"
#include "pavedem/analysis/rotation.hpp"

namespace pavedem {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// The lab-time length of a gyration and the lab time at which gyration 0 began, from a gyrations.csv table.
std::optional<CycleTiming> timing_of_table(Table& gyr) {
  if (!gyr.has("gyration") || !gyr.has("lab_time") || gyr.rows < 2) return std::nullopt;
  const auto& n = gyr.col["gyration"];
  const auto& lt = gyr.col["lab_time"];
  CycleTiming c;
  c.cycle_s = analysis::median_step(lt) / std::max(1.0, analysis::median_step(n));
  if (!(c.cycle_s > 0.0)) return std::nullopt;
  c.t0_s = lt[0] - n[0] * c.cycle_s;
  return c;
}

}  // namespace

std::optional<CycleTiming> gyration_timing(const fs::path& run) {
  std::optional<Table> g = read_table(run / "gyrations.csv");
  return g ? timing_of_table(*g) : std::nullopt;
}

void analyze_gyratory(RunAnalysis& ra) {
  const AnalyzeOptions& o = ra.options;
  json& j = ra.result;
  ra.timing_of = &gyration_timing;
  const json no_sensors = json::array();
  const json& run_sensors = ra.summary.contains("gyratory") && ra.summary["gyratory"].contains("sensors")
                                ? ra.summary["gyratory"]["sensors"]
                                : no_sensors;

  // Gyration timing and volumetrics.
  std::optional<Table> gyr = read_table(ra.run / "gyrations.csv");
  if (gyr) ra.timing = timing_of_table(*gyr);
  if (gyr && gyr->has("gyration") && gyr->has("gmm_percent") && gyr->has("height_mm")) {
    std::vector<analysis::GyrationPoint> pts;
    for (std::size_t k = 0; k < gyr->rows; ++k)
      if (gyr->col["gyration"][k] >= 1)
        pts.push_back(
            {static_cast<int>(gyr->col["gyration"][k]), gyr->col["height_mm"][k], gyr->col["gmm_percent"][k]});
    const analysis::Volumetrics v = analysis::volumetrics(pts, o.n_ini, o.n_des, o.n_max);
    j["volumetrics"] = {{"n_ini", o.n_ini},
                        {"n_des", o.n_des},
                        {"n_max", o.n_max},
                        {"gmm_percent_at_n_ini", json_number(v.gmm_ini)},
                        {"gmm_percent_at_n_des", json_number(v.gmm_des)},
                        {"gmm_percent_at_n_max", json_number(v.gmm_max)},
                        {"height_mm_at_n_ini", json_number(v.height_ini_mm)},
                        {"height_mm_at_n_des", json_number(v.height_des_mm)},
                        {"height_mm_at_n_max", json_number(v.height_max_mm)},
                        {"densification_slope_percent_per_decade", json_number(v.slope_per_decade)},
                        {"gmm_percent_at_n1_on_the_line", json_number(v.slope_intercept)}};
    if (pts.empty()) ra.warnings.push_back("gyrations.csv has no gyration rows yet");
    if (ra.summary.contains("gyratory") && ra.summary["gyratory"].contains("volumetric_warning"))
      ra.warnings.push_back(ra.summary["gyratory"]["volumetric_warning"].get<std::string>());
  }

  // The model's sensors, by gyration (by --rpm from their first sample when the run gives no timing).
  if (has_sensor_rows(ra.run)) {
    const analysis::SensorFile f = analysis::read_sensor_file((ra.run / "sensors.csv").string());
    for (const auto& w : f.warnings) ra.warnings.push_back(w);
    const double cycle = ra.timing ? ra.timing->cycle_s : 60.0 / (o.rpm > 0.0 ? o.rpm : 30.0);
    if (!ra.timing)
      ra.warnings.push_back(
          "gyrations.csv gives no gyration timing: cycles of the model sensors are taken from "
          "their first sample at the --rpm speed");
    ra.add_sensors(f, "model", cycle, ra.timing ? std::optional<double>(ra.timing->t0_s) : std::nullopt,
                   ra.model_prefix);
  }

  // Stabilised relative rotation against the sensors' final heights (Wang et al. 2025, Fig. 9).
  if (j.contains("sensors")) {
    std::vector<double> hs, rs;
    for (const json& sj : run_sensors) {
      if (!sj.contains("name") || !sj.contains("height_final_mm")) continue;
      const std::string key = ra.model_prefix + sj["name"].get<std::string>();
      if (!j["sensors"].contains(key)) continue;
      j["sensors"][key]["height_final_mm"] = sj["height_final_mm"];
      if (j["sensors"][key]["cycles_analysed"].get<std::size_t>() > 0) {
        hs.push_back(sj["height_final_mm"].get<double>());
        rs.push_back(j["sensors"][key]["stabilised_relative_rotation_deg"].get<double>());
      }
    }
    const analysis::LineFit f = analysis::line_fit(hs, rs);
    if (f.ok)
      j["stabilised_vs_height"] = {{"sensors", hs.size()},
                                   {"slope_deg_per_mm", f.slope},
                                   {"intercept_deg", f.intercept},
                                   {"r2", f.r2},
                                   {"r2_adjusted", f.r2_adjusted}};
  }

  // The sensors are the particles whose contact stress is computed unless --particles names others.
  for (const json& sj : run_sensors)
    if (sj.contains("id") && sj.contains("name"))
      ra.stress_particles.push_back({sj["id"].get<long long>(), sj["name"].get<std::string>()});
}

}  // namespace pavedem
