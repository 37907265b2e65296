#pragma once
// Readers of the sweep file's sections, shared by spec.cpp and spec_sections.cpp (private to
// fssim_sweep).
#include <yaml-cpp/yaml.h>

#include <string>

#include "fssim/model/yaml_util.hpp"
#include "fssim/sweep/spec.hpp"

namespace fssim::sweep {

/// A column name: letters, digits and '_', from a letter; not one of the fixed columns.
std::string readColumnName(const YAML::Node& n, const YamlCtx& ctx);

/// `figures:`, `thresholds:` and `slurm:` (their columns must already be parameters or
/// metrics of `s`).
void readFigures(const YAML::Node& n, const YamlCtx& ctx, SweepSpec& s);
void readThresholds(const YAML::Node& n, const YamlCtx& ctx, SweepSpec& s);
void readSlurm(const YAML::Node& n, const YamlCtx& ctx, SweepSpec& s);

}  // namespace fssim::sweep
