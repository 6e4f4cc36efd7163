// `pavedem calibrate compaction --lab LAB.csv --scene SCENE.toml --param KEY=LO:HI ... --out DIR`
// (docs/calibration.md#compaction): scene keys fitted to a laboratory gyratory compaction curve. This side reads
// and checks the lab file (file:line:column errors) and the parameters (each loaded into the scene at its bounds),
// writes DIR/calibration_plan.json and hands it to the Python driver (`python3 -m pavedem.calibrate`,
// python/pavedem/calibrate.py), which runs the candidates as `pavedem sweep` runs its cases, on Dask; at the end it
// writes DIR/calibrated.toml from the driver's best values.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace pavedem::calibration {

/// A lab compaction curve: gyrations (strictly increasing, >= 0) and %Gmm or height, with optional weights.
struct CompactionLab {
  std::string source;
  std::string quantity;  ///< "gmm_percent" or "height_mm" (gmm_percent when the file has both)
  std::vector<int> gyrations;
  std::vector<double> values;
  std::vector<double> weights;  ///< the `weight` column, else 1
  std::vector<std::size_t> lines;
};

/// Reads a lab compaction file: CSV with a header naming `gyration` and `gmm_percent` or `height_mm` (and
/// optionally `weight`); `#` lines and blank lines skipped. Throws InputError with every problem, each as
/// FILE:LINE:COLUMN.
CompactionLab read_compaction_lab(const std::string& path);
CompactionLab parse_compaction_lab(const std::string& text, const std::string& source);

/// One `--param KEY=LO:HI`.
struct CompactionParam {
  std::string arg;  ///< as given
  std::string key;
  double lo = 0.0, hi = 0.0;
};
/// Parses KEY=LO:HI (finite numbers, LO < HI); throws InputError naming the --param.
CompactionParam parse_compaction_param(const std::string& arg);

/// A number as a TOML float (always with '.', 'e'): 2e8 -> "200000000.0".
std::string toml_float(double x);

struct CalibrateCompactionOptions {
  std::string lab, scene, out_dir;
  std::vector<std::string> params;  ///< KEY=LO:HI
  int replicates = 3;               ///< seeds 1..N per candidate
  int budget = 12;                  ///< the optimiser's evaluations after the sensitivity study
  int batch = 0;                    ///< candidates per batch (0: the workers, at least 2)
  std::string method = "tpe";       ///< tpe (Optuna TPE) or random (Optuna's random sampler)
  int optimiser_seed = 1;
  int workers = 0;
  int threads_per_case = 1;
  std::string scheduler;
  bool store = false;
  int retries = 2;
  std::string worker_pavedem;
  bool plots = true;
};

/// Runs the calibration; returns the command's exit code: 0 done, 3 done but some runs failed, 4 stopped (the
/// evaluations done are kept), 2 bad input, 1 any other error. Throws InputError for bad inputs.
int calibrate_compaction(const CalibrateCompactionOptions& opt);

}  // namespace pavedem::calibration
