#include "pavedem/scenarios/registry.hpp"

#include <stdexcept>

#include "pavedem/fusion/compare.hpp"
#include "pavedem/fusion/read.hpp"
#include "pavedem/scenarios/gyratory/analysis.hpp"
#include "pavedem/scenarios/gyratory/compactor.hpp"
#include "pavedem/scenarios/paver/paver.hpp"

namespace pavedem {

namespace {
std::vector<ScenarioEntry>& scenario_table() {
  static std::vector<ScenarioEntry> t = {
      {"gyratory",
       {"gyratory", "mix", "sensor"},
       "the Superpave gyratory compactor: a specimen from a mix design, settled, pressed and gyrated",
       "mix",
       &read_gyratory,
       &analyze_gyratory,
       {"gyrations.csv", "layers.csv", "sensors.csv", "tracked.csv", "gyrations.pvd", "gyration_walls.pvd",
        "gyration_*.vtp", "compaction_curve.png", "layer_density.png", "stabilised_vs_height.png"}},
      {"paver",
       {"paver", "mix"},
       "the paver: a mat laid from a particle factory and pre-compacted by auger, tamper and screed",
       "paver",
       &read_paver,
       nullptr,
       {"paver.csv", "mat.csv", "tracked.csv", "paver_particles.vtp", "paver_walls.vtp"}},
  };
  return t;
}

std::vector<ComponentEntry>& component_table() {
  static std::vector<ComponentEntry> t = {
      {"fusion",
       "sensor fusion: measured sensor rotations fused into the running model by a Kalman filter and spread to "
       "the other particles",
       &fusion::read_component,
       &fusion::analyze_fusion,
       {"fusion.csv", "fusion_comparison.csv", "fusion_*.png"}},
  };
  return t;
}

bool known(const std::string& name) {
  for (const ScenarioEntry& e : scenario_table())
    if (e.name == name) return true;
  for (const ComponentEntry& e : component_table())
    if (e.name == name) return true;
  return false;
}
}  // namespace

const std::vector<ScenarioEntry>& scenarios() { return scenario_table(); }

void register_scenario(ScenarioEntry entry) {
  if (known(entry.name)) throw std::invalid_argument("a scenario named \"" + entry.name + "\" is already known");
  scenario_table().push_back(std::move(entry));
}

const std::vector<ComponentEntry>& components() { return component_table(); }

void register_component(ComponentEntry entry) {
  if (known(entry.name)) throw std::invalid_argument("a component named \"" + entry.name + "\" is already known");
  component_table().push_back(std::move(entry));
}

bool file_matches(const std::string& pattern, const std::string& name) {
  const std::size_t star = pattern.find('*');
  if (star == std::string::npos) return pattern == name;
  const std::size_t tail = pattern.size() - star - 1;
  return name.size() >= star + tail && name.compare(0, star, pattern, 0, star) == 0 &&
         name.compare(name.size() - tail, tail, pattern, star + 1, tail) == 0;
}

}  // namespace pavedem
