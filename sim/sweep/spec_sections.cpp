#include "sweep/spec_sections.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "fssim/sweep/param_space.hpp"

namespace fssim::sweep {

namespace {

const std::vector<std::string> kFigureKeys = {"name",    "type",    "x",   "y",      "z",
                                              "series",  "where",   "log", "levels", "title",
                                              "x_label", "y_label", "size"};
// Largest figure side [pixels]: figures are meant to be small.
constexpr int kMaxFigureSide = 4000;

// A column of the results table: a parameter, a metric, or case / seed.
std::string readColumn(const YAML::Node& n, const YamlCtx& ctx, const SweepSpec& s) {
  const std::string c = readString(n, ctx);
  if (c == "case" || c == "seed" || s.parameterIndex(c) >= 0 || s.metricIndex(c) >= 0) return c;
  std::vector<std::string> known = {"case", "seed"};
  for (const auto& p : s.parameters) known.push_back(p.name);
  for (const auto& m : s.metrics) known.push_back(m.name);
  const std::string hint = closestMatch(c, known);
  ctx.fail(n, fmt::format("no parameter or metric '{}'{}", c,
                          hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
}

std::vector<double> readLevels(const YAML::Node& n, const YamlCtx& ctx) {
  if (!n.IsSequence() || n.size() == 0) ctx.fail(n, "expected a non-empty list of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(readDouble(n[i], ctx[i]));
  return out;
}

void readLog(const YAML::Node& n, const YamlCtx& ctx, FigureSpec& f) {
  if (!n.IsSequence()) ctx.fail(n, "expected a list of axes: [x], [x, y], [x, y, z]");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string a = readChoice(n[i], ctx[i], {"x", "y", "z"});
    (a == "x" ? f.log_x : a == "y" ? f.log_y : f.log_z) = true;
  }
}

FigureSpec readFigure(const YAML::Node& n, const YamlCtx& ctx, const SweepSpec& s,
                      std::set<std::string>& names) {
  checkMap(n, ctx, kFigureKeys, {"name", "x", "y"});
  FigureSpec f;
  f.line = YamlCtx::line(n);
  f.name = readColumnName(n["name"], ctx / "name");
  if (!names.insert(f.name).second)
    (ctx / "name").fail(n["name"], fmt::format("a second figure called '{}'", f.name));
  if (n["type"]) {
    const std::string t = readChoice(n["type"], ctx / "type", {"lines", "points", "map"});
    f.type = t == "lines"    ? FigureSpec::Type::Lines
             : t == "points" ? FigureSpec::Type::Points
                             : FigureSpec::Type::Map;
  }
  f.x = readColumn(n["x"], ctx / "x", s);
  const YAML::Node y = n["y"];
  if (y.IsSequence()) {
    if (y.size() == 0) (ctx / "y").fail(y, "expected a column or a non-empty list of columns");
    for (std::size_t i = 0; i < y.size(); ++i) f.y.push_back(readColumn(y[i], (ctx / "y")[i], s));
  } else {
    f.y.push_back(readColumn(y, ctx / "y", s));
  }
  if (f.type == FigureSpec::Type::Map) {
    if (f.y.size() != 1) (ctx / "y").fail(y, "a map takes one y column");
    if (!n["z"]) ctx.fail(n, "a map needs 'z': the column shown as colour");
    f.z = readColumn(n["z"], ctx / "z", s);
  } else if (n["z"]) {
    (ctx / "z").fail(n["z"], "'z' goes with type: map");
  }
  if (n["series"]) {
    if (f.type == FigureSpec::Type::Map) (ctx / "series").fail(n["series"], "a map has no series");
    f.series = readColumn(n["series"], ctx / "series", s);
  }
  if (const YAML::Node w = n["where"]) {
    const YamlCtx wc = ctx / "where";
    if (!w.IsMap()) wc.fail(w, "expected a map of column: value");
    for (const auto& kv : w) {
      const std::string col = readColumn(kv.first, wc, s);
      if (!kv.second.IsScalar()) (wc / col).fail(kv.second, "expected a value");
      f.where.emplace_back(col, scalarValue(kv.second.Scalar()));
    }
  }
  if (n["log"]) readLog(n["log"], ctx / "log", f);
  if (n["levels"]) {
    if (f.type == FigureSpec::Type::Map)
      (ctx / "levels").fail(n["levels"], "levels are lines on a lines/points figure");
    f.levels = readLevels(n["levels"], ctx / "levels");
  }
  if (n["title"]) f.title = readString(n["title"], ctx / "title");
  if (n["x_label"]) f.x_label = readString(n["x_label"], ctx / "x_label");
  if (n["y_label"]) f.y_label = readString(n["y_label"], ctx / "y_label");
  if (const YAML::Node sz = n["size"]) {
    const Eigen::VectorXd v = readVector(sz, ctx / "size", 2);
    if (v.minCoeff() < 100 || v.maxCoeff() > kMaxFigureSide || v != v.array().round().matrix())
      (ctx / "size")
          .fail(sz,
                fmt::format("expected [width, height], whole pixels in 100..{}", kMaxFigureSide));
    f.width = static_cast<int>(v[0]);
    f.height = static_cast<int>(v[1]);
  }
  return f;
}

}  // namespace

void readFigures(const YAML::Node& n, const YamlCtx& ctx, SweepSpec& s) {
  if (!n.IsSequence()) ctx.fail(n, "expected a list of figures");
  std::set<std::string> names;
  for (std::size_t i = 0; i < n.size(); ++i)
    s.figures.push_back(readFigure(n[i], ctx[i], s, names));
}

void readThresholds(const YAML::Node& n, const YamlCtx& ctx, SweepSpec& s) {
  if (!n.IsSequence()) ctx.fail(n, "expected a list of thresholds");
  std::set<std::string> names;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node t = n[i];
    const YamlCtx c = ctx[i];
    checkMap(t, c, {"name", "metric", "along", "report", "levels"},
             {"name", "metric", "along", "levels"});
    ThresholdSpec th;
    th.line = YamlCtx::line(t);
    th.name = readColumnName(t["name"], c / "name");
    if (!names.insert(th.name).second)
      (c / "name").fail(t["name"], fmt::format("a second threshold called '{}'", th.name));
    th.metric = readColumn(t["metric"], c / "metric", s);
    if (s.metricIndex(th.metric) < 0) (c / "metric").fail(t["metric"], "expected a metric");
    th.along = readColumn(t["along"], c / "along", s);
    if (s.parameterIndex(th.along) < 0) (c / "along").fail(t["along"], "expected a parameter");
    th.report = t["report"] ? readColumn(t["report"], c / "report", s) : th.along;
    th.levels = readLevels(t["levels"], c / "levels");
    for (std::size_t k = 0; k < th.levels.size(); ++k)
      if (!(th.levels[k] > 0))
        (c / "levels")[k].fail(t["levels"][k], "levels are positive (log-log interpolation)");
    s.thresholds.push_back(std::move(th));
  }
}

void readSlurm(const YAML::Node& n, const YamlCtx& ctx, SweepSpec& s) {
  checkMap(n, ctx, {"partition", "time", "account", "extra", "cases_per_task"});
  if (n["partition"]) s.slurm.partition = readString(n["partition"], ctx / "partition");
  if (n["time"]) s.slurm.time = readString(n["time"], ctx / "time");
  if (n["account"]) s.slurm.account = readString(n["account"], ctx / "account");
  if (const YAML::Node e = n["extra"]) {
    if (!e.IsSequence()) (ctx / "extra").fail(e, "expected a list of sbatch arguments");
    for (std::size_t i = 0; i < e.size(); ++i)
      s.slurm.extra.push_back(readString(e[i], (ctx / "extra")[i]));
  }
  if (n["cases_per_task"]) {
    const int k = readInt(n["cases_per_task"], ctx / "cases_per_task");
    if (k < 1) (ctx / "cases_per_task").fail(n["cases_per_task"], "must be at least 1");
    s.slurm.cases_per_task = k;
  }
}

}  // namespace fssim::sweep
