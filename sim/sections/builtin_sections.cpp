#include "fssim/sections/builtin_sections.hpp"

#include "fssim/control/control_spec.hpp"
#include "fssim/reactionless/maneuver.hpp"
#include "fssim/scenario/capture_spec.hpp"
#include "fssim/twin/twin_config.hpp"

namespace fssim {

ScenarioSections builtinSections() {
  return {captureSection(), control::section(), reactionless::section(), twin::section()};
}

Scenario loadScenario(const std::filesystem::path& path) {
  return loadScenario(path, builtinSections());
}

Scenario parseScenario(const YAML::Node& root, const std::filesystem::path& file) {
  return parseScenario(root, file, builtinSections());
}

}  // namespace fssim
