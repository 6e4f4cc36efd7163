#include "pavedem/calibration/cells.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "pavedem/core/types.hpp"

namespace pavedem::calibration {

std::string read_text(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the {}", path, what));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t at = 0;
  for (;;) {
    const std::size_t comma = line.find(',', at);
    cells.push_back(trim(line.substr(at, comma == std::string::npos ? std::string::npos : comma - at)));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return cells;
}

std::string at(const std::string& source, std::size_t line, int column) {
  if (!line) return source;
  return column ? fmt::format("{}:{}:{}", source, line, column) : fmt::format("{}:{}", source, line);
}

int column_of(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? 0 : static_cast<int>(it - header.begin()) + 1;
}

CellTable read_cells(const std::string& text) {
  CellTable t;
  std::istringstream lines(text);
  std::size_t line_no = 0;
  for (std::string line; std::getline(lines, line);) {
    ++line_no;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    if (t.header.empty()) {
      t.header = split_cells(s);
      t.header_line = line_no;
      continue;
    }
    CellTable::Row r{line_no, split_cells(s), {}};
    if (r.cells.size() != t.header.size())
      r.problem =
          fmt::format("{} cells where the header (line {}) has {}", r.cells.size(), t.header_line, t.header.size());
    t.rows.push_back(std::move(r));
  }
  return t;
}

bool parse_number(const std::string& cell, double& x) {
  if (cell.empty()) return false;
  const char* b = cell.data() + (cell[0] == '+' ? 1 : 0);
  const char* e = cell.data() + cell.size();
  const auto [ptr, ec] = std::from_chars(b, e, x);
  return ec == std::errc() && ptr == e && std::isfinite(x);
}

void ErrorList::add(std::string message) {
  if (++count_ <= kMaxErrors) listed_.push_back(std::move(message));
}

void ErrorList::throw_if_any() const {
  if (count_ == 0) return;
  std::string msg = fmt::format("{}", fmt::join(listed_, "\n"));
  if (count_ > listed_.size()) msg += fmt::format("\n... and {} more errors", count_ - listed_.size());
  throw InputError(msg);
}

}  // namespace pavedem::calibration
