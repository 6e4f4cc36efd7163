#include "pavedem/scenario/analysis.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace pavedem {

using nlohmann::json;

std::optional<Table> read_table(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  Table t;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (t.header.empty()) {
      t.header = cells;
      for (const auto& h : cells) t.col[h];
      continue;
    }
    for (std::size_t k = 0; k < t.header.size(); ++k) {
      double v = std::nan("");
      if (k < cells.size()) {
        char* end = nullptr;
        v = std::strtod(cells[k].c_str(), &end);
        if (end == cells[k].c_str()) v = std::nan("");
      }
      t.col[t.header[k]].push_back(v);
    }
    ++t.rows;
  }
  return t;
}

bool has_sensor_rows(const std::filesystem::path& run) {
  std::ifstream in(run / "sensors.csv");
  std::string line;
  return std::getline(in, line) && std::getline(in, line) && !line.empty();
}

json json_number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json sensor_json(const analysis::SensorSummary& s) {
  json j;
  j["transition_cycle"] = s.transition_cycle;
  j["stabilised_relative_rotation_deg"] = s.stabilised_deg;
  j["break_point_cycle"] = s.fit.ok ? json(s.fit.break_x) : json(nullptr);
  j["slope_before_deg_per_cycle"] = s.fit.ok ? json(s.fit.slope1) : json(nullptr);
  j["slope_after_deg_per_cycle"] = s.fit.ok ? json(s.fit.slope2) : json(nullptr);
  j["end_minimum_relative_rotation_deg"] = s.end_minimum_deg;
  j["cycles_analysed"] = s.cycles.size();
  if (!s.cycles.empty()) {
    j["first_relative_rotation_deg"] = s.cycles.front().combined;
    j["last_relative_rotation_deg"] = s.cycles.back().combined;
  }
  return j;
}

void RunAnalysis::add_sensors(const analysis::SensorFile& f, const std::string& source, double cycle_s,
                              std::optional<double> t0_s, const std::string& prefix) {
  for (const auto& [name, s] : f.sensors) {
    const double start = t0_s ? *t0_s : (s.t.empty() ? 0.0 : s.t.front());
    const analysis::SensorSummary sum = analysis::summarise_sensor(prefix + name, s.t, s.angle, cycle_s, start);
    json e = sensor_json(sum);
    e["source"] = source;
    e["cycle_seconds"] = cycle_s;
    e["first_cycle_starts_s"] = start;
    result["sensors"][prefix + name] = e;
    if (sum.cycles.empty())
      warnings.push_back(fmt::format("sensor {}: no complete gyration cycle in the record", prefix + name));
    for (std::size_t k = 0; k < sum.cycles.size(); ++k) {
      const auto& c = sum.cycles[k];
      rotation_rows_ += fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{}\n", prefix + name, c.cycle, c.rr[0],
                                    c.rr[1], c.rr[2], c.combined, sum.percent[k], source);
    }
  }
}

}  // namespace pavedem
