// Study files of `pavedem sweep` (docs/sweep.md): a scene, the keys to vary (a grid of `[[study.vary]]` tables, or
// explicit `[[study.case]]` sets; neither: one case, the scene as it is) and the replicates per case. read_study()
// checks the file as scene files are checked (every problem with file, line and key, unknown keys with the nearest
// valid one) and loads the scene once per case with that case's overrides, so that a key or value the scene refuses
// is reported at the study's line.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace pavedem::io {

/// One case: scene keys and their values, given to the scene as `--set KEY=VALUE`.
struct StudyCase {
  std::string id;  ///< "c001", "c002", ... in the order of the grid (the last vary table changing fastest)
  /// (key, value): the value as TOML text (`4`, `600000.0`, `'steel'`, `[ 1, 2 ]`) and as it goes into sweep.csv
  /// (a JSON scalar; arrays and tables as their TOML text).
  std::vector<std::pair<std::string, std::string>> set;
  std::vector<nlohmann::json> values;
  std::vector<std::string> overrides() const;  ///< "KEY=VALUE" for each of `set`
};

struct Study {
  std::string file;    ///< the study file as given
  std::string scene;   ///< the scene file, relative to the working directory (resolved from the study's folder)
  int replicates = 1;  ///< runs per case, with simulation.seed = 1, 2, ..., replicates
  std::vector<std::string> keys;  ///< the varied keys, in the order of the file (the table's columns)
  std::vector<StudyCase> cases;
};

/// Reads and checks a study file; throws InputError listing every problem (exit 2).
Study read_study(const std::string& path);

/// The hash that identifies a run of a sweep: 16 hex digits of a 64-bit FNV-1a hash of pavedem's version line
/// (version and git commit), the scene as pavedem reads it after the overrides (parsed and written back in
/// TOML's canonical form, so comments and layout do not count) and the contents of every file that a string value
/// of the scene names (sphere files, lab files; relative to the scene's folder). `text` is the scene file's text.
std::string scene_hash(const std::string& text, const std::string& path, const std::vector<std::string>& overrides);

}  // namespace pavedem::io
