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
#include "fssim/scenario/scenario.hpp"
#include "fssim/scenario/scenario_section.hpp"
#include "fssim/scenario/state_samples.hpp"

namespace fssim::reactionless {

/// The `reactionless:` map as read.
struct ManeuverSpec {
  Goal goal;
  PlannerOptions planner;
  double start = 0.5;   ///< [s]
  double settle = 1.0;  ///< [s]
  bool naive = true;
  int line = 0;  ///< YAML line of the map
};

/// Reads a `reactionless:` map strictly against `tb` (link names, leaf end effector).
ManeuverSpec parseManeuverSpec(const YAML::Node& n, const YamlCtx& ctx, const Testbed& tb);

/// The plan as open-loop velocity segments, one per link and tick, from `t_start`.
std::vector<VelocitySegment> tickSegments(const Plan& p, double t_start);

/// What the `reactionless:` section keeps in Scenario::sections["reactionless"].
struct ManeuverData : ScenarioSectionData {
  ManeuverSpec spec;
  Plan plan;
  Plan naive_plan;  ///< empty when !spec.naive
};

/// The `reactionless:` section of the scenario loader (scenario_section.hpp): everything else
/// of the file is read by the loader; the plan, made on the planar analytic model from the
/// scenario's start state, becomes the ground station's commands (one segment per link and
/// tick); a file without `duration` runs start + move + settle; outputs go to
/// <outputs.dir>/reactionless. An unreachable goal is an InputError at `reactionless.goal`
/// with the planner's reason. Excludes `commands:`.
SectionSpec section();

/// The section's data of a loaded scenario, or nullptr when it has none.
const ManeuverData* maneuverOf(const Scenario& s);

/// A reactionless scenario: the scenario running the planned move, and the naive one.
struct ManeuverScenario {
  Scenario scenario;  ///< name as in the file; outputs in <dir>/reactionless
  Scenario naive;     ///< name "<name>_naive"; outputs in <dir>/naive (empty when !spec.naive)
  ManeuverSpec spec;
  Plan plan;
  Plan naive_plan;
};

/// Both runs of a loaded reactionless scenario (an InputError when it has no such section).
ManeuverScenario maneuverScenario(const Scenario& s);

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
MoveMetrics measureRun(const Scenario& s, const StateSamples& st, const Plan& plan);

/// Both runs side by side: stdout text and JSON (`reactionless.json`).
std::string formatManeuverSummary(const ManeuverScenario& ms, const MoveMetrics& rl,
                                  const MoveMetrics* naive);
std::string maneuverJson(const ManeuverScenario& ms, const MoveMetrics& rl,
                         const MoveMetrics* naive);

}  // namespace fssim::reactionless
