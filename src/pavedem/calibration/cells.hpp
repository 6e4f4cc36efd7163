// What the readers of laboratory files (a dynamic-modulus test, a compaction curve) share: the file's text, its
// comma-separated cells and their numbers.
#pragma once

#include <string>
#include <vector>

namespace pavedem::calibration {

/// The whole file; throws InputError "PATH: cannot open the WHAT" when it cannot be read.
std::string read_text(const std::string& path, const char* what);
/// `s` without leading and trailing blanks (space, tab, CR).
std::string trim(const std::string& s);
/// The comma-separated cells of `line`, each trimmed (an empty line is one empty cell).
std::vector<std::string> split_cells(const std::string& line);
/// The cell as a finite number, the whole cell being one (a leading '+' allowed); false otherwise.
bool parse_number(const std::string& cell, double& x);
/// How many errors one message lists; the rest are counted.
inline constexpr std::size_t kMaxErrors = 20;

/// The problems found in one file: the first kMaxErrors listed, the rest counted.
class ErrorList {
 public:
  void add(std::string message);
  bool empty() const { return count_ == 0; }
  /// Throws InputError with every listed problem, a line each ("... and N more errors" for the rest), when there is
  /// one.
  void throw_if_any() const;

 private:
  std::vector<std::string> listed_;
  std::size_t count_ = 0;
};

}  // namespace pavedem::calibration
