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
/// "FILE:LINE", "FILE:LINE:COLUMN" for a column > 0, or "FILE" for line 0 (a point not read from the file).
std::string at(const std::string& source, std::size_t line, int column = 0);
/// The 1-based column of `name` in `header`, 0 when it has none.
int column_of(const std::vector<std::string>& header, const std::string& name);

/// A lab file's table of comma-separated cells: the first line that is not blank or a '#' comment is the header,
/// the others are rows. A row whose count of cells is not the header's keeps its problem ("N cells where the header
/// (line H) has M"), which the reader reports in its place among the others.
struct CellTable {
  struct Row {
    std::size_t line = 0;
    std::vector<std::string> cells;
    std::string problem;  ///< empty when the row has the header's count of cells
  };
  std::vector<std::string> header;  ///< empty when the file has no header line
  std::size_t header_line = 0;
  std::vector<Row> rows;
};
CellTable read_cells(const std::string& text);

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
