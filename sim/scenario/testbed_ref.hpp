#pragma once
// The scenario's `testbed:` key (internal to sim/scenario): a testbed file, or {file, overrides}
// whose overrides are merged into the file's YAML before it is read, so that every testbed check
// applies and an error in an override is blamed on the scenario's own line.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

#include "fssim/model/testbed.hpp"
#include "fssim/model/yaml_util.hpp"

namespace fssim::scenario_detail {

struct ResolvedTestbed {
  Testbed tb;
  std::string file;  ///< the testbed file read
};

/// The testbed file `name` named in `scenario` (fssim/util/data_paths.hpp lookup); an
/// InputError at `at` listing the paths tried when there is none.
std::filesystem::path resolveTestbedFile(const std::string& name,
                                         const std::filesystem::path& scenario,
                                         const YAML::Node& at, const YamlCtx& ctx);

/// Reads the `testbed:` node `n` of `scenario`.
ResolvedTestbed readTestbed(const YAML::Node& n, const YamlCtx& ctx,
                            const std::filesystem::path& scenario);

}  // namespace fssim::scenario_detail
