// `pavedem analyze`: the measures of docs/analysis.md computed from a run folder and/or a lab sensor file, written
// as CSV/JSON beside the run's outputs, with PNG plots and a self-contained report.html (made by report.py through
// Debian's python3-matplotlib). What every run has (contact networks, particle stresses, a lab file) is computed
// here; the run's scenario and components add their own measures through their registry entries
// (scenarios/registry.hpp, scenario/analysis.hpp).
#pragma once

#include <string>
#include <vector>

#include "pavedem/scenario/analysis.hpp"

namespace pavedem::io {

using pavedem::AnalyzeOptions;  // scenario/analysis.hpp

struct AnalyzeResult {
  std::string out_dir;
  std::vector<std::string> warnings;
  bool report_written = false;
};

/// Throws InputError when neither input is given or an input cannot be used at all; problems with parts of the
/// input become warnings and the rest is analysed.
AnalyzeResult analyze(const AnalyzeOptions& options);

}  // namespace pavedem::io
