#pragma once
/// @file scenario_section.hpp
/// @brief Top-level scenario sections defined by other parts (e.g. `reactionless:`), plugged
/// into the one scenario loader: no second parse, no editing of the YAML, no change to a
/// Scenario after it is loaded.
///
/// The sections a load accepts are an explicit set (ScenarioSections) passed to the loader: a
/// file with a section outside the set is refused as having an unknown key, whatever else the
/// program links. The set of every part's sections is built in one place,
/// fssim/sections/builtin_sections.hpp.
///
/// The loader reads the core keys first (testbed with overrides, bearing, integrator,
/// timestep, seed, devices, ground station, initial state, the `commands:` list), then calls
/// the parser of every section of the set present in the file (in key order) with what it read
/// so far, then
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

/// A section: its key, the top-level keys it may not appear with, its parser.
struct SectionSpec {
  std::string key;
  std::vector<std::string> excludes;  ///< e.g. {"commands"}
  std::string excludes_why;           ///< why, for the message
  SectionParser parse;
};

/// The sections one load accepts, sorted by key (the order their parsers run in). Empty: the
/// core keys only. A value, built by whoever loads; nothing process-wide.
class ScenarioSections {
 public:
  ScenarioSections() = default;
  /// Throws std::invalid_argument when two specs share a key.
  ScenarioSections(std::vector<SectionSpec> specs);  // NOLINT(google-explicit-constructor)
  ScenarioSections(std::initializer_list<SectionSpec> specs)
      : ScenarioSections(std::vector<SectionSpec>(specs)) {}

  const std::vector<SectionSpec>& specs() const { return specs_; }
  std::vector<SectionSpec>::const_iterator begin() const { return specs_.begin(); }
  std::vector<SectionSpec>::const_iterator end() const { return specs_.end(); }
  /// The section `key`, or nullptr.
  const SectionSpec* find(const std::string& key) const;

 private:
  std::vector<SectionSpec> specs_;
};

}  // namespace fssim
