#pragma once
// Shared by the control tests: shipped scenarios loaded (optionally edited) and run in memory,
// and a loop's figure by name from the run's report.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <string>

#include "fssim/control/control_spec.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/runner.hpp"
#include "support/paths.hpp"

namespace fssim::test {

inline std::filesystem::path scenarioPath(const std::string& name) {
  return sourceDir() / "scenarios" / (name + ".yaml");
}

/// The shipped scenario `name`, its YAML edited by `edit` before loading.
inline Scenario editedScenario(const std::string& name,
                               const std::function<void(YAML::Node&)>& edit = {}) {
  const std::filesystem::path p = scenarioPath(name);
  YAML::Node root = loadYamlFile(p.string());
  if (edit) edit(root);
  return parseScenario(root, p);
}

inline RunResult runInMemory(const Scenario& s, double max_duration = 0.0) {
  RunOptions ro;
  ro.write_files = false;
  ro.progress = false;
  ro.max_duration = max_duration;
  return runScenario(s, ro);
}

/// The report of loop `loop` in run `r` (fails the test when absent).
inline const control::ControllerReport& loopReport(const RunResult& r, const std::string& loop) {
  for (const auto& l : r.control.loops)
    if (l.name == loop) return l;
  ADD_FAILURE() << "no loop " << loop << " in the run's report";
  static const control::ControllerReport none;
  return none;
}

/// Figure `name` of a loop's report (NaN and a failure when absent).
inline double figure(const control::ControllerReport& rep, const std::string& name) {
  for (const auto& [k, v] : rep.figures)
    if (k == name) return v;
  ADD_FAILURE() << "no figure " << name << " in " << rep.name;
  return std::nan("");
}

// Max |q_i(t) - q_ref,i(t)| over the state rows, q_ref the plan's; `moved` the plan's largest
// displacement over the same rows.
inline double jointErrorMax(const Scenario& s, const StateSamples& st, double* moved = nullptr) {
  double e = 0.0, d = 0.0;
  const auto t = st.series("t");
  for (int i = 0; i < s.testbed.numJoints(); ++i) {
    const auto q = st.series("q_" + s.testbed.links[i].name);
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double ref = s.plan.displacement(i, t[k]);
      e = std::max(e, std::abs(q[k] - s.q_initial[i] - ref));
      d = std::max(d, std::abs(ref));
    }
  }
  if (moved != nullptr) *moved = d;
  return e;
}

}  // namespace fssim::test
