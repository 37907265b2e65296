#pragma once
/// @file scenario_section.hpp
/// @brief Top-level scenario sections defined by other parts (e.g. `reactionless:`), plugged
/// into the one scenario loader: no second parse, no editing of the YAML, no change to a
/// Scenario after it is loaded.
///
/// The loader reads the core keys first (testbed with overrides, bearing, integrator,
/// timestep, seed, devices, ground station, initial state, the `commands:` list), then calls
/// the parser of every registered section present in the file with what it read so far, then
/// settles the duration (the file's, else the longest a section asks for), finishes the
/// command plan with the sections' segments, and reads captures, outputs and renders.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"

namespace fssim {

/// What a section parser sees.
struct SectionInput {
  /// The scenario read so far: name, testbed, bearing, integrator, timestep, seed, devices,
  /// ground_rate_hz, steps_per_tick, q_initial, base_initial and the file's `commands:`
  /// (ScenarioCommand list). Its plan, duration, captures and outputs are not set yet.
  const Scenario& draft;
  std::optional<double> duration;  ///< the file's `duration`, when given
};

/// What a section adds to the scenario.
struct SectionOutput {
  std::shared_ptr<const ScenarioSectionData> data;  ///< kept in Scenario::sections[key]
  /// Open-loop segments and the commands they belong to (VelocitySegment::command counts from
  /// 0 within `commands`; the loader renumbers them after the file's own commands).
  std::vector<VelocitySegment> segments;
  std::vector<ScenarioCommand> commands;
  double min_duration = 0.0;      ///< the file's duration must be at least this [s]
  std::string min_duration_why;   ///< ... because (for the message)
  double default_duration = 0.0;  ///< used when the file gives none (0: the file must give one)
  std::filesystem::path output_subdir;  ///< outputs go to <outputs.dir>/<subdir> (empty: none)
};

/// A section parser. `n` is the section's node, `ctx` its context (file and key). Throws
/// InputError for bad input.
using SectionParser =
    std::function<SectionOutput(const YAML::Node& n, const YamlCtx& ctx, const SectionInput& in)>;

/// A registered section: its key, the top-level keys it may not appear with, its parser.
struct SectionSpec {
  std::string key;
  std::vector<std::string> excludes;  ///< e.g. {"commands"}
  std::string excludes_why;           ///< why, for the message
  SectionParser parse;
};

/// Registers (or replaces) the section `spec.key`. Thread-safe; normally done once at start-up
/// (registerBuiltinSections() in fssim/simulation/simulation.hpp registers every part's).
void registerScenarioSection(SectionSpec spec);

/// The registered sections, sorted by key.
std::vector<SectionSpec> scenarioSections();

}  // namespace fssim
