#include "fssim/util/csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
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

}  // namespace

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
