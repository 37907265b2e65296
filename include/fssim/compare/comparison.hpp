#pragma once
/// @file comparison.hpp
/// @brief Analytic vs simulated base drift for one scenario run (docs/COMPARE.md).
///
/// The recorded joint trajectory (q, qdot at every physics step, C1 cubic Hermite between
/// them) drives the analytic model's base; its base x, y, yaw are compared with MuJoCo's over
/// time, at every capture and per maneuver. Predictions:
/// - `analytic`: momentum conserved from the simulated initial state, attitude propagated
///   (dyn::DriftPropagator, AttitudeMode::Propagated);
/// - `frozen`: the thesis's shortcut, H0 and H0m evaluated at the base attitude at the start of
///   each maneuver (AttitudeMode::Frozen, restarted at every maneuver start);
/// - `informed` (only when the scenario has bearing/table disturbances): the analytic model told
///   about the same disturbances (dyn::DriftPropagator with the scenario's
///   devices::DisturbanceModel as its external wrenches, compare::DisturbanceWrenches).
/// Planar base (x, y, yaw) for the ideal and contact bearing models, 6-DOF for the free one.
///
/// Whole-run tracks start once at t = 0 from the simulated state. Per maneuver, each prediction
/// is started afresh from the simulated state at the maneuver's start (as a calibration uses
/// before/after captures), so a maneuver's error is its own and not inherited.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/dynamics/dopri5.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/scenario/scenario.hpp"

namespace fssim::compare {

/// Error statistics of one prediction over a time window (prediction minus simulation).
struct ErrorStats {
  double final_x = 0.0;    ///< signed error at the end of the window [m]
  double final_y = 0.0;    ///< [m]
  double final_yaw = 0.0;  ///< [rad], wrapped to (-pi, pi]
  double final_pos = 0.0;  ///< |(final_x, final_y)| [m]
  double max_pos = 0.0;    ///< max over the window of the position error norm [m]
  double max_yaw = 0.0;    ///< max over the window of |yaw error| [rad]
};

/// One prediction over the whole run.
struct Track {
  std::string name;                   ///< analytic | frozen | informed
  std::vector<Eigen::Vector3d> pose;  ///< x, y, yaw at each sample time
  ErrorStats error;
};

/// One prediction over one maneuver (started from the simulated state at the maneuver start).
struct ManeuverPrediction {
  std::string name;
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();  ///< predicted change of x, y, yaw
  ErrorStats error;
};

/// A maneuver: one scenario command, or several whose schedules overlap; its window runs from
/// its start to the next maneuver's start (or the end of the run), settling included.
struct Maneuver {
  std::string label;          ///< e.g. "move B to 30 deg", "step A + step B"
  std::vector<int> commands;  ///< indices into Scenario::commands
  double t0 = 0.0, t1 = 0.0;  ///< window [s]
  Eigen::Vector3d sim_drift = Eigen::Vector3d::Zero();  ///< simulated change of x, y, yaw
  std::vector<ManeuverPrediction> predictions;          ///< same order as Comparison::tracks
};

/// Errors of every prediction at one capture.
struct CaptureComparison {
  double t = 0.0;
  std::string label;
  Eigen::Vector3d sim = Eigen::Vector3d::Zero();  ///< simulated x, y, yaw
  std::vector<Eigen::Vector3d> error;             ///< per track: x, y, yaw error
};

struct Comparison {
  std::string scenario, file, testbed, bearing, integrator;
  double timestep = 0.0;
  double t_end = 0.0;
  bool complete = true;                                 ///< the run reached its duration
  bool disturbances = false;                            ///< bearing/table disturbances were on
  std::vector<double> t;                                ///< sample times [s]
  std::vector<Eigen::Vector3d> sim;                     ///< simulated x, y, yaw
  Eigen::Vector3d sim_drift = Eigen::Vector3d::Zero();  ///< sim at t_end minus at t = 0
  std::vector<Track> tracks;                            ///< analytic, frozen[, informed]
  std::vector<Maneuver> maneuvers;
  std::vector<CaptureComparison> captures;

  /// Index of the track called `name`, or -1.
  int track(const std::string& name) const;
};

struct CompareOptions {
  /// Drift integration tolerances (tighter than any tolerance the comparison is held to).
  dyn::Dopri5Options ode;
};

/// Compares a finished run of `s` with the analytic predictions. The run must have recorded a
/// state row at every physics step (Scenario::outputs.state_every = 1; runForComparison does
/// this). Throws std::invalid_argument when it did not, or has fewer than 2 rows.
Comparison compareRun(const Scenario& s, const RunResult& r, const CompareOptions& opt = {});

/// Runs `s` in MuJoCo for comparison: one state row per physics step, no files, no render.
/// `max_duration` > 0 shortens the run (RunOptions::max_duration).
RunResult runForComparison(const Scenario& s, double max_duration = 0.0, bool progress = false);
/// Same on an opened simulation (whose compiled model a ghost video can then reuse).
RunResult runForComparison(Simulation& sim, double max_duration = 0.0, bool progress = false);

/// Maneuver windows of a scenario's commands over [0, t_end] (see Maneuver).
std::vector<Maneuver> maneuverWindows(const Scenario& s, double t_end);

}  // namespace fssim::compare
