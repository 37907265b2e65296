#pragma once
/// @file csv.hpp
/// @brief fssim's one CSV reader and its table: every CSV input (captures and maneuvers for the
/// calibration, recorded states for renders, a run folder's files for the viewer) is read here.
///
/// Rules: cells are split at commas (no quoting: cells are numbers or simple labels), blanks
/// and a trailing CR trimmed; blank lines and lines starting with '#' are skipped; the first
/// other line is the header (names non-empty, each once); every row has as many cells as the
/// header. Column lookup: column() returns -1 for a missing column, require() throws. Typed
/// reads: number() (a finite number) and text(). Every violation is an fssim::InputError naming
/// the file, the line and the column.
///
/// Typed columns (the viewer's plots, the live feed): parseCsv(text, file, spec) also checks the
/// spec's required columns and its non-decreasing time column and converts every cell to a
/// number: a finite number, except in the spec's text columns (kept as strings, value NaN) and
/// in its may-be-empty columns (an empty cell becomes NaN). A typed table keeps numbers for
/// every column (at()) and strings for its text columns only (text() of a number column is "").

#include <filesystem>
#include <string>
#include <vector>

namespace fssim {

/// What a typed table's columns must be.
struct CsvSpec {
  std::vector<std::string> required;      ///< columns that must be present
  std::vector<std::string> text;          ///< columns kept as strings (values: NaN)
  std::vector<std::string> may_be_empty;  ///< empty cell -> NaN
  std::string time = "t";                 ///< non-decreasing column ("" for none)
};

/// A CSV file as a header and rows of cells, with their 1-based line numbers; once typed
/// (typeColumns), numbers per cell instead of the cells.
struct CsvTable {
  std::string file;                              ///< names the file in messages
  std::vector<std::string> header;               ///< column names, in file order
  std::vector<std::vector<std::string>> rows;    ///< cells, each row header.size() long
  std::vector<int> lines;                        ///< line of each row
  int header_line = 0;

  /// Typed tables only: numRows() x cols() numbers, row-major (NaN in text and empty cells).
  std::vector<double> values;
  /// Typed tables only: per column, its strings when it is a text column, else empty.
  std::vector<std::vector<std::string>> texts;
  bool typed = false;

  int cols() const { return static_cast<int>(header.size()); }
  int numRows() const { return static_cast<int>(lines.size()); }
  /// Typed tables: the number at (row, col).
  double at(int row, int col) const {
    return values[static_cast<std::size_t>(row) * header.size() + static_cast<std::size_t>(col)];
  }
  /// Typed tables: whether `col` is one of the spec's text columns.
  bool isText(int col) const { return !texts[static_cast<std::size_t>(col)].empty(); }
  /// Column index of `name`, or -1.
  int column(const std::string& name) const;
  /// Column index of `name`; InputError at the header line naming the column (`why`: the
  /// message, default "missing column") when there is none.
  int require(const std::string& name, const std::string& why = "missing column") const;
  /// The cell at (row, col) as a finite number; otherwise InputError on the row's line naming
  /// the column: "empty cell, expected a number", "'x' is not a number" or "'x' is not a finite
  /// number".
  double number(std::size_t row, int col) const;
  /// The cell at (row, col) as it stands (trimmed); in a typed table, a text column's string
  /// ("" for a number column).
  const std::string& text(std::size_t row, int col) const;
};

/// Parses CSV text; `file` names it in messages. An empty file (no header row) is an error.
CsvTable parseCsv(const std::string& text, const std::string& file);
/// Parses CSV text into a typed table (see the file's rules); an InputError names the file, the
/// line and the column of a missing required column, a bad cell or time going backwards, and a
/// table without rows.
CsvTable parseCsv(const std::string& text, const std::string& file, const CsvSpec& spec);
/// Reads a CSV file; a missing or unreadable file is an InputError (ErrorKind::Io).
CsvTable readCsv(const std::filesystem::path& path);

/// "'x' is not a number" / "'x' is not a finite number" / "empty cell, expected a number"
/// when `cell` is no finite number; "" when it is one, stored in `v`.
std::string parseNumberCell(const std::string& cell, double& v);

}  // namespace fssim
