// What `pavedem analyze` hands a scenario's and a component's analysis (scenarios/registry.hpp names each one's):
// the request, the run folder, the run's summary and the analysis being built. io/analyze.cpp does what every run
// has (contact networks, particle stresses, a lab sensor file, the plots) and calls, in this order, the analysis of
// the run's scenario, then its own lab-file part, then each component's whose block the run's summary holds.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pavedem/analysis/rotation.hpp"
#include "pavedem/analysis/sensor_file.hpp"

namespace pavedem {

struct AnalyzeOptions {
  std::string run_dir;      ///< a run folder (sensors.csv, gyrations.csv, layers.csv, contacts_*.csv), or empty
  std::string sensor_file;  ///< a lab SmartRock/SmartKli CSV file, or empty
  /// An unfused run of the same model (the "original model" of a fusion comparison), or empty.
  std::string baseline;
  /// Voltage-to-stress calibration (SmartRock study 2021, eq. 1) for a lab file with u_x, u_y, u_z columns, or empty.
  std::string stress_calibration;
  double rpm = 0.0;                         ///< lab gyration speed; 0 = from the run's gyrations.csv, else 30
  std::string out_dir;                      ///< default: run_dir, or "<lab file stem>_analysis" beside the lab file
  int n_ini = 8, n_des = 100, n_max = 160;  ///< the gyratory volumetrics' N_initial, N_design, N_maximum
  bool plots = true;  ///< PNG plots and report.html (needs /usr/bin/python3 with matplotlib, or $PAVEDEM_PYTHON)
  /// When set and true (a signal came), the plotting stops: its process is ended and InterruptedError thrown.
  std::function<bool()> interrupted;
  /// Particle ids whose contact stress is computed at each contact snapshot; empty = the run's sensor particles.
  std::vector<long long> particles;
};

/// A CSV file with a header as named numeric columns (non-numeric cells become NaN; lines starting with # skipped).
struct Table {
  std::vector<std::string> header;
  std::map<std::string, std::vector<double>> col;
  std::size_t rows = 0;
  bool has(const std::string& c) const { return col.count(c) > 0; }
};
/// The table in `path`, or nothing when it cannot be opened.
std::optional<Table> read_table(const std::filesystem::path& path);

/// True when the run folder's sensors.csv has at least one row (a run without sensor particles writes its header
/// only).
bool has_sensor_rows(const std::filesystem::path& run);

/// The loading cycles of a run on the lab's clock: a cycle (a gyration) lasts `cycle_s`, cycle 0 began at `t0_s`.
struct CycleTiming {
  double cycle_s = 0.0;
  double t0_s = 0.0;
};

/// A finite number, or null.
nlohmann::json json_number(double v);
/// The relative-rotation summary of one sensor as analysis.json gives it (transition cycle, stabilised and end
/// values, the two-segment fit).
nlohmann::json sensor_json(const analysis::SensorSummary& s);

/// One `pavedem analyze` of a run folder and/or a lab file, while it is being built.
struct RunAnalysis {
  explicit RunAnalysis(const AnalyzeOptions& o) : options(o) {}

  const AnalyzeOptions& options;
  const analysis::StressCalibration* calibration = nullptr;  ///< from --stress-calibration, or null
  std::filesystem::path run;                                 ///< the run folder, or empty
  std::filesystem::path out;                                 ///< where the results go
  nlohmann::json summary;                                    ///< the run's summary.json, or null
  nlohmann::json result;                                     ///< analysis.json
  std::vector<std::string> warnings;
  /// Prefixed to the run's sensor names when a lab file is analysed beside them ("model:"), else "".
  std::string model_prefix;
  /// The run's loading cycles, when its scenario's analysis could tell them (a component's analysis reads them).
  std::optional<CycleTiming> timing;
  /// The same for another run folder of the same scenario (--baseline), or null when the scenario has no cycles.
  std::function<std::optional<CycleTiming>(const std::filesystem::path& run)> timing_of;
  /// Particles whose contact stress is computed when --particles gives none: (id, label), set by the scenario.
  std::vector<std::pair<long long, std::string>> stress_particles;
  /// True once an analysis used --baseline (else the run loop warns that it was ignored).
  bool baseline_used = false;

  /// Summarises each sensor of `f` by cycles of `cycle_s` (starting at `t0_s`, or at each sensor's first sample),
  /// into result["sensors"][prefix + name] and a row per cycle of relative_rotation.csv tagged `source`.
  void add_sensors(const analysis::SensorFile& f, const std::string& source, double cycle_s, std::optional<double> t0_s,
                   const std::string& prefix);
  /// The rows of relative_rotation.csv so far (without its header).
  const std::string& rotation_rows() const { return rotation_rows_; }

 private:
  std::string rotation_rows_;
};

}  // namespace pavedem
