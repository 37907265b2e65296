#pragma once
// Scenario documents for the reactionless tests (tests/reactionless and the `fssim reactionless`
// command's tests in tests/cli).

#include <yaml-cpp/yaml.h>

#include <string>

#include "fssim/model/yaml_util.hpp"
#include "support/paths.hpp"

namespace fssim::test {

// A scenario document from the shipped file with the `reactionless:` map replaced.
inline YAML::Node withManeuver(const std::string& rl_yaml) {
  YAML::Node root = loadYamlFile((sourceDir() / "scenarios" / "reactionless_travel.yaml").string());
  root["reactionless"] = YAML::Load(rl_yaml);
  return root;
}

}  // namespace fssim::test
