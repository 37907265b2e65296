#include "fssim/sweep/figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <system_error>

#include "fssim/sweep/process.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::sweep {

namespace fs = std::filesystem;

namespace {

// Curve colours (12 distinct ones; further curves repeat them dashed).
const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                          "#e377c2", "#17becf", "#bcbd22", "#7f7f7f", "#000000", "#aec7e8"};
constexpr std::size_t kNumColours = sizeof kColours / sizeof kColours[0];

// Relative slack when a `where` value is compared with a numeric column.
constexpr double kWhereTol = 1e-9;

// A string safe inside a gnuplot single-quoted string.
std::string gp(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out;
}

bool passes(const SweepSpec& spec, const FigureSpec& f, const CaseRecord& r) {
  for (const auto& [col, want] : f.where) {
    const int p = spec.parameterIndex(col);
    if (p >= 0 && !want.numeric) {
      if (r.values[static_cast<std::size_t>(p)].text != want.text) return false;
      continue;
    }
    const double v = columnValue(spec, r, col);
    if (!(std::abs(v - want.number) <= kWhereTol * std::max(1.0, std::abs(want.number))))
      return false;
  }
  return true;
}

// A series' value as its legend shows it: words as written, numbers to 4 digits.
std::string seriesLabel(const SweepSpec& spec, const std::string& series, const CaseRecord& r) {
  const int p = spec.parameterIndex(series);
  if (p >= 0 && !r.values[static_cast<std::size_t>(p)].numeric)
    return r.values[static_cast<std::size_t>(p)].text;
  return fmt::format("{:.4g}", columnValue(spec, r, series));
}

}  // namespace

FigureData figureData(const SweepSpec& spec, const FigureSpec& f, const Table& t) {
  std::vector<std::string> cols = {f.x};
  for (const auto& y : f.y) cols.push_back(y);
  if (f.type == FigureSpec::Type::Map) cols.push_back(f.z);
  // Blocks by series value, ordered by the value (numbers numerically).
  std::vector<std::pair<std::string, double>> keys;
  std::map<std::string, std::vector<const CaseRecord*>> rows;
  for (const CaseRecord& r : t.rows) {
    if (!r.ok() || !passes(spec, f, r)) continue;
    const std::string k = f.series.empty() ? "" : seriesLabel(spec, f.series, r);
    if (!rows.count(k))
      keys.emplace_back(k, f.series.empty() ? 0.0 : columnValue(spec, r, f.series));
    rows[k].push_back(&r);
  }
  std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) {
    if (std::isfinite(a.second) && std::isfinite(b.second)) return a.second < b.second;
    return a.first < b.first;
  });
  FigureData d;
  d.text = fmt::format("# {}\n", fmt::join(cols, " "));
  for (const auto& [k, order] : keys) {
    auto& rs = rows[k];
    std::stable_sort(rs.begin(), rs.end(), [&](const CaseRecord* a, const CaseRecord* b) {
      return columnValue(spec, *a, f.x) < columnValue(spec, *b, f.x);
    });
    if (!d.blocks.empty()) d.text += "\n\n";
    d.text += fmt::format("# {}\n", k.empty() ? "all" : f.series + " = " + k);
    for (const CaseRecord* r : rs) {
      for (std::size_t c = 0; c < cols.size(); ++c) {
        const double v = columnValue(spec, *r, cols[c]);
        if (c) d.text += ' ';
        d.text += std::isfinite(v) ? fmt::format("{}", v) : std::string("NaN");
      }
      d.text += "\n";
      ++d.rows;
    }
    d.blocks.push_back(k);
  }
  return d;
}

std::string figureScript(const FigureSpec& f, const FigureData& data) {
  std::string g = fmt::format("# fssim sweep figure: gnuplot {}.gp in this folder\n", f.name);
  g += fmt::format("set terminal pngcairo noenhanced size {},{} font ',10'\n", f.width, f.height);
  g += fmt::format("set output '{}.png.tmp'\n", gp(f.name));
  g += fmt::format("set title '{}'\n", gp(f.title.empty() ? f.name : f.title));
  g += fmt::format("set xlabel '{}'\n", gp(f.x_label.empty() ? f.x : f.x_label));
  const std::string ylabel = f.y_label.empty() ? (f.type == FigureSpec::Type::Map
                                                      ? f.y.front()
                                                      : fmt::format("{}", fmt::join(f.y, ", ")))
                                               : f.y_label;
  g += fmt::format("set ylabel '{}'\n", gp(ylabel));
  g += "set grid\nset key outside right top\nset datafile missing 'NaN'\n";
  if (f.log_x) g += "set logscale x\nset format x '%g'\n";
  if (f.log_y) g += "set logscale y\nset format y '%g'\n";
  const std::string dat = gp(f.name) + ".dat";
  if (f.type == FigureSpec::Type::Map) {
    if (f.log_z) g += "set logscale cb\nset format cb '%g'\n";
    g += fmt::format("set cblabel '{}'\nset palette rgbformulae 33,13,10\n", gp(f.z));
    g += fmt::format("plot '{}' using 1:2:3 with points pt 5 ps 2.5 palette notitle\n", dat);
    g += "set output\n";
    return g;
  }
  const std::string style =
      f.type == FigureSpec::Type::Lines ? "linespoints pt 7 ps 0.6 lw 1.5" : "points pt 7 ps 0.8";
  std::vector<std::string> items;
  for (std::size_t b = 0; b < data.blocks.size(); ++b)
    for (std::size_t y = 0; y < f.y.size(); ++y) {
      std::string title = f.y.size() > 1 ? f.y[y] : std::string();
      if (!data.blocks[b].empty())
        title += fmt::format("{}{} = {}", title.empty() ? "" : ", ", f.series, data.blocks[b]);
      const std::size_t k = items.size();
      items.push_back(fmt::format("'{}' index {} using 1:{} with {} lc rgb '{}' dt {} title '{}'",
                                  dat, b, y + 2, style, kColours[k % kNumColours],
                                  1 + k / kNumColours, gp(title.empty() ? f.y[y] : title)));
    }
  for (double level : f.levels)
    items.push_back(fmt::format("{} with lines dt 2 lw 1 lc rgb '#555555' title '{}'", level,
                                fmt::format("{}", level)));
  if (items.empty()) items.push_back("NaN notitle");  // no data: an empty frame
  g += fmt::format("plot {}\n", fmt::join(items, ", \\\n     "));
  g += "set output\n";
  return g;
}

FigureOutputs writeFigures(const SweepSpec& spec, const Table& t, const fs::path& dir, bool plot) {
  FigureOutputs out;
  if (spec.figures.empty()) return out;
  fs::create_directories(dir);
  for (const FigureSpec& f : spec.figures) {
    const FigureData d = figureData(spec, f, t);
    writeFileAtomic(dir / (f.name + ".dat"), d.text);
    writeFileAtomic(dir / (f.name + ".gp"), figureScript(f, d));
  }
  if (!plot) return out;
  for (const FigureSpec& f : spec.figures) {
    const fs::path tmp = dir / (f.name + ".png.tmp"), png = dir / (f.name + ".png");
    const ProcessResult r = runProcess({"gnuplot", f.name + ".gp"}, dir);
    std::error_code ec;
    if (!r.started) {
      out.notices.push_back("gnuplot not found (Debian package gnuplot-nox): figures skipped");
      fs::remove(tmp, ec);
      return out;
    }
    if (!r.ok() || !fs::exists(tmp)) {
      fs::remove(tmp, ec);
      out.notices.push_back(fmt::format("gnuplot failed on {} ({}): {}", f.name, r.describe(),
                                        r.err.substr(0, r.err.find('\n'))));
      continue;
    }
    fs::rename(tmp, png);
    out.files.push_back(png);
  }
  return out;
}

}  // namespace fssim::sweep
