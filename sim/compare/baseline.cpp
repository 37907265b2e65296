#include "fssim/compare/baseline.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "fssim/model/yaml_util.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim::compare {

namespace {

// Floor of every tolerance: integration noise of the drift propagation [m or rad].
constexpr double kFloor = 1e-9;
// Relative tolerance of an `equal` quantity.
constexpr double kEqualRel = 1e-6;

Quantity equal(std::string name, double v) {
  return {std::move(name), v, Check::Equal, kEqualRel * std::abs(v) + kFloor};
}
Quantity atMost(std::string name, double v) {
  return {std::move(name), v, Check::AtMost, std::abs(v) + kFloor};
}

void addErrors(std::vector<Quantity>& q, const std::string& prefix, const std::string& pred,
               const ErrorStats& e) {
  const bool shortcut = pred == "frozen";
  const auto add = [&](const char* key, double v) {
    const std::string name = fmt::format("{}{}.{}", prefix, pred, key);
    q.push_back(shortcut ? equal(name, v) : atMost(name, v));
  };
  add("final_pos", e.final_pos);
  add("final_yaw", std::abs(e.final_yaw));
  add("max_pos", e.max_pos);
  add("max_yaw", e.max_yaw);
}

const char* checkName(Check c) { return c == Check::Equal ? "equal" : "at_most"; }

}  // namespace

std::vector<Quantity> quantities(const Comparison& c) {
  std::vector<Quantity> q;
  q.push_back({"t_end", c.t_end, Check::Equal, kFloor});
  q.push_back(equal("sim.drift.x", c.sim_drift.x()));
  q.push_back(equal("sim.drift.y", c.sim_drift.y()));
  q.push_back(equal("sim.drift.yaw", c.sim_drift.z()));
  for (const Track& t : c.tracks) addErrors(q, "", t.name, t.error);
  for (std::size_t i = 0; i < c.maneuvers.size(); ++i) {
    const Maneuver& m = c.maneuvers[i];
    const std::string pre = fmt::format("maneuver[{}].", i);
    q.push_back(equal(pre + "sim_drift.x", m.sim_drift.x()));
    q.push_back(equal(pre + "sim_drift.y", m.sim_drift.y()));
    q.push_back(equal(pre + "sim_drift.yaw", m.sim_drift.z()));
    for (const ManeuverPrediction& p : m.predictions) addErrors(q, pre, p.name, p.error);
  }
  return q;
}

nlohmann::ordered_json baselineJson(const Comparison& c, double max_duration) {
  nlohmann::ordered_json j;
  j["scenario"] = c.scenario;
  j["file"] = c.file;
  j["max_duration"] = max_duration;
  j["note"] = "fssim compare baseline; rewrite with: fssim compare SCENARIO --write-baseline FILE";
  nlohmann::ordered_json maneuvers = nlohmann::ordered_json::array();
  for (const Maneuver& m : c.maneuvers) maneuvers.push_back(m.label);
  j["maneuvers"] = maneuvers;
  nlohmann::ordered_json qs = nlohmann::ordered_json::object();
  for (const Quantity& q : quantities(c))
    qs[q.name] = {{"value", q.value}, {"check", checkName(q.check)}, {"tol", q.tol}};
  j["quantities"] = qs;
  return j;
}

void writeBaseline(const Comparison& c, const std::filesystem::path& path, double max_duration) {
  nlohmann::ordered_json j = baselineJson(c, max_duration);
  j["provenance"] = provenanceJson();
  writeFileAtomic(path, j.dump(2) + "\n");
}

Baseline readBaseline(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::string text;
  try {
    text = readFile(path);
  } catch (const std::exception& e) {
    throw InputError(file, 0, "", e.what());
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(file, 0, "", fmt::format("not valid JSON: {}", e.what()));
  }
  if (!j.is_object() || !j.contains("quantities") || !j["quantities"].is_object())
    throw InputError(file, 0, "quantities", "a baseline needs an object 'quantities'");
  Baseline base;
  if (j.contains("scenario") && j["scenario"].is_string()) base.scenario = j["scenario"];
  if (j.contains("max_duration")) {
    if (!j["max_duration"].is_number() || !(j["max_duration"].get<double>() >= 0))
      throw InputError(file, 0, "max_duration", "expected a non-negative number of seconds");
    base.max_duration = j["max_duration"].get<double>();
  }
  std::vector<Quantity>& out = base.quantities;
  for (const auto& [name, v] : j["quantities"].items()) {
    const std::string key = "quantities." + name;
    if (!v.is_object() || !v.contains("value") || !v.contains("check") || !v.contains("tol") ||
        !v["value"].is_number() || !v["tol"].is_number() || !v["check"].is_string())
      throw InputError(file, 0, key, "expected {value: number, check: equal|at_most, tol: number}");
    Quantity q;
    q.name = name;
    q.value = v["value"].get<double>();
    q.tol = v["tol"].get<double>();
    const std::string check = v["check"].get<std::string>();
    if (check == "equal")
      q.check = Check::Equal;
    else if (check == "at_most")
      q.check = Check::AtMost;
    else
      throw InputError(file, 0, key + ".check",
                       fmt::format("unknown check '{}' (equal, at_most)", check));
    if (!(q.tol >= 0) || !std::isfinite(q.value))
      throw InputError(file, 0, key, "value must be finite and tol non-negative");
    out.push_back(q);
  }
  return base;
}

BaselineCheck checkBaseline(const Comparison& c, const std::vector<Quantity>& base) {
  BaselineCheck res;
  std::map<std::string, double> now;
  for (const Quantity& q : quantities(c)) now[q.name] = q.value;
  std::map<std::string, bool> seen;
  for (const Quantity& b : base) {
    seen[b.name] = true;
    const auto it = now.find(b.name);
    Regression r;
    r.name = b.name;
    r.baseline = b.value;
    r.tol = b.tol;
    if (it == now.end()) {
      r.message = fmt::format(
          "{}: in the baseline ({:.6e}) but not in this run (the scenario's "
          "maneuvers changed? rewrite the baseline)",
          b.name, b.value);
      res.regressions.push_back(r);
      continue;
    }
    ++res.checked;
    r.value = it->second;
    if (b.check == Check::Equal) {
      const double d = std::abs(r.value - b.value);
      if (!(d <= b.tol)) {
        r.excess = d - b.tol;
        r.message = fmt::format("{} = {:.9e}, baseline {:.9e}: off by {:.3e} (tolerance {:.3e})",
                                b.name, r.value, b.value, r.value - b.value, b.tol);
        res.regressions.push_back(r);
      }
    } else if (!(r.value <= b.value + b.tol)) {
      r.excess = r.value - (b.value + b.tol);
      r.message = fmt::format(
          "{} = {:.6e} grew beyond baseline {:.6e} + tolerance {:.3e} (by "
          "{:.3e}, {:.3g}x the baseline)",
          b.name, r.value, b.value, b.tol, r.excess, b.value > 0 ? r.value / b.value : INFINITY);
      res.regressions.push_back(r);
    }
  }
  for (const auto& [name, v] : now) {
    if (seen.count(name)) continue;
    Regression r;
    r.name = name;
    r.value = v;
    r.message = fmt::format(
        "{} = {:.6e} is not in the baseline (the scenario's maneuvers "
        "changed? rewrite the baseline)",
        name, v);
    res.regressions.push_back(r);
  }
  return res;
}

}  // namespace fssim::compare
