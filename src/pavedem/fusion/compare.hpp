// The fusion comparison of `pavedem analyze` (Wang et al. 2025, Figs. 10-14, Table 5; docs/fusion.md): for each
// fused sensor of a run with [fusion], the measurement it was fused with against the fused model and, with
// --baseline, the unfused model of the same scene: relative rotation per cycle, transition cycle, stabilised and
// percent relative rotation, and the RMS angle error against the measurement. Writes analysis.json's "fusion" block
// and fusion_comparison.csv.
#pragma once

#include "pavedem/scenario/analysis.hpp"

namespace pavedem::fusion {

/// Needs the run's loading cycles (ra.timing, set by its scenario's analysis); does nothing without them.
void analyze_fusion(RunAnalysis& ra);

}  // namespace pavedem::fusion
