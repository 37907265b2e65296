#include "fssim/view/csv_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "fssim/model/yaml_util.hpp"
#include "fssim/util/text.hpp"

namespace fssim::view {

namespace {

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// Cells of one line, split at commas, blanks and a trailing CR trimmed. Views into `line`.
void splitLine(const std::string& line, std::vector<std::string>* cells) {
  cells->clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string::npos ? line.size() : comma;
    std::size_t b = start, e = end;
    while (b < e && (line[b] == ' ' || line[b] == '\t')) ++b;
    while (e > b && (line[e - 1] == ' ' || line[e - 1] == '\t' || line[e - 1] == '\r')) --e;
    cells->emplace_back(line, b, e - b);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

bool blank(const std::string& line) { return line.find_first_not_of(" \t\r") == std::string::npos; }

// What each column is: 0 number, 1 text, 2 number or empty.
std::vector<int> columnKinds(const CsvTable& t, const CsvSpec& spec, int header_line) {
  for (const std::string& r : spec.required)
    if (!contains(t.columns, r)) throw InputError(t.source, header_line, r, "missing column");
  std::vector<int> kind(t.columns.size(), 0);
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    if (contains(spec.text, t.columns[c])) kind[c] = 1;
    if (contains(spec.may_be_empty, t.columns[c])) kind[c] = 2;
  }
  return kind;
}

}  // namespace

int CsvTable::find(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

CsvTable parseCsvTable(const std::string& text, const std::string& file, const CsvSpec& spec) {
  CsvTable t;
  t.source = file;
  std::size_t pos = 0;
  int lineno = 0;
  std::string line;
  auto next = [&]() {
    if (pos >= text.size()) return false;
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    line.assign(text, pos, nl - pos);
    pos = nl + 1;
    ++lineno;
    // Header and text cells go into JSON, which holds UTF-8 only: name the line here.
    const std::string bad = utf8Problem(line);
    if (!bad.empty()) throw InputError(file, lineno, "", bad);
    return true;
  };
  std::vector<std::string> cells;
  while (next() && blank(line)) {
  }
  if (blank(line)) throw InputError(file, lineno, "", "empty file (no header row)");
  splitLine(line, &t.columns);
  const int header_line = lineno;
  const std::vector<int> kind = columnKinds(t, spec, header_line);
  t.text.resize(t.columns.size());
  const int col_t = spec.time.empty() ? -1 : t.find(spec.time);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  while (next()) {
    if (blank(line)) continue;
    splitLine(line, &cells);
    if (cells.size() != t.columns.size())
      throw InputError(file, lineno, "",
                       fmt::format("{} cells, the header (line {}) has {}: the file is truncated "
                                   "or malformed",
                                   cells.size(), header_line, t.columns.size()));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string& cell = cells[c];
      if (kind[c] == 1 || (kind[c] == 2 && cell.empty())) {
        if (kind[c] == 1) t.text[c].push_back(cell);
        t.values.push_back(nan);
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !std::isfinite(v))
        throw InputError(file, lineno, t.columns[c],
                         fmt::format("'{}' is not a finite number", cell));
      t.values.push_back(v);
    }
    t.lines.push_back(lineno);
    const int r = t.rows() - 1;
    if (col_t >= 0 && r > 0 && t.at(r, col_t) < t.at(r - 1, col_t))
      throw InputError(
          file, lineno, spec.time,
          fmt::format("time goes backwards ({} after {})", t.at(r, col_t), t.at(r - 1, col_t)));
  }
  if (t.rows() == 0) throw InputError(file, lineno, "", "no rows after the header row");
  return t;
}

}  // namespace fssim::view
