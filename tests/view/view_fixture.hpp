#pragma once
// A fresh run folder for the viewer tests: the default scenario, shortened (no renders), written
// by the scenario runner (which renders nothing) into a temporary folder.

#include <filesystem>
#include <string>

#include "fssim/scenario/scenario.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/runner.hpp"
#include "support/paths.hpp"

namespace fssim::test {

/// Runs `scenario` (scenarios/NAME.yaml) for `duration` simulated seconds into `dir`.
inline RunResult writeRun(const std::filesystem::path& dir, double duration,
                          const std::string& scenario = "default") {
  const Scenario s = loadScenario(sourceDir() / "scenarios" / (scenario + ".yaml"));
  RunOptions o;
  o.out_dir = dir;
  o.progress = false;
  o.max_duration = duration;
  return runScenario(s, o);
}

}  // namespace fssim::test
