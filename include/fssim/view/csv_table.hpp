#pragma once
/// @file csv_table.hpp
/// @brief Any of a run folder's CSV files (state.csv, telemetry.csv, compare.csv) as named
/// columns of numbers, validated cell by cell, for the viewer's plots. The 3-D part reads
/// state.csv through fssim/render/state_csv.hpp (poses); this reader keeps every column.
///
/// Rules: a header row, then rows with as many cells as the header. A cell is a finite number,
/// except in the spec's text columns (kept as strings) and in its may-be-empty columns (an empty
/// cell becomes NaN). The spec's time column must be non-decreasing. Every violation is an
/// fssim::InputError naming the file, the line and the column.

#include <cstddef>
#include <string>
#include <vector>

namespace fssim::view {

/// What a file must look like.
struct CsvSpec {
  std::vector<std::string> required;      ///< columns that must be present
  std::vector<std::string> text;          ///< columns kept as strings (values: NaN)
  std::vector<std::string> may_be_empty;  ///< empty cell -> NaN
  std::string time = "t";                 ///< non-decreasing column ("" for none)
};

/// Rows of named columns.
struct CsvTable {
  std::string source;                          ///< file name, for messages
  std::vector<std::string> columns;            ///< header, in file order
  std::vector<double> values;                  ///< rows() x cols(), row-major
  std::vector<std::vector<std::string>> text;  ///< per column: strings (text columns only)
  std::vector<int> lines;                      ///< file line of each row

  int cols() const { return static_cast<int>(columns.size()); }
  int rows() const { return static_cast<int>(lines.size()); }
  double at(int row, int col) const {
    return values[static_cast<std::size_t>(row) * columns.size() + static_cast<std::size_t>(col)];
  }
  /// Index of the column called `name`, -1 when there is none.
  int find(const std::string& name) const;
};

/// Parses CSV text; `file` names it in messages.
CsvTable parseCsvTable(const std::string& text, const std::string& file, const CsvSpec& spec);

}  // namespace fssim::view
