#include "fssim/view/plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace fssim::view {

namespace {

bool startsWith(const std::string& s, const std::string& p) {
  return s.size() >= p.size() && s.compare(0, p.size(), p) == 0;
}
bool endsWith(const std::string& s, const std::string& p) {
  return s.size() >= p.size() && s.compare(s.size() - p.size(), p.size(), p) == 0;
}

PlotRule rule(std::string id, std::string title, std::string unit, bool shown) {
  PlotRule r;
  r.id = std::move(id);
  r.title = std::move(title);
  r.unit = std::move(unit);
  r.shown = shown;
  return r;
}
PlotRule exact(std::string id, std::string title, std::string unit, std::vector<std::string> names,
               bool shown) {
  PlotRule r = rule(std::move(id), std::move(title), std::move(unit), shown);
  r.exact = std::move(names);
  return r;
}
PlotRule affix(std::string id, std::string title, std::string unit, std::string prefix,
               std::string suffix, bool shown) {
  PlotRule r = rule(std::move(id), std::move(title), std::move(unit), shown);
  r.prefix = std::move(prefix);
  r.suffix = std::move(suffix);
  return r;
}

Plot fromColumns(const CsvTable& t, const std::vector<int>& cols, int col_t) {
  Plot p;
  p.source = t.file;
  p.source_rows = t.numRows();
  p.t.resize(static_cast<std::size_t>(t.numRows()));
  p.y.assign(cols.size(), std::vector<double>(static_cast<std::size_t>(t.numRows())));
  for (int r = 0; r < t.numRows(); ++r) {
    p.t[static_cast<std::size_t>(r)] = t.at(r, col_t);
    for (std::size_t k = 0; k < cols.size(); ++k)
      p.y[k][static_cast<std::size_t>(r)] = t.at(r, cols[k]);
  }
  for (int c : cols) p.labels.push_back(t.header[static_cast<std::size_t>(c)]);
  return p;
}

}  // namespace

bool PlotRule::matches(const std::string& column) const {
  if (!exact.empty()) return std::find(exact.begin(), exact.end(), column) != exact.end();
  return startsWith(column, prefix) && endsWith(column, suffix) &&
         column.size() > prefix.size() + suffix.size();
}

const std::vector<PlotRule>& statePlotRules() {
  static const std::vector<PlotRule> rules = {
      exact("base_xy", "Base position x, y", "m", {"base_x", "base_y"}, true),
      exact("base_yaw", "Base yaw", "rad", {"base_yaw"}, true),
      affix("q", "Joint positions", "rad", "q_", "", true),
      affix("qdot", "Joint velocities", "rad/s", "qdot_", "", true),
      affix("tau", "Joint torques (motor output)", "N m", "tau_", "", true),
      affix("err", "Controller errors", "", "err_", "", true),
      affix("P", "Linear momentum", "kg m/s", "P_", "", true),
      affix("L", "Angular momentum about the system CoM", "kg m^2/s", "L_", "", true),
      exact("base_twist", "Base twist (planar)", "rad/s, m/s", {"base_wz", "base_vx", "base_vy"},
            false),
      affix("com", "System CoM", "m", "com_", "", false),
      exact("base_3d", "Base height, attitude quaternion, out-of-plane twist", "m, 1, rad/s, m/s",
            {"base_z", "base_qw", "base_qx", "base_qy", "base_qz", "base_wx", "base_wy", "base_vz"},
            false),
  };
  return rules;
}

const std::vector<PlotRule>& comparePlotRules() {
  static const std::vector<PlotRule> rules = {
      affix("err_pos", "Predicted - simulated base position, |error|", "m", "", "_err_pos", true),
      affix("err_yaw", "Predicted - simulated base yaw, |error|", "rad", "", "_err_yaw", true),
      affix("x", "Base x: MuJoCo (sim) and predictions", "m", "", "_x", false),
      affix("y", "Base y: MuJoCo (sim) and predictions", "m", "", "_y", false),
      affix("yaw", "Base yaw: MuJoCo (sim) and predictions", "rad", "", "_yaw", false),
  };
  return rules;
}

std::vector<Plot> groupColumns(const CsvTable& table, const std::vector<PlotRule>& rules,
                               const std::string& id_prefix) {
  const int col_t = table.column("t");
  std::vector<std::vector<int>> cols(rules.size() + 1);
  for (int c = 0; c < table.cols(); ++c) {
    if (c == col_t || table.isText(c)) continue;
    std::size_t k = 0;
    while (k < rules.size() && !rules[k].matches(table.header[static_cast<std::size_t>(c)])) ++k;
    cols[k].push_back(c);
  }
  std::vector<Plot> plots;
  for (std::size_t k = 0; k < cols.size(); ++k) {
    if (cols[k].empty()) continue;
    Plot p = fromColumns(table, cols[k], col_t);
    if (k < rules.size()) {
      p.id = id_prefix + rules[k].id;
      p.title = rules[k].title;
      p.unit = rules[k].unit;
      p.shown = rules[k].shown;
    } else {
      p.id = id_prefix + "other";
      p.title = "Other columns of " + table.file;
      p.shown = false;
    }
    plots.push_back(std::move(p));
  }
  return plots;
}

std::vector<Plot> telemetryPlots(const CsvTable& tm, const std::vector<std::string>& named) {
  const int ct = tm.column("t"), cl = tm.column("link"), ca = tm.column("accepted");
  const auto& link = tm.texts[static_cast<std::size_t>(cl)];
  std::vector<std::string> links = named;  // else in order of first appearance
  if (links.empty())
    for (const std::string& l : link)
      if (std::find(links.begin(), links.end(), l) == links.end()) links.push_back(l);
  // One merged time axis (the firmware ticks of all links), a series per link.
  std::map<double, std::size_t> at;
  for (int r = 0; r < tm.numRows(); ++r)
    if (tm.at(r, ca) == 1.0) at.emplace(tm.at(r, ct), 0);
  std::size_t i = 0;
  for (auto& [t, idx] : at) idx = i++;
  const struct {
    const char* column;
    const char* title;
    const char* unit;
  } quantities[] = {{"position", "Telemetry received: joint position", "rad"},
                    {"velocity", "Telemetry received: joint velocity", "rad/s"},
                    {"torque", "Telemetry received: torque sensor", "N m"}};
  std::vector<Plot> plots;
  for (const auto& q : quantities) {
    Plot p;
    p.id = std::string("telemetry_") + q.column;
    p.title = q.title;
    p.unit = q.unit;
    p.source = tm.file;
    p.shown = std::string(q.column) == "torque";
    p.source_rows = tm.numRows();
    for (const auto& [t, idx] : at) p.t.push_back(t);
    p.y.assign(links.size(), std::vector<double>(at.size(), std::nan("")));
    for (const std::string& l : links) p.labels.push_back(l);
    const int cq = tm.column(q.column);
    for (int r = 0; r < tm.numRows(); ++r) {
      if (tm.at(r, ca) != 1.0) continue;
      const auto k = static_cast<std::size_t>(
          std::find(links.begin(), links.end(), link[static_cast<std::size_t>(r)]) - links.begin());
      if (k == links.size()) continue;  // a link not asked for
      p.y[k][at[tm.at(r, ct)]] = tm.at(r, cq);
    }
    plots.push_back(std::move(p));
  }
  return plots;
}

std::vector<int> thinRows(const Plot& p, int max_rows) {
  const int n = static_cast<int>(p.t.size());
  std::vector<int> keep;
  if (n <= max_rows || n < 3) {
    for (int r = 0; r < n; ++r) keep.push_back(r);
    return keep;
  }
  const int per_bucket = 2 * std::max<int>(1, static_cast<int>(p.y.size()));
  const int buckets = std::max(1, (max_rows - 2) / per_bucket);
  keep.push_back(0);
  for (int b = 0; b < buckets; ++b) {
    const int r0 = static_cast<int>(static_cast<long>(n) * b / buckets);
    const int r1 = static_cast<int>(static_cast<long>(n) * (b + 1) / buckets);
    for (const auto& y : p.y) {
      int lo = -1, hi = -1;
      for (int r = r0; r < r1; ++r) {
        const double v = y[static_cast<std::size_t>(r)];
        if (std::isnan(v)) continue;
        if (lo < 0 || v < y[static_cast<std::size_t>(lo)]) lo = r;
        if (hi < 0 || v > y[static_cast<std::size_t>(hi)]) hi = r;
      }
      if (lo >= 0) keep.push_back(lo);
      if (hi >= 0) keep.push_back(hi);
    }
  }
  keep.push_back(n - 1);
  std::sort(keep.begin(), keep.end());
  keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
  return keep;
}

void thin(Plot* p, int max_rows) {
  const std::vector<int> keep = thinRows(*p, max_rows);
  if (keep.size() == p->t.size()) return;
  std::vector<double> t;
  for (int r : keep) t.push_back(p->t[static_cast<std::size_t>(r)]);
  p->t = std::move(t);
  for (auto& y : p->y) {
    std::vector<double> v;
    for (int r : keep) v.push_back(y[static_cast<std::size_t>(r)]);
    y = std::move(v);
  }
}

}  // namespace fssim::view
