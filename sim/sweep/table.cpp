#include "fssim/sweep/table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "fssim/util/atomic_file.hpp"

namespace fssim::sweep {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Most failed cases listed by number in the summary.
constexpr std::size_t kListedFailures = 10;

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }

// Interpolated `report` where y crosses `level` between points a and b.
double interpolate(double xa, double ya, double xb, double yb, double level) {
  if (xa > 0 && xb > 0 && ya > 0 && yb > 0) {
    const double f = (std::log(level) - std::log(ya)) / (std::log(yb) - std::log(ya));
    return std::exp(std::log(xa) + f * (std::log(xb) - std::log(xa)));
  }
  const double f = (level - ya) / (yb - ya);
  return xa + f * (xb - xa);
}

}  // namespace

Table collectTable(const SweepSpec& spec, const SweepDir& dir) {
  Table t;
  const long n = spec.cases();
  t.rows.reserve(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    const auto f = dir.caseFile(i);
    CaseRecord r;
    if (dir.finished(i)) {
      r = parseCaseJson(spec, readFile(f), f.string());
      if (r.index != i)
        throw std::runtime_error(fmt::format("{}: holds case {}", f.string(), r.index));
    } else {
      r.index = i;
      r.status = "missing";
      r.reason = "no record (not run yet, its worker/task died, or its record was set aside: "
                 "logs/set-aside.log)";
      const std::vector<int> idx = spec.valueIndices(i);
      for (std::size_t p = 0; p < spec.parameters.size(); ++p)
        r.values.push_back(spec.parameters[p].values[static_cast<std::size_t>(idx[p])]);
      r.metrics.assign(spec.metrics.size(), kNaN);
    }
    if (r.status == "ok")
      ++t.ok;
    else if (r.status == "diverged")
      ++t.diverged;
    else if (r.status == "crashed")
      ++t.crashed;
    else if (r.status == "missing")
      ++t.missing;
    else
      ++t.failed;
    t.rows.push_back(std::move(r));
  }
  return t;
}

double columnValue(const SweepSpec& spec, const CaseRecord& r, const std::string& name) {
  if (name == "case") return static_cast<double>(r.index);
  if (name == "seed") return static_cast<double>(r.seed);
  const int p = spec.parameterIndex(name);
  if (p >= 0) {
    const Value& v = r.values[static_cast<std::size_t>(p)];
    return v.numeric ? v.number : kNaN;
  }
  const int m = spec.metricIndex(name);
  return m >= 0 ? r.metrics[static_cast<std::size_t>(m)] : kNaN;
}

std::string resultsCsv(const SweepSpec& spec, const Table& t) {
  std::string out = "case,status,seed";
  for (const auto& p : spec.parameters) out += "," + p.name;
  for (const auto& m : spec.metrics) out += "," + m.name;
  out += ",reason\n";
  for (const CaseRecord& r : t.rows) {
    fmt::format_to(std::back_inserter(out), "{},{},", r.index, r.status);
    if (r.status != "missing") out += fmt::format("{}", r.seed);
    for (const Value& v : r.values)
      fmt::format_to(std::back_inserter(out), ",{}", csvField(v.text));
    for (double m : r.metrics) fmt::format_to(std::back_inserter(out), ",{}", number(m));
    fmt::format_to(std::back_inserter(out), ",{}\n", csvField(r.reason));
  }
  return out;
}

std::string resultsJsonl(const SweepSpec& spec, const Table& t) {
  using Json = nlohmann::ordered_json;
  std::string out;
  for (const CaseRecord& r : t.rows) {
    Json j;
    j["case"] = r.index;
    j["status"] = r.status;
    j["seed"] = r.status == "missing" ? Json(nullptr) : Json(r.seed);
    Json p = Json::object();
    for (std::size_t k = 0; k < spec.parameters.size(); ++k)
      p[spec.parameters[k].name] =
          r.values[k].numeric ? Json(r.values[k].number) : Json(r.values[k].text);
    j["parameters"] = p;
    Json m = Json::object();
    for (std::size_t k = 0; k < spec.metrics.size(); ++k)
      m[spec.metrics[k].name] = std::isfinite(r.metrics[k]) ? Json(r.metrics[k]) : Json(nullptr);
    j["metrics"] = m;
    j["reason"] = r.reason.empty() ? Json(nullptr) : Json(r.reason);
    out += j.dump() + "\n";
  }
  return out;
}

std::vector<Crossing> thresholdCrossings(const SweepSpec& spec, const Table& t) {
  std::vector<Crossing> out;
  for (std::size_t ti = 0; ti < spec.thresholds.size(); ++ti) {
    const ThresholdSpec& th = spec.thresholds[ti];
    const std::size_t along = static_cast<std::size_t>(spec.parameterIndex(th.along));
    // Groups: the values of every other parameter, in the order the groups first appear.
    std::map<std::vector<std::string>, std::size_t> index;
    std::vector<std::vector<const CaseRecord*>> groups;
    std::vector<std::vector<Value>> keys;
    for (const CaseRecord& r : t.rows) {
      if (!r.ok()) continue;
      std::vector<std::string> key;
      std::vector<Value> g = r.values;
      g[along] = Value{};
      for (const Value& v : g) key.push_back(v.text);
      const auto [it, fresh] = index.emplace(key, groups.size());
      if (fresh) {
        groups.emplace_back();
        keys.push_back(g);
      }
      groups[it->second].push_back(&r);
    }
    for (std::size_t gi = 0; gi < groups.size(); ++gi) {
      auto& rows = groups[gi];
      std::stable_sort(rows.begin(), rows.end(), [&](const CaseRecord* a, const CaseRecord* b) {
        return columnValue(spec, *a, th.along) < columnValue(spec, *b, th.along);
      });
      for (double level : th.levels) {
        Crossing c{static_cast<int>(ti), level, keys[gi], kNaN, ""};
        std::vector<std::pair<double, double>> xy;  // report, metric
        for (const CaseRecord* r : rows) {
          const double x = columnValue(spec, *r, th.report), y = columnValue(spec, *r, th.metric);
          if (std::isfinite(x) && std::isfinite(y)) xy.emplace_back(x, y);
        }
        for (std::size_t k = 0; k + 1 < xy.size() && !std::isfinite(c.value); ++k) {
          const double da = xy[k].second - level, db = xy[k + 1].second - level;
          if (da == 0) {
            c.value = xy[k].first;
          } else if (db == 0) {
            c.value = xy[k + 1].first;
          } else if ((da < 0) != (db < 0)) {
            c.value =
                interpolate(xy[k].first, xy[k].second, xy[k + 1].first, xy[k + 1].second, level);
          }
        }
        if (!std::isfinite(c.value)) {
          if (xy.empty())
            c.note = "no finished case with both values";
          else if (xy.size() == 1)
            c.note = "one value only";
          else
            c.note = fmt::format("never crosses: {} from {} to {}", th.metric, xy.front().second,
                                 xy.back().second);
        }
        out.push_back(std::move(c));
      }
    }
  }
  return out;
}

std::string thresholdsCsv(const SweepSpec& spec, const std::vector<Crossing>& cs) {
  std::string out = "threshold,along,level";
  for (const auto& p : spec.parameters) out += "," + p.name;
  out += ",report,value,note\n";
  for (const Crossing& c : cs) {
    const ThresholdSpec& th = spec.thresholds[static_cast<std::size_t>(c.threshold)];
    out += fmt::format("{},{},{}", th.name, th.along, number(c.level));
    for (const Value& v : c.group) fmt::format_to(std::back_inserter(out), ",{}", csvField(v.text));
    out += fmt::format(",{},{},{}\n", th.report, number(c.value), csvField(c.note));
  }
  return out;
}

std::string resultsSummary(const SweepSpec& spec, const Table& t, const std::vector<Crossing>& cs) {
  std::string o = fmt::format("  {} case(s): {} ok", t.rows.size(), t.ok);
  if (t.failed) o += fmt::format(", {} failed", t.failed);
  if (t.diverged) o += fmt::format(", {} diverged", t.diverged);
  if (t.crashed) o += fmt::format(", {} crashed", t.crashed);
  if (t.missing) o += fmt::format(", {} missing", t.missing);
  o += "\n";
  if (!spec.metrics.empty() && t.ok > 0) {
    fmt::format_to(std::back_inserter(o), "  {:<24}{:>14}{:>14}{:>14}   (ok cases)\n", "metric",
                   "min", "median", "max");
    for (const auto& m : spec.metrics) {
      std::vector<double> v;
      for (const auto& r : t.rows)
        if (r.ok() && std::isfinite(columnValue(spec, r, m.name)))
          v.push_back(columnValue(spec, r, m.name));
      if (v.empty()) continue;
      std::sort(v.begin(), v.end());
      fmt::format_to(std::back_inserter(o), "  {:<24}{:>14.6g}{:>14.6g}{:>14.6g}\n", m.name,
                     v.front(), v[v.size() / 2], v.back());
    }
  }
  for (std::size_t ti = 0; ti < spec.thresholds.size(); ++ti) {
    const ThresholdSpec& th = spec.thresholds[ti];
    for (double level : th.levels) {
      std::vector<double> v;
      long none = 0;
      for (const Crossing& c : cs) {
        if (c.threshold != static_cast<int>(ti) || c.level != level) continue;
        if (std::isfinite(c.value))
          v.push_back(c.value);
        else
          ++none;
      }
      std::sort(v.begin(), v.end());
      o += fmt::format("  threshold {}: {} = {} along {}: {}", th.name, th.metric, level, th.along,
                       th.report);
      if (v.empty())
        o += " not reached";
      else if (v.size() == 1)
        o += fmt::format(" {:.4g}", v.front());
      else
        o += fmt::format(" {:.4g} .. {:.4g} over {} groups", v.front(), v.back(), v.size());
      if (none) o += fmt::format(" ({} group(s) without a crossing)", none);
      o += "\n";
    }
  }
  std::vector<const CaseRecord*> bad;
  for (const auto& r : t.rows)
    if (!r.ok()) bad.push_back(&r);
  if (!bad.empty()) {
    o += fmt::format("  not ok:");
    for (std::size_t k = 0; k < std::min(bad.size(), kListedFailures); ++k)
      o += fmt::format(" {} ({})", bad[k]->index, bad[k]->status);
    if (bad.size() > kListedFailures)
      o += fmt::format(" and {} more", bad.size() - kListedFailures);
    o += fmt::format("\n  first reason: case {}: {}\n", bad.front()->index, bad.front()->reason);
  }
  return o;
}

std::vector<std::filesystem::path> writeTables(const SweepSpec& spec, const Table& t,
                                               const std::vector<Crossing>& c,
                                               const SweepDir& dir) {
  std::vector<std::filesystem::path> files = {dir.root() / "results.csv",
                                              dir.root() / "results.jsonl"};
  writeFileAtomic(files[0], resultsCsv(spec, t));
  writeFileAtomic(files[1], resultsJsonl(spec, t));
  if (!spec.thresholds.empty()) {
    files.push_back(dir.root() / "thresholds.csv");
    writeFileAtomic(files.back(), thresholdsCsv(spec, c));
  }
  return files;
}

}  // namespace fssim::sweep
