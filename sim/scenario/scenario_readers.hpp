#pragma once
// Readers shared by the scenario loader's files (internal to sim/scenario): quantities given in
// SI or degrees, whole numbers of timesteps, and the small top-level sections (initial state,
// captures, outputs).

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"

namespace fssim::scenario_detail {

inline constexpr double kDeg = M_PI / 180.0;
// Slack on times compared with each other (segment overlap, whole numbers of steps) [s].
inline constexpr double kTimeTol = 1e-9;
// Relative slack on "a whole number of timesteps".
inline constexpr double kStepRatioTol = 1e-6;
// Most physics steps a scenario may ask for (duration / timestep), and most state rows it may
// record (steps / outputs.state_every): a run is refused at load beyond either, rather than
// failing to reserve its recording (std::bad_alloc) or running for days.
inline constexpr long kMaxRunSteps = 100'000'000;
inline constexpr long kMaxStateRows = 2'000'000;

/// A quantity given either in SI under `key` or in degrees under `deg_key`; at most one may
/// appear. nullopt when neither does.
std::optional<double> readEither(const YAML::Node& m, const YamlCtx& ctx, const std::string& key,
                                 const std::string& deg_key);
/// Same, required.
double requireEither(const YAML::Node& m, const YamlCtx& ctx, const std::string& key,
                     const std::string& deg_key);
/// The node given under `key` or `deg_key`, and the scale that turns it into SI (0 if absent).
std::pair<YAML::Node, double> eitherNode(const YAML::Node& m, const YamlCtx& ctx,
                                         const std::string& key, const std::string& deg_key);
/// "12.5 deg".
std::string fmtDeg(double rad);

/// A whole number of `dt` in `span` (at most kMaxRunSteps), else an InputError at `at`.
long wholeSteps(double span, double dt, const YAML::Node& at, const YamlCtx& ctx,
                const std::string& what);

/// `initial:` (joint positions, base pose) into s.q_initial / s.base_initial.
void readInitial(const YAML::Node& n, const YamlCtx& ctx, const Testbed& tb, Scenario& s);
/// `captures:` (needs s.duration).
void readCaptures(const YAML::Node& n, const YamlCtx& ctx, Scenario& s);
/// `outputs:`.
void readOutputs(const YAML::Node& n, const YamlCtx& ctx, Scenario& s);

}  // namespace fssim::scenario_detail
