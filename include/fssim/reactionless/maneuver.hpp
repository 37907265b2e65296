#pragma once
/// @file maneuver.hpp
/// @brief Reactionless maneuvers as scenarios: the `reactionless:` key of a scenario file, the
/// plan turned into the ground station's 10 Hz CommandPlan, the same scenario with the naive
/// move (straight joint-space interpolation to the planner's final configuration, same ticks)
/// for comparison, and the measurements of both runs. Format: docs/REACTIONLESS.md.
///
/// ```yaml
/// reactionless:
///   goal: {travel: 0.3}          # or {position: [x, y]} (+ theta_deg with >= 6 joints)
///   end_effector: D              # leaf link (default: the last leaf)
///   start: 0.5                   # [s], a whole number of ground-station ticks
///   settle: 1.0                  # [s] simulated after the move
///   duration: 0                  # [s] move duration; 0 = the shortest the limits allow
///   max_speed: 0.2               # [rad/s]
///   max_accel: 0.4               # [rad/s^2]
///   naive: true                  # also run the naive move
/// ```

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

#include "fssim/reactionless/planner.hpp"
#include "fssim/scenario/runner.hpp"
#include "fssim/scenario/scenario.hpp"

namespace fssim::reactionless {

/// The `reactionless:` map as read.
struct ManeuverSpec {
  Goal goal;
  PlannerOptions planner;
  double start = 0.5;   ///< [s]
  double settle = 1.0;  ///< [s]
  bool naive = true;
  int line = 0;         ///< YAML line of the map
};

/// Reads a `reactionless:` map strictly against `tb` (link names, leaf end effector).
ManeuverSpec parseManeuverSpec(const YAML::Node& n, const YamlCtx& ctx, const Testbed& tb);

/// The plan as open-loop velocity segments, one per link and tick, from `t_start`.
std::vector<VelocitySegment> tickSegments(const Plan& p, double t_start);

/// A reactionless scenario: the scenario running the planned move, and the naive one.
struct ManeuverScenario {
  Scenario scenario;  ///< name as in the file; outputs in <dir>/reactionless
  Scenario naive;     ///< name "<name>_naive"; outputs in <dir>/naive (empty when !spec.naive)
  ManeuverSpec spec;
  Plan plan;
  Plan naive_plan;
};

/// Reads a scenario file with a `reactionless:` key: everything else goes through the scenario
/// loader (parseScenario); the plan becomes the scenario's CommandPlan. A `duration` absent from
/// the file becomes start + move + settle. An unreachable goal is an InputError at the
/// `reactionless.goal` key with the planner's reason.
ManeuverScenario loadManeuverScenario(const std::filesystem::path& path);
ManeuverScenario parseManeuverScenario(YAML::Node root, const std::filesystem::path& file);

/// Any shipped scenario file: one with a `reactionless:` key is planned (the planned move, as in
/// loadManeuverScenario), any other is read by loadScenario. Used by `fssim run` and
/// `fssim compare`, so every scenario file runs through the same commands.
Scenario loadAnyScenario(const std::filesystem::path& path);

/// What one run did.
struct MoveMetrics {
  double base_shift_max = 0.0;     ///< max |(x, y) - start| over the recorded rows [m]
  double base_rotation_max = 0.0;  ///< max |yaw - start| [rad]
  double base_shift_end = 0.0;     ///< at the end [m]
  double base_rotation_end = 0.0;  ///< [rad]
  double ee_travel = 0.0;          ///< end-effector path length over the rows [m]
  double ee_error = 0.0;           ///< |end-effector position at the end - goal| [m]
  Eigen::Vector3d ee_end = Eigen::Vector3d::Zero();  ///< x, y, theta at the end
};

/// Measures a run from its state rows (end effector by the analytic model's kinematics).
MoveMetrics measureRun(const Scenario& s, const RunResult& r, const Plan& plan);

/// Both runs side by side: stdout text and JSON (`reactionless.json`).
std::string formatManeuverSummary(const ManeuverScenario& ms, const MoveMetrics& rl,
                                  const MoveMetrics* naive);
std::string maneuverJson(const ManeuverScenario& ms, const MoveMetrics& rl,
                         const MoveMetrics* naive);

}  // namespace fssim::reactionless
