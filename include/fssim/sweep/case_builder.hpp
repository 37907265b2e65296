#pragma once
/// @file case_builder.hpp
/// @brief The scenario of each sweep case, made at the YAML level so the scenario and testbed
/// loaders validate it with their normal messages: the base scenario file is read afresh, the
/// case's values are written at their paths, then fssim::parseScenario() reads it.
///
/// - `scenario.<keys>` paths are written into the scenario document (maps created as needed,
///   list elements must exist);
/// - `testbed.<keys>` paths are written into the scenario's `testbed: {file, overrides}`
///   (a plain `testbed: FILE` becomes that form); a path through a list copies the list (from
///   the overrides when they already hold it, else from the testbed file) and changes the one
///   element, since overrides replace lists whole (docs/SCENARIOS.md);
/// - with `case_seed: per_case`, `seed` is set to perCaseSeed(sweep seed, case).
///
/// validatePaths() checks every path before anything runs. A path is unknown (InputError at
/// the path's line in the sweep file, exit 2) when it goes through a value that is not a map
/// or a list, an index past a list's end, a new key next to an existing one it is a likely
/// typo of (did-you-mean from the document's keys), a new link type, or when the loaders,
/// given the parameter's first value, refuse the key as unknown (their did-you-mean, from their
/// own key lists) or refuse a map the path created. A value the loaders refuse at a known key
/// is not a path problem: that case fails and is marked in the results.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/sweep/spec.hpp"

namespace fssim::sweep {

/// An InputError's message without its "FILE:LINE: " (or "FILE: ") prefix: a case's reason.
std::string withoutLocation(const InputError& e);

class CaseBuilder {
 public:
  /// Reads the base scenario (and its testbed file). Throws InputError when it does not load.
  explicit CaseBuilder(const SweepSpec& spec);

  /// Throws InputError for the first unknown parameter path (see above).
  void validatePaths() const;

  /// The scenario seed of case i.
  uint64_t caseSeed(long i) const;
  /// The YAML document of case i (base scenario with the case's values written in).
  YAML::Node caseDocument(long i) const;
  /// The scenario of case i. A value the loaders refuse throws InputError whose message names
  /// the parameter, its value and the loader's reason.
  Scenario caseScenario(long i) const;

  const Scenario& base() const { return base_; }
  /// The files the cases are made from (scenario, testbed), for the sweep fingerprint.
  std::vector<std::filesystem::path> inputFiles() const;

 private:
  /// Writes `v` at `path` into the scenario document `doc`; returns the index of the first
  /// path step it created (-1: none). Throws PathProblem (case_builder.cpp).
  int apply(YAML::Node& doc, const ParamPath& path, const Value& v) const;
  void checkPath(const ParamPath& path, const Value& first) const;

  const SweepSpec& spec_;
  std::string scenario_text_;
  Scenario base_;
  YAML::Node testbed_doc_;  ///< the testbed file as written
};

}  // namespace fssim::sweep
