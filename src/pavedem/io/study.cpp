#include "pavedem/io/study.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pavedem/config/section.hpp"
#include "pavedem/core/types.hpp"
#include "pavedem/core/version.hpp"
#include "pavedem/io/readers.hpp"
#include "pavedem/io/scene.hpp"

namespace pavedem::io {

namespace fs = std::filesystem;
using config::Diagnostics;
using config::Range;
using config::Section;

namespace {

constexpr std::size_t kMaxCases = 100000;

std::string toml_text(const toml::node& n) {
  std::ostringstream s;
  s << toml::toml_formatter{n};
  return s.str();
}

/// The value as sweep.csv shows it: numbers, strings and booleans as themselves, anything else as its TOML text.
nlohmann::json json_value(const toml::node& n) {
  if (auto i = n.value_exact<std::int64_t>()) return *i;
  if (auto d = n.value_exact<double>()) return *d;
  if (auto b = n.value_exact<bool>()) return *b;
  if (auto s = n.value_exact<std::string>()) return *s;
  return toml_text(n);
}

/// The problems the scene has with these overrides, on one line ("" when it loads).
std::string scene_problem(const std::string& scene, const std::vector<std::string>& overrides) {
  try {
    (void)load_scene(scene, overrides);
    return {};
  } catch (const InputError& e) {
    std::string out, line;
    std::istringstream in(e.what());
    while (std::getline(in, line)) {
      if (line.find(" errors in ") != std::string::npos && line.find(": ") == std::string::npos) continue;
      out += (out.empty() ? "" : "; ") + line;
    }
    return out;
  }
}

/// Whether a scene's message is about the key itself (the scene has no such key) rather than its value.
bool about_the_key(const std::string& problem) {
  return problem.find("unknown key") != std::string::npos || problem.find("the scene has no") != std::string::npos ||
         problem.find("is not a table") != std::string::npos;
}

int line_of(const toml::node& n, int fallback) {
  return n.source().begin.line > 0 ? static_cast<int>(n.source().begin.line) : fallback;
}

/// A key as `--set` takes it: not empty, no '=' and no spaces.
std::string key_problem(const std::string& key) {
  if (key.empty()) return "an empty key";
  if (key.find_first_of("= \t") != std::string::npos)
    return fmt::format("'{}' is not a scene key as --set takes it (e.g. gyratory.speed_up)", key);
  if (key == "simulation.seed") return "simulation.seed is set by study.replicates (seeds 1, 2, ...)";
  return {};
}

/// The leaves of an explicit case's table as (dotted key, value node): `gyratory.speed_up = 4` and
/// `"gyratory.speed_up" = 4` both give "gyratory.speed_up"; an inline table is one value.
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table(); sub && !sub->is_inline())
      flatten(*sub, key, out);
    else
      out.emplace_back(key, &v);
  }
}

}  // namespace

std::vector<std::string> StudyCase::overrides() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : set) out.push_back(k + "=" + v);
  return out;
}

Study read_study(const std::string& path) {
  Study study;
  study.file = path;
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || fs::is_directory(path, ec)) throw InputError(fmt::format("{}: cannot open the study file", path));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (const int line = detail::overlong_key_line(text))
    throw InputError(fmt::format("{}:{}: a dotted key of more than {} parts", path, line, detail::kMaxKeyParts));
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}: {}", path, e.source().begin.line, e.description()));
  }
  Diagnostics diag(path);
  Section top(&root, "", diag, 1);
  std::optional<Section> st = top.sub("study");
  top.finish();
  if (!st) {
    if (!root.contains("study")) diag.error(1, "study", "missing: a study file has a [study] table (docs/sweep.md)");
    diag.throw_if_any();
  }
  const std::optional<std::string> scene = st->string("scene");
  if (!scene && !st->has("scene")) st->error("scene", "missing: the scene file to run, relative to the study file");
  study.replicates = static_cast<int>(st->integer("replicates", Range::closed(1, 10000)).value_or(1));

  struct Vary {
    std::string key;
    int key_line = 0;
    std::string path;  // "study.vary[0]"
    std::vector<const toml::node*> values;
    int values_line = 0;
  };
  std::vector<Vary> vary;
  for (Section& v : st->subs("vary")) {
    Vary one;
    one.path = v.path();
    one.key_line = v.line_of("key");
    if (auto k = v.string("key")) {
      one.key = *k;
      if (const std::string p = key_problem(*k); !p.empty()) v.error("key", p);
      for (const Vary& o : vary)
        if (o.key == *k) v.error("key", fmt::format("'{}' is varied already by {}", *k, o.path));
    } else if (!v.has("key")) {
      v.error("key", "missing: the scene key to vary, as --set takes it (e.g. gyratory.speed_up)");
    }
    v.touch("values");
    const toml::node* values = v.table()->get("values");
    one.values_line = v.line_of("values");
    if (!values) {
      v.error("values", "missing: the list of values to give the key, e.g. values = [4, 8]");
    } else if (const toml::array* a = values->as_array(); !a || a->empty()) {
      v.error("values", a ? "expected a list of one or more values, got an empty list"
                          : "expected a list of values, e.g. values = [4, 8]");
    } else {
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::node* e = a->get(i);
        for (std::size_t j = 0; j < i; ++j)
          if (toml_text(*e) == toml_text(*a->get(j)))
            diag.error(line_of(*e, one.values_line), fmt::format("{}.values[{}]", one.path, i),
                       fmt::format("repeats values[{}] ({})", j, toml_text(*e)));
        one.values.push_back(e);
      }
    }
    v.finish();
    vary.push_back(std::move(one));
  }

  struct Explicit {
    std::string path;
    int line = 0;
    std::vector<std::pair<std::string, const toml::node*>> leaves;
  };
  std::vector<Explicit> explicit_cases;
  if (st->has("case")) {
    for (Section& c : st->subs("case")) {
      Explicit e;
      e.path = c.path();
      e.line = c.line();
      flatten(*c.table(), "", e.leaves);
      if (e.leaves.empty()) c.error("", "an empty case: give scene keys and values, e.g. \"gyratory.speed_up\" = 4");
      for (const auto& [k, node] : e.leaves) {
        if (const std::string p = key_problem(k); !p.empty())
          diag.error(line_of(*node, e.line), fmt::format("{}.{}", e.path, k), p);
      }
      explicit_cases.push_back(std::move(e));
    }
  }
  if (!vary.empty() && !explicit_cases.empty())
    st->error("case", "give either [[study.vary]] tables (a grid) or [[study.case]] sets, not both");
  st->finish();

  // The scene, relative to the study file.
  if (scene) {
    const fs::path p = fs::path(*scene).is_absolute() ? fs::path(*scene) : fs::path(path).parent_path() / *scene;
    study.scene = p.lexically_normal().string();
    if (!fs::is_regular_file(study.scene, ec)) st->error("scene", fmt::format("no scene file {}", study.scene));
  }
  diag.throw_if_any();

  // The scene itself, then each value of each key alone, then each case: a problem is reported at the study's line.
  if (const std::string p = scene_problem(study.scene, {}); !p.empty()) {
    st->error("scene", fmt::format("the scene does not load: {}", p));
    diag.throw_if_any();
  }
  for (const Vary& v : vary) {
    for (std::size_t i = 0; i < v.values.size(); ++i) {
      const std::string spec = v.key + "=" + toml_text(*v.values[i]);
      const std::string p = scene_problem(study.scene, {spec});
      if (p.empty()) continue;
      if (i == 0 && about_the_key(p)) {
        diag.error(v.key_line, v.path + ".key", fmt::format("the scene has no key '{}': {}", v.key, p));
        break;
      }
      diag.error(line_of(*v.values[i], v.values_line), fmt::format("{}.values[{}]", v.path, i),
                 fmt::format("the scene refuses {}: {}", spec, p));
    }
  }
  diag.throw_if_any();

  if (explicit_cases.empty()) {  // the grid; of no vary table, one case: the scene as it is
    std::size_t n = 1;
    for (const Vary& v : vary) {
      study.keys.push_back(v.key);
      n *= v.values.size();
      if (n > kMaxCases) {
        st->error("vary", fmt::format("the grid has more than {} cases", kMaxCases));
        diag.throw_if_any();
      }
    }
    std::vector<std::size_t> at(vary.size(), 0);
    for (std::size_t c = 0; c < n; ++c) {
      StudyCase sc;
      for (std::size_t k = 0; k < vary.size(); ++k) {
        sc.set.emplace_back(vary[k].key, toml_text(*vary[k].values[at[k]]));
        sc.values.push_back(json_value(*vary[k].values[at[k]]));
      }
      study.cases.push_back(std::move(sc));
      for (std::size_t k = vary.size(); k-- > 0;) {  // the last table's values change fastest
        if (++at[k] < vary[k].values.size()) break;
        at[k] = 0;
      }
    }
    if (vary.size() > 1) {
      for (StudyCase& sc : study.cases)
        if (const std::string p = scene_problem(study.scene, sc.overrides()); !p.empty()) {
          std::string which;
          for (const auto& [k, v] : sc.set) which += (which.empty() ? "" : ", ") + k + " = " + v;
          diag.error(st->line(), "study.vary", fmt::format("the scene refuses the case {}: {}", which, p));
        }
    }
  } else {
    for (const Explicit& e : explicit_cases) {
      for (const auto& [k, node] : e.leaves)
        if (std::find(study.keys.begin(), study.keys.end(), k) == study.keys.end()) study.keys.push_back(k);
    }
    for (std::size_t c = 0; c < explicit_cases.size(); ++c) {
      const Explicit& e = explicit_cases[c];
      StudyCase sc;
      for (const std::string& key : study.keys) {
        const auto it = std::find_if(e.leaves.begin(), e.leaves.end(), [&](const auto& l) { return l.first == key; });
        if (it == e.leaves.end()) {
          sc.values.push_back(nullptr);
          continue;
        }
        sc.set.emplace_back(key, toml_text(*it->second));
        sc.values.push_back(json_value(*it->second));
      }
      for (std::size_t o = 0; o < c; ++o)
        if (study.cases[o].set == sc.set) diag.error(e.line, e.path, fmt::format("the same case as study.case[{}]", o));
      const std::string p = scene_problem(study.scene, sc.overrides());
      if (!p.empty()) {
        // At the key whose --set the scene names, else at the case's table.
        int line = e.line;
        std::string key = e.path;
        for (const auto& [k, node] : e.leaves)
          if (p.find("--set " + k + "=") != std::string::npos || p.find("'" + k + "'") != std::string::npos) {
            line = line_of(*node, e.line);
            key = e.path + "." + k;
            break;
          }
        diag.error(line, key, fmt::format("the scene refuses this case: {}", p));
      }
      study.cases.push_back(std::move(sc));
    }
  }
  diag.throw_if_any();
  const int width = std::max<int>(3, static_cast<int>(std::to_string(study.cases.size()).size()));
  for (std::size_t c = 0; c < study.cases.size(); ++c) study.cases[c].id = fmt::format("c{:0{}}", c + 1, width);
  return study;
}

namespace {

/// Every string value of `node` (tables and arrays walked in their order) that names a regular file, relative
/// paths taken from `base`: the files a scene reads (sphere files, lab files).
void named_files(const toml::node& node, const fs::path& base, std::vector<std::pair<std::string, fs::path>>& out) {
  if (const toml::table* t = node.as_table()) {
    for (const auto& [k, v] : *t) named_files(v, base, out);
  } else if (const toml::array* a = node.as_array()) {
    for (const toml::node& v : *a) named_files(v, base, out);
  } else if (const auto* s = node.as_string()) {
    const std::string& name = s->get();
    if (name.empty() || name.size() > 4096) return;
    const fs::path p = fs::path(name).is_absolute() ? fs::path(name) : base / name;
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) out.emplace_back(name, p);
  }
}

void fnv1a(std::uint64_t& h, const std::string& bytes) {
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
}

}  // namespace

std::string scene_hash(const std::string& text, const std::string& path, const std::vector<std::string>& overrides) {
  toml::table root = toml::parse(text, path);
  for (const std::string& o : overrides) detail::apply_override(root, o);
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a, 64 bits
  fnv1a(h, version_line() + "\n" + toml_text(root));
  std::vector<std::pair<std::string, fs::path>> files;  // as the scene names each, and where it is
  named_files(root, fs::path(path).parent_path(), files);
  for (const auto& [name, file] : files) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    fnv1a(h, "\nfile " + name + "\n" + bytes.str());
  }
  return fmt::format("{:016x}", h);
}

}  // namespace pavedem::io
