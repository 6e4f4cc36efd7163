// The gyratory compactor's files (docs/config.md, "Gyratory outputs"): gyrations.csv, layers.csv, sensors.csv,
// tracked.csv, fusion.csv, the snapshots at chosen gyrations and the "gyratory" part of summary.json.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "pavedem/core/binary.hpp"
#include "pavedem/fusion/fusion.hpp"
#include "pavedem/io/output.hpp"
#include "pavedem/scenario/gyratory.hpp"

namespace pavedem::io {

/// Where the gyratory files stand (checkpointed with the run).
struct GyratoryFiles {
  std::uint64_t csv_size[5] = {0, 0, 0, 0, 0};  // gyrations, layers, sensors, tracked, fusion .csv, bytes
  std::vector<std::pair<double, std::string>> vtk, walls_vtk;
  std::vector<double> height, gmm;  // per gyration 0, 1, ... (m, %)
  double wall_at_first = -1.0;      // wall-clock seconds of the run when gyrating began
  void save(BinaryWriter& w) const;
  void load(BinaryReader& r);
};

class GyratoryRecorder {
 public:
  /// `resume`: reopen the files of an earlier session where its checkpoint left them.
  /// `fusion`: the run's sensor fusion (fusion.csv is written), or null.
  GyratoryRecorder(const GyratoryCompactor& g, const std::string& dir, const GyratoryFiles* resume,
                   const fusion::SensorFusion* fusion = nullptr);
  /// After every step: advances the compactor (its scenario hook), makes the fusion update when one is due, and
  /// writes what is due. Returns the gyration just completed, or -1.
  int after_step(World& w, GyratoryCompactor& g, fusion::SensorFusion* fusion = nullptr);
  /// Flushes and records where the files stand.
  void mark(GyratoryFiles& f);
  GyratoryFiles& files() { return f_; }
  nlohmann::json summary(const World& w, const GyratoryCompactor& g, double wall_seconds) const;

 private:
  void snapshot(const World& w, const GyratoryCompactor& g, int n);
  /// layers.csv rows of gyration n (kSettled: the settled specimen, layers up to `height`).
  void write_layers(const World& w, const GyratoryCompactor& g, int n, double height = 0.0);
  std::string dir_;
  CsvWriter gyrations_, layers_, sensors_, tracked_, fusion_;
  GyratoryFiles f_;
};

}  // namespace pavedem::io
