// Reading [fusion] (docs/config.md, "Sensor fusion").
#pragma once

#include <filesystem>
#include <memory>

#include "pavedem/config/section.hpp"
#include "pavedem/fusion/fusion.hpp"
#include "pavedem/scenario/reading.hpp"
#include "pavedem/scenario/scenario.hpp"
#include "pavedem/sensors/sensors.hpp"

namespace pavedem::fusion {

/// Reads the [fusion] table `f` into `out`; `base` is the scene's folder (relative paths start there), `sensors` the
/// sensors of the scene's scenario (null when it has none: the checks against them are left out).
void read_fusion(config::Section& f, const std::filesystem::path& base, const SensorSet* sensors, FusionSettings& out);

/// The [fusion] component of `scenario` (its registry entry's reader): null when `enabled = false`, or when the
/// scene has no scenario with sensor particles to fuse into (an error then, unless the scenario could not be read).
std::unique_ptr<Component> read_component(config::Section& f, SceneContext& ctx, Scenario* scenario, bool selected);

}  // namespace pavedem::fusion
