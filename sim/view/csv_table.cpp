#include "fssim/view/csv_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "fssim/model/yaml_util.hpp"
#include "fssim/util/csv.hpp"

namespace fssim::view {

namespace {

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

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
  const fssim::CsvTable csv = parseCsv(text, file);
  CsvTable t;
  t.source = file;
  t.columns = csv.header;
  const std::vector<int> kind = columnKinds(t, spec, csv.header_line);
  t.text.resize(t.columns.size());
  const int col_t = spec.time.empty() ? -1 : t.find(spec.time);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    for (int c = 0; c < csv.cols(); ++c) {
      const std::string& cell = csv.text(r, c);
      const int k = kind[static_cast<std::size_t>(c)];
      if (k == 1 || (k == 2 && cell.empty())) {
        if (k == 1) t.text[static_cast<std::size_t>(c)].push_back(cell);
        t.values.push_back(nan);
        continue;
      }
      t.values.push_back(csv.number(r, c));
    }
    t.lines.push_back(csv.lines[r]);
    const int row = t.rows() - 1;
    if (col_t >= 0 && row > 0 && t.at(row, col_t) < t.at(row - 1, col_t))
      throw InputError(file, csv.lines[r], spec.time,
                       fmt::format("time goes backwards ({} after {})", t.at(row, col_t),
                                   t.at(row - 1, col_t)));
  }
  if (t.rows() == 0) throw InputError(file, csv.header_line, "", "no rows after the header row");
  return t;
}

}  // namespace fssim::view
