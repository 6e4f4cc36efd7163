// The scenarios a scene can select, by the table that selects each, and the components a scenario can carry, by
// their table: the one place a new scenario or component is added (its folder and one entry in registry.cpp). Tests
// and programs that embed pavedem may add their own with register_scenario() and register_component().
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pavedem/config/section.hpp"
#include "pavedem/scenario/analysis.hpp"
#include "pavedem/scenario/reading.hpp"
#include "pavedem/scenario/scenario.hpp"

namespace pavedem {

struct ScenarioEntry {
  std::string name;                 ///< the scene table that selects it, e.g. "gyratory"
  std::vector<std::string> tables;  ///< every top-level table it reads (its own name among them)
  std::string summary;              ///< one line for docs and `pavedem check`
  std::string particles_key;        ///< the table named in messages about the particles it makes, e.g. "mix"
  /// Reads its tables from the scene's top level `top` (reporting every problem to its diagnostics) and returns the
  /// scenario, not yet built, or null when its tables have errors.
  std::unique_ptr<Scenario> (*read)(config::Section& top, SceneContext& ctx) = nullptr;
  /// Its part of `pavedem analyze` for a run folder it made (scenario/analysis.hpp), or null.
  void (*analyze)(RunAnalysis& ra) = nullptr;
  /// The files its recorder and its analysis write into a run folder: names, or patterns with one '*'
  /// ("gyration_*.vtp"). `pavedem run --overwrite` clears them; `pavedem analyze` tells a run of this scenario by
  /// the first of them when the run's summary.json does not name its scenario.
  std::vector<std::string> files;
};

struct ComponentEntry {
  std::string name;     ///< its scene table, which is also its summary block's key, e.g. "fusion"
  std::string summary;  ///< one line for docs
  /// Reads its table `table` for `scenario` (the scene's scenario, built, or null when the scene has none or it
  /// could not be read; `selected`: the scene has a scenario's own table) and returns the component, or null when
  /// it is disabled or cannot be made (its problems reported to the table's diagnostics).
  std::unique_ptr<Component> (*read)(config::Section& table, SceneContext& ctx, Scenario* scenario,
                                     bool selected) = nullptr;
  /// Its part of `pavedem analyze` for a run whose summary.json has its block, or null.
  void (*analyze)(RunAnalysis& ra) = nullptr;
  /// The files it and its analysis write into a run folder (as ScenarioEntry::files).
  std::vector<std::string> files;
};

/// Every scenario known: the built-in ones, then those registered.
const std::vector<ScenarioEntry>& scenarios();
/// Adds a scenario (a name already known is refused with std::invalid_argument).
void register_scenario(ScenarioEntry entry);

/// Every component known: the built-in ones, then those registered.
const std::vector<ComponentEntry>& components();
/// Adds a component (a name already known, as a component or a scenario, is refused with std::invalid_argument).
void register_component(ComponentEntry entry);

/// True when `name` matches `pattern` (a name, or a pattern with one '*' standing for any text).
bool file_matches(const std::string& pattern, const std::string& name);

}  // namespace pavedem
