#include "fssim/sweep/spec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>
#include <stdexcept>

#include "fssim/model/yaml_util.hpp"
#include "fssim/sweep/derived.hpp"
#include "fssim/sweep/param_space.hpp"
#include "fssim/util/data_paths.hpp"
#include "sweep/spec_sections.hpp"

namespace fssim::sweep {

namespace {

const std::vector<std::string> kTopKeys = {"name",      "description", "scenario",   "seed",
                                           "case_seed", "combination", "parameters", "metrics",
                                           "figures",   "thresholds",  "slurm"};
const std::vector<std::string> kParamKeys = {"name", "path", "values", "grid", "random"};
const std::vector<std::string> kMetricSources = {"summary", "compare", "derived", "ratio"};
// Columns every results table has; no parameter or metric may take their names.
const std::vector<std::string> kReserved = {"case", "status", "seed", "reason"};
// Most cases one sweep may have.
constexpr long kMaxCases = 100'000'000;

// A relative scenario is looked up as a scenario's testbed is (fssim/util/data_paths.hpp):
// beside the sweep file and above it, then the data folders.
std::filesystem::path resolveScenario(const std::string& name, const std::filesystem::path& sweep,
                                      const YAML::Node& at, const YamlCtx& ctx) {
  std::vector<std::filesystem::path> tried;
  const auto found = findDataFile(name, sweep, &tried);
  if (found) return std::filesystem::absolute(*found).lexically_normal();
  std::string list;
  for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t.lexically_normal().string();
  ctx.fail(at, fmt::format("scenario file '{}' not found (looked for {})", name, list));
}

}  // namespace

std::string readColumnName(const YAML::Node& n, const YamlCtx& ctx) {
  const std::string s = readString(n, ctx);
  const bool ok = !s.empty() && std::isalpha(static_cast<unsigned char>(s[0])) &&
                  std::all_of(s.begin(), s.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                  });
  if (!ok) ctx.fail(n, fmt::format("'{}': a name is letters, digits and '_', from a letter", s));
  if (std::find(kReserved.begin(), kReserved.end(), s) != kReserved.end())
    ctx.fail(n, fmt::format("'{}' is a column every results table has: pick another name", s));
  return s;
}

namespace {

class Reader {
 public:
  explicit Reader(SweepSpec& s) : s_(s) {}

  std::set<std::string> names;  ///< columns taken so far

  // An entry of `parameters` (or of a group): a parameter, or {zip|product: [entries]}.
  Combination entry(const YAML::Node& n, const YamlCtx& ctx) {
    if (!n.IsMap()) ctx.fail(n, "expected a parameter map or a {zip: [...]} / {product: [...]}");
    if (n["zip"] || n["product"]) {
      const char* op = n["zip"] ? "zip" : "product";
      checkMap(n, ctx, {op});
      return group(n[op], ctx / op, n["zip"] ? Combination::Op::Zip : Combination::Op::Product);
    }
    return parameter(n, ctx);
  }

  Combination group(const YAML::Node& l, const YamlCtx& ctx, Combination::Op op) {
    if (!l.IsSequence() || l.size() == 0) ctx.fail(l, "expected a non-empty list of parameters");
    Combination c;
    c.op = op;
    c.line = YamlCtx::line(l);
    for (std::size_t i = 0; i < l.size(); ++i) c.children.push_back(entry(l[i], ctx[i]));
    if (op == Combination::Op::Zip) {
      const long n0 = combinationSize(c.children.front(), s_.parameters);
      for (std::size_t i = 1; i < c.children.size(); ++i) {
        const long ni = combinationSize(c.children[i], s_.parameters);
        if (ni != n0)
          ctx[i].fail(l[i], fmt::format("a zip takes entries of one count: the first has {} "
                                        "value(s), this one {}",
                                        n0, ni));
      }
    }
    return c;
  }

 private:
  Combination parameter(const YAML::Node& n, const YamlCtx& ctx) {
    checkMap(n, ctx, kParamKeys, {"name", "path"});
    Parameter p;
    p.name = readColumnName(n["name"], ctx / "name");
    p.line = YamlCtx::line(n);
    if (!names.insert(p.name).second)
      (ctx / "name").fail(n["name"], fmt::format("a second column called '{}'", p.name));
    const YAML::Node pn = n["path"];
    const YamlCtx pc = ctx / "path";
    if (pn.IsSequence()) {
      if (pn.size() == 0) pc.fail(pn, "expected a path or a non-empty list of paths");
      for (std::size_t i = 0; i < pn.size(); ++i)
        p.paths.push_back(parseParamPath(readString(pn[i], pc[i]), pn[i], pc[i]));
    } else {
      p.paths.push_back(parseParamPath(readString(pn, pc), pn, pc));
    }
    for (const ParamPath& path : p.paths) {
      if (!paths_.insert(path.text).second)
        pc.fail(pn, fmt::format("'{}' is set by another parameter already", path.text));
      if (path.root == ParamPath::Root::Scenario && path.steps.front().key == "testbed")
        pc.fail(pn, fmt::format("'{}': sweep the testbed through 'testbed.<key>' paths (they "
                                "become the scenario's testbed overrides)",
                                path.text));
    }
    p.values = expandValues(n, ctx, s_.seed, p.name);
    s_.parameters.push_back(std::move(p));
    Combination leaf;
    leaf.op = Combination::Op::Leaf;
    leaf.parameter = static_cast<int>(s_.parameters.size()) - 1;
    leaf.line = YamlCtx::line(n);
    return leaf;
  }

  SweepSpec& s_;
  std::set<std::string> paths_;
};

MetricSpec readMetric(const YAML::Node& n, const YamlCtx& ctx, const SweepSpec& s) {
  checkMap(n, ctx, {"name", "summary", "compare", "derived", "ratio", "maneuver", "abs"}, {"name"});
  MetricSpec m;
  m.name = readColumnName(n["name"], ctx / "name");
  m.line = YamlCtx::line(n);
  int given = 0;
  for (const auto& k : kMetricSources) given += n[k] ? 1 : 0;
  if (given != 1) ctx.fail(n, "give exactly one of 'summary', 'compare', 'derived' or 'ratio'");
  if (n["abs"]) m.abs = readBool(n["abs"], ctx / "abs");
  if (n["maneuver"] && !n["derived"])
    (ctx / "maneuver").fail(n["maneuver"], "'maneuver' goes with a per-maneuver 'derived' value");
  if (n["summary"] || n["compare"]) {
    const char* key = n["summary"] ? "summary" : "compare";
    m.source = n["summary"] ? MetricSpec::Source::Summary : MetricSpec::Source::Compare;
    m.path = readString(n[key], ctx / key);
    try {
      parseKeyPath(m.path);
    } catch (const std::invalid_argument& e) {
      (ctx / key).fail(n[key], fmt::format("JSON path '{}': {}", m.path, e.what()));
    }
  } else if (n["derived"]) {
    m.source = MetricSpec::Source::Derived;
    m.path = readChoice(n["derived"], ctx / "derived", derivedNames());
    if (n["maneuver"]) {
      if (!derivedPerManeuver(m.path))
        (ctx / "maneuver").fail(n["maneuver"], fmt::format("'{}' is not per maneuver", m.path));
      m.maneuver = readInt(n["maneuver"], ctx / "maneuver");
      if (m.maneuver < 0) (ctx / "maneuver").fail(n["maneuver"], "a maneuver index is >= 0");
    }
  } else {
    m.source = MetricSpec::Source::Ratio;
    const YAML::Node r = n["ratio"];
    const YamlCtx rc = ctx / "ratio";
    if (!r.IsSequence() || r.size() != 2) rc.fail(r, "expected [numerator, denominator] columns");
    m.num = readString(r[0], rc[0]);
    m.den = readString(r[1], rc[1]);
    // Earlier metrics or parameters only: no cycles.
    for (std::size_t k = 0; k < 2; ++k) {
      const std::string& c = k == 0 ? m.num : m.den;
      if (s.metricIndex(c) < 0 && s.parameterIndex(c) < 0) {
        std::vector<std::string> known;
        for (const auto& p : s.parameters) known.push_back(p.name);
        for (const auto& q : s.metrics) known.push_back(q.name);
        const std::string hint = closestMatch(c, known);
        rc[k].fail(r[k],
                   fmt::format("no parameter or earlier metric '{}'{}", c,
                               hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
      }
    }
  }
  return m;
}

}  // namespace

long SweepSpec::cases() const { return combinationSize(combination, parameters); }

std::vector<int> SweepSpec::valueIndices(long i) const {
  std::vector<int> out(parameters.size(), 0);
  combinationIndices(combination, parameters, i, out);
  return out;
}

int SweepSpec::parameterIndex(const std::string& n) const {
  for (std::size_t i = 0; i < parameters.size(); ++i)
    if (parameters[i].name == n) return static_cast<int>(i);
  return -1;
}

int SweepSpec::metricIndex(const std::string& n) const {
  for (std::size_t i = 0; i < metrics.size(); ++i)
    if (metrics[i].name == n) return static_cast<int>(i);
  return -1;
}

bool SweepSpec::needsCompare() const {
  return std::any_of(metrics.begin(), metrics.end(),
                     [](const MetricSpec& m) { return m.source == MetricSpec::Source::Compare; });
}

bool SweepSpec::needsEveryStep() const {
  return needsCompare() || std::any_of(metrics.begin(), metrics.end(), [](const MetricSpec& m) {
           return m.source == MetricSpec::Source::Derived && derivedPerManeuver(m.path);
         });
}

uint64_t perCaseSeed(uint64_t sweep_seed, long i) {
  return splitmix64(sweep_seed + static_cast<uint64_t>(i));
}

SweepSpec loadSweep(const std::filesystem::path& path) {
  return parseSweep(loadYamlFile(path.string()), path);
}

SweepSpec parseSweep(const YAML::Node& root, const std::filesystem::path& file) {
  const YamlCtx top{file.string(), ""};
  checkMap(root, top, kTopKeys, {"scenario", "parameters"});
  SweepSpec s;
  s.file = file.string();
  s.name = root["name"] ? readString(root["name"], top / "name") : file.stem().string();
  if (s.name.empty() || s.name.find('/') != std::string::npos)
    (top / "name").fail(root["name"], "a sweep name must be non-empty and contain no '/'");
  s.scenario = resolveScenario(readString(root["scenario"], top / "scenario"), file,
                               root["scenario"], top / "scenario");
  if (root["seed"]) {
    try {
      s.seed = root["seed"].as<uint64_t>();
    } catch (const YAML::Exception&) {
      (top / "seed").fail(root["seed"], "expected a non-negative integer");
    }
  }
  if (root["case_seed"])
    s.per_case_seed =
        readChoice(root["case_seed"], top / "case_seed", {"fixed", "per_case"}) == "per_case";
  const Combination::Op op =
      root["combination"] &&
              readChoice(root["combination"], top / "combination", {"product", "zip"}) == "zip"
          ? Combination::Op::Zip
          : Combination::Op::Product;

  Reader reader(s);
  s.combination = reader.group(root["parameters"], top / "parameters", op);
  // Products multiply: refuse before the count overflows.
  double n = 1.0;
  for (const auto& p : s.parameters) n *= static_cast<double>(p.values.size());
  if (s.cases() > kMaxCases || (op == Combination::Op::Product && n > 2.0 * kMaxCases))
    (top / "parameters").fail(root["parameters"], fmt::format("more than {} cases", kMaxCases));
  for (const auto& p : s.parameters)
    for (const auto& path : p.paths)
      if (s.per_case_seed && path.root == ParamPath::Root::Scenario && path.text == "scenario.seed")
        (top / "case_seed")
            .fail(root["case_seed"],
                  "case_seed: per_case and a parameter on scenario.seed: "
                  "choose one");

  if (const YAML::Node ms = root["metrics"]) {
    const YamlCtx mc = top / "metrics";
    if (!ms.IsSequence()) mc.fail(ms, "expected a list of metrics");
    for (std::size_t i = 0; i < ms.size(); ++i) {
      MetricSpec m = readMetric(ms[i], mc[i], s);
      if (!reader.names.insert(m.name).second)
        (mc[i] / "name").fail(ms[i]["name"], fmt::format("a second column called '{}'", m.name));
      s.metrics.push_back(std::move(m));
    }
  }
  if (root["figures"]) readFigures(root["figures"], top / "figures", s);
  if (root["thresholds"]) readThresholds(root["thresholds"], top / "thresholds", s);
  if (root["slurm"]) readSlurm(root["slurm"], top / "slurm", s);
  return s;
}

}  // namespace fssim::sweep
