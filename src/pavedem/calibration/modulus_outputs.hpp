// `pavedem calibrate modulus`: the calibration of calibration/modulus.hpp run on a file, and what it writes
// (docs/calibration.md): burgers.json, burgers.toml, modulus_curves.csv and the plots master_curve.png and
// burgers_fit.png (drawn by modulus_plots.py through core/subprocess.hpp).
#pragma once

#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pavedem/calibration/modulus.hpp"

namespace pavedem::calibration {

struct CalibrateModulusOptions {
  std::string data;     ///< the dynamic-modulus CSV
  std::string out_dir;  ///< created with its parents; pavedem's files there are replaced
  double temperature_c = std::numeric_limits<double>::quiet_NaN();  ///< where Burger's constants are wanted
  FitOptions fit;
  bool plots = true;
  std::function<bool()> interrupted;  ///< asked while the plots are drawn (true: stop, InterruptedError)
};

struct CalibrateModulusResult {
  ModulusCalibration calibration;
  std::vector<std::string> warnings;  ///< the calibration's, and a plotting failure
  std::vector<std::string> files;     ///< written, in out_dir
  bool plots_written = false;
};

/// Reads the file, fits, writes the files. Throws InputError (bad file, folder that cannot be made), FitError,
/// InterruptedError (a signal while plotting).
CalibrateModulusResult calibrate_modulus_files(const CalibrateModulusOptions& options);

/// The contents of burgers.json and burgers.toml.
nlohmann::ordered_json calibration_json(const ModulusCalibration& c, const ModulusData& data);
std::string burgers_toml(const ModulusCalibration& c, const ModulusData& data);
/// What the command prints: the four constants with their intervals, the shift factors, the master curve, the
/// misfit and the bands where Burger's model departs from the data.
std::string summary_lines(const ModulusCalibration& c);
/// modulus_curves.csv: the master curve and Burger's |E*| and phase on a grid of reduced frequency spanning the
/// data and a decade either side.
std::string curves_csv(const ModulusCalibration& c);

}  // namespace pavedem::calibration
