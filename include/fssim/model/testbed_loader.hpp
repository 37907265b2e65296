#pragma once
/// @file testbed_loader.hpp
/// @brief Compiles a testbed YAML file (models/*.yaml) into an immutable fssim::Testbed.
/// Every problem is reported as fssim::InputError naming the file, line and key.

#include <yaml-cpp/yaml.h>

#include <string>

#include "fssim/model/testbed.hpp"

namespace fssim {

/// Reads and validates a testbed file.
Testbed loadTestbed(const std::string& path);

/// Builds a testbed from an already parsed document; `file` names it in error messages.
Testbed parseTestbed(const YAML::Node& root, const std::string& file);

/// Parses "ideal" | "contact" | "free".
BearingModel parseBearingModel(const std::string& s);

/// Re-checks the invariants of a testbed built in code (e.g. random trees in tests): masses,
/// inertias (symmetric positive definite, triangle inequality), parent order, unit axes.
/// Throws std::invalid_argument with the offending link.
void validateTestbed(const Testbed& tb);

}  // namespace fssim
