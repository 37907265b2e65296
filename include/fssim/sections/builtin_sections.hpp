#pragma once
/// @file builtin_sections.hpp
/// @brief The one place that names every part's scenario sections: `capture:`
/// (fssim/scenario/capture_spec.hpp), `control:`
/// (fssim/control/control_spec.hpp), `reactionless:` (fssim/reactionless/maneuver.hpp) and
/// `twin:` (fssim/twin/twin_config.hpp), and the loader calls with that set. What a load
/// accepts is this set, passed explicitly: it does not depend on what a program links or calls
/// first (nothing is registered).
///
/// Layers: scenario < {reactionless, control, twin config} < sections < simulation.

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "fssim/scenario/scenario.hpp"
#include "fssim/scenario/scenario_section.hpp"

namespace fssim {

/// Every part's sections: capture, control, reactionless, twin (sorted by key).
ScenarioSections builtinSections();

/// loadScenario(path, builtinSections()): a scenario file as fssim's programs read it.
Scenario loadScenario(const std::filesystem::path& path);

/// parseScenario(root, file, builtinSections()).
Scenario parseScenario(const YAML::Node& root, const std::filesystem::path& file);

}  // namespace fssim
