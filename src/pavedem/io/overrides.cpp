// Before parsing and just after: the check of overlong dotted keys, and the --set overrides.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <optional>
#include <sstream>

#include "pavedem/io/readers.hpp"

namespace pavedem::io::detail {

// toml++ 3.3 limits how deep values nest (256) but not dotted keys, and it builds, walks and frees the nested
// tables of a key recursively: `a.a.a...` of some 50000 parts overflows the stack. No scene key has more than a few
// parts (wall.motion.type), so a longer key is refused before the text is parsed. The scan follows TOML just enough
// to find keys: comments and strings are skipped, and a run of bare words or quoted strings joined by dots is one key
// (values have at most two such parts, as in 1.5).

/// The line of the first key of `text` with more than kMaxKeyParts parts, or 0.
int overlong_key_line(const std::string& text) {
  const std::size_t n = text.size();
  int line = 1, parts = 0;
  bool after_dot = false;
  auto bare = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '+'; };
  for (std::size_t i = 0; i < n;) {
    const char c = text[i];
    bool segment = false;
    if (c == ' ' || c == '\t') {
      ++i;
      continue;
    } else if (c == '.') {
      after_dot = true;
      ++i;
      continue;
    } else if (c == '#') {
      while (i < n && text[i] != '\n') ++i;
      continue;
    } else if (c == '"' || c == '\'') {
      const bool basic = c == '"';
      if (text.compare(i, 3, std::string(3, c)) == 0) {  // multi-line string: a value, never a key
        for (i += 3; i < n && text.compare(i, 3, std::string(3, c)) != 0; ++i) {
          if (basic && text[i] == '\\' && i + 1 < n) ++i;
          if (text[i] == '\n') ++line;
        }
        i += 3;
      } else {
        for (++i; i < n && text[i] != c && text[i] != '\n'; ++i)
          if (basic && text[i] == '\\' && i + 1 < n && text[i + 1] != '\n') ++i;
        if (i < n && text[i] == c) ++i;
        segment = true;
      }
    } else if (bare(c)) {
      while (i < n && bare(text[i])) ++i;
      segment = true;
    } else {
      if (c == '\n') ++line;
      ++i;
    }
    parts = segment ? (after_dot ? parts + 1 : 1) : 0;
    after_dot = false;
    if (parts > kMaxKeyParts) return line;
  }
  return 0;
}

void apply_override(toml::table& root, const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("--set '{}': expected key=value, e.g. simulation.duration=0.5", spec));
  const std::string path = spec.substr(0, eq), text = spec.substr(eq + 1);
  if (overlong_key_line(text) || std::count(path.begin(), path.end(), '.') >= kMaxKeyParts)
    throw InputError(fmt::format("--set '{}': a key of more than {} parts", spec.substr(0, 200), kMaxKeyParts));
  toml::node_view<toml::node> value;
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", text}};  // not a TOML value: take it as a string
  }
  // Walk "a.b[2].c", creating tables for missing plain segments.
  toml::table* t = &root;
  std::stringstream ss(path);
  std::string seg;
  std::vector<std::string> segs;
  while (std::getline(ss, seg, '.')) segs.push_back(seg);
  for (std::size_t s = 0; s < segs.size(); ++s) {
    std::string name = segs[s];
    std::optional<std::size_t> index;
    if (auto b = name.find('['); b != std::string::npos) {
      const auto e = name.find(']', b);
      if (e == std::string::npos) throw InputError(fmt::format("--set '{}': unclosed '[' in the key", spec));
      const std::string digits = name.substr(b + 1, e - b - 1);
      // A whole number from 0 (std::stoul alone would take "-1" as the largest index).
      const bool whole = !digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos;
      try {
        if (whole) index = std::stoul(digits);
      } catch (...) {
      }
      if (!index)
        throw InputError(
            fmt::format("--set '{}': '{}' is not an index (0, 1, 2, ... counting from the first)", spec, digits));
      name = name.substr(0, b);
    }
    const bool last = s + 1 == segs.size();
    if (last && !index) {
      t->insert_or_assign(name, *parsed.get("v"));
      return;
    }
    toml::node* n = t->get(name);
    if (index) {
      toml::array* a = n ? n->as_array() : nullptr;
      if (!a || *index >= a->size())
        throw InputError(fmt::format("--set '{}': the scene has no {}[{}]", spec, name, *index));
      if (last) {
        a->replace(a->begin() + static_cast<std::ptrdiff_t>(*index), *parsed.get("v"));
        return;
      }
      t = a->get(*index)->as_table();
      if (!t) throw InputError(fmt::format("--set '{}': {}[{}] is not a table", spec, name, *index));
    } else {
      if (!n) {
        t->insert(name, toml::table{});
        n = t->get(name);
      }
      if (n->is_array_of_tables() && n->as_array()->size() == 1) n = n->as_array()->get(0);
      t = n->as_table();
      if (!t)
        throw InputError(fmt::format("--set '{}': '{}' is not a table (give an index, e.g. {}[0])", spec, name, name));
    }
  }
}

}  // namespace pavedem::io::detail
