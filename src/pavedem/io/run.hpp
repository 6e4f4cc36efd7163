// Runs a loaded scene and writes its run folder (docs/config.md, "Outputs").
#pragma once

#include <string>

#include "pavedem/io/scene.hpp"

namespace pavedem::io {

struct RunOptions {
  std::string out_dir = "run";
  int threads = 0;  ///< 0 = OpenMP's default
};

struct RunSummary {
  std::size_t particles = 0;
  std::uint64_t steps = 0;
  double simulated_seconds = 0.0;
  double wall_seconds = 0.0;
  double particle_steps_per_second = 0.0;
};

/// Runs to the scene's duration, writing particles.csv, energy.csv, walls.csv, summary.json and VTK files.
/// Throws SimulationError when the state goes non-finite (the files written up to then stay intact).
RunSummary run_scene(Scene& scene, const RunOptions& options);

}  // namespace pavedem::io
