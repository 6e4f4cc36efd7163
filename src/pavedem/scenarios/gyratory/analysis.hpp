// What `pavedem analyze` computes of a gyratory run (docs/analysis.md): the volumetrics at N_ini, N_des and N_max
// from gyrations.csv, the relative rotation of each sensor particle per gyration, and the stabilised relative
// rotation against the sensors' heights (Wang et al. 2025, Fig. 9).
#pragma once

#include <filesystem>
#include <optional>

#include "pavedem/scenario/analysis.hpp"

namespace pavedem {

/// The gyrations of a gyratory run folder on the lab's clock, from its gyrations.csv (nothing when it has fewer
/// than two rows).
std::optional<CycleTiming> gyration_timing(const std::filesystem::path& run);

/// The gyratory part of `pavedem analyze` for `ra.run`: sets ra.timing, the volumetrics, the model sensors'
/// relative rotation and their heights, and the sensors as the particles whose stress is computed.
void analyze_gyratory(RunAnalysis& ra);

}  // namespace pavedem
