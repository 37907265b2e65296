#include "fssim/util/csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <limits>
#include <set>

#include "fssim/util/atomic_file.hpp"
#include "fssim/util/error.hpp"
#include "fssim/util/text.hpp"

namespace fssim {

namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// [b, e) of `s` without leading and trailing blanks.
std::string trimmed(const std::string& s, std::size_t b, std::size_t e) {
  while (b < e && isBlank(s[b])) ++b;
  while (e > b && isBlank(s[e - 1])) --e;
  return s.substr(b, e - b);
}

void splitCells(const std::string& line, std::vector<std::string>& cells) {
  cells.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string::npos ? line.size() : comma;
    cells.push_back(trimmed(line, start, end));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

void checkHeader(const CsvTable& t) {
  std::set<std::string> seen;
  for (const std::string& h : t.header) {
    if (h.empty()) throw InputError(t.file, t.header_line, "", "empty column name in the header");
    if (!seen.insert(h).second)
      throw InputError(t.file, t.header_line, h, "column appears twice in the header");
  }
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// What each column is: 0 number, 1 text, 2 number or empty.
std::vector<int> columnKinds(const CsvTable& t, const CsvSpec& spec) {
  for (const std::string& r : spec.required) t.require(r);
  std::vector<int> kind(t.header.size(), 0);
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    if (contains(spec.text, t.header[c])) kind[c] = 1;
    if (contains(spec.may_be_empty, t.header[c])) kind[c] = 2;
  }
  return kind;
}

// Numbers of row r into t.values, strings of its text columns into t.texts.
void typeRow(CsvTable& t, std::size_t r, const std::vector<int>& kind) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int c = 0; c < t.cols(); ++c) {
    const std::string& cell = t.rows[r][static_cast<std::size_t>(c)];
    const int k = kind[static_cast<std::size_t>(c)];
    if (k == 1) t.texts[static_cast<std::size_t>(c)].push_back(cell);
    t.values.push_back(k == 1 || (k == 2 && cell.empty()) ? nan : t.number(r, c));
  }
}

// Converts t's cells to numbers (the spec's rules) and releases the cells.
void typeColumns(CsvTable& t, const CsvSpec& spec) {
  const std::vector<int> kind = columnKinds(t, spec);
  t.texts.assign(t.header.size(), {});
  t.values.reserve(t.rows.size() * t.header.size());
  const int col_t = spec.time.empty() ? -1 : t.column(spec.time);
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    typeRow(t, r, kind);
    const int row = static_cast<int>(r);
    if (col_t >= 0 && row > 0 && t.at(row, col_t) < t.at(row - 1, col_t))
      throw InputError(t.file, t.lines[r], spec.time,
                       fmt::format("time goes backwards ({} after {})", t.at(row, col_t),
                                   t.at(row - 1, col_t)));
  }
  if (t.rows.empty()) throw InputError(t.file, t.header_line, "", "no rows after the header row");
  std::vector<std::vector<std::string>>().swap(t.rows);
  t.typed = true;
}

}  // namespace

const std::string& CsvTable::text(std::size_t row, int col) const {
  static const std::string kNone;
  if (!typed) return rows[row][static_cast<std::size_t>(col)];
  const std::vector<std::string>& s = texts[static_cast<std::size_t>(col)];
  return s.empty() ? kNone : s[row];
}

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

int CsvTable::require(const std::string& name, const std::string& why) const {
  const int c = column(name);
  if (c < 0) throw InputError(file, header_line, name, why);
  return c;
}

std::string parseNumberCell(const std::string& cell, double& v) {
  if (cell.empty()) return "empty cell, expected a number";
  char* end = nullptr;
  v = std::strtod(cell.c_str(), &end);
  if (*end != '\0') return fmt::format("'{}' is not a number", cell);
  if (!std::isfinite(v)) return fmt::format("'{}' is not a finite number", cell);
  return "";
}

double CsvTable::number(std::size_t row, int col) const {
  double v = 0.0;
  const std::string why = parseNumberCell(text(row, col), v);
  if (!why.empty())
    throw InputError(file, lines[row], header[static_cast<std::size_t>(col)], why);
  return v;
}

CsvTable parseCsv(const std::string& text, const std::string& file) {
  CsvTable t;
  t.file = file;
  std::vector<std::string> cells;
  int lineno = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    const std::string line = trimmed(text, pos, nl);
    pos = nl + 1;
    ++lineno;
    // Cells go into JSON (the viewer's page), which holds UTF-8 only: the line is named here.
    if (const std::string bad = utf8Problem(line); !bad.empty())
      throw InputError(file, lineno, "", bad);
    if (line.empty() || line[0] == '#') continue;
    splitCells(line, cells);
    if (t.header_line == 0) {
      t.header = cells;
      t.header_line = lineno;
      checkHeader(t);
      continue;
    }
    if (cells.size() != t.header.size())
      throw InputError(file, lineno, "",
                       fmt::format("{} cells, the header (line {}) has {}: the file is truncated "
                                   "or malformed",
                                   cells.size(), t.header_line, t.header.size()));
    t.rows.push_back(cells);
    t.lines.push_back(lineno);
  }
  if (t.header_line == 0) throw InputError(file, lineno, "", "empty file (no header row)");
  return t;
}

CsvTable parseCsv(const std::string& text, const std::string& file, const CsvSpec& spec) {
  CsvTable t = parseCsv(text, file);
  typeColumns(t, spec);
  return t;
}

CsvTable readCsv(const std::filesystem::path& path) {
  std::string text;
  try {
    text = readFile(path);
  } catch (const std::exception& e) {
    throw InputError(path.string(), 0, "", e.what(), ErrorKind::Io);
  }
  return parseCsv(text, path.string());
}

}  // namespace fssim
