#pragma once
/// @file control_spec.hpp
/// @brief The scenario's `control:` section: the sensors streamed to the controllers and the
/// closed loops that run (each optional), read strictly against the testbed and the scenario
/// (docs/CONTROL.md has the format and the design of every loop).
///
/// ```yaml
/// control:
///   mocap: {rate_hz: 100, latency: 0.01, markers: [base, D]}  # streamed VICON; noise:
///   devices.mocap station_keeping:            # base position and attitude: thruster allocation +
///   the wheel
///     rate_hz: 10               # default: 1 / the thrusters' pwm_period
///     bandwidth: 1.0            # [rad/s] position loop natural frequency (x, y)
///     damping: 0.9
///     yaw_bandwidth: 1.0        # [rad/s]
///     yaw_damping: 0.9
///     estimator_bandwidth: 3    # [rad/s] the mocap pose/velocity observer
///     feedforward: telemetry    # telemetry | none: the arm's reaction (commanded joint rates,
///                               # telemetry configuration, the model)
///     wheel_unload: 0.05        # [1/s] thrusters spin the wheel down above half its speed limit
///     hold: {x: 0, y: 0, yaw_deg: 0}   # default: the base's start pose
///     abort_error: 0.5          # [m] farther from the hold point: the loop failed (divergence)
///     abort_yaw_deg: 90
///   joint_tracking:             # the plan's joint trajectories closed on telemetry (10 Hz)
///     links: [A, B]             # default: every link the plan moves
///     gain: 2.0                 # [1/s]
///     max_speed_deg_s: 30
///     abort_error_deg: 20
///   end_effector:               # resolved-rate through the generalized Jacobian, base free
///     link: D                   # leaf (default: the last leaf)
///     sensor: mocap             # mocap (its marker) | telemetry (joints) + mocap (base)
///     line: {start: 1.0, duration: 20, length: 0.2, direction_deg: 90}  # or to: [dx, dy]
///     gain: 1.0                 # [1/s]
///     settle: 2.0               # [s] held at the end of the line
///     max_speed_deg_s: 10
///     abort_error: 0.05         # [m]
/// ```
///
/// Sensors a loop reads must be fitted: the motion-capture markers under `mocap.markers`
/// (`base`, end-effector leaf links), the links' telemetry (always), the wheel's tachometer
/// (with the wheel). Actuators likewise: station keeping needs thrusters (position) and uses a
/// wheel when fitted. Each problem is an InputError at the key concerned.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "fssim/scenario/scenario.hpp"
#include "fssim/scenario/scenario_section.hpp"

namespace fssim::control {

/// The motion capture streamed to the controllers (devices/mocap_stream.hpp).
struct MocapStreamSpec {
  bool fitted = false;
  double rate_hz = 100.0;
  double latency = 0.01;      ///< [s]
  bool base = false;          ///< base marker tracked
  std::vector<int> ee_links;  ///< leaf links whose end-effector marker is tracked
  bool tracks(int leaf_link) const;
};

struct StationKeepingSpec {
  double rate_hz = 10.0;
  double bandwidth = 1.0, damping = 0.9;          ///< position loop [rad/s], [-]
  double yaw_bandwidth = 1.0, yaw_damping = 0.9;  ///< attitude loop
  double estimator_bandwidth = 3.0;               ///< [rad/s]
  bool feedforward = true;                        ///< the arm's reaction from telemetry
  double wheel_unload = 0.05;                     ///< [1/s]
  double integral_bandwidth = 0.2;                ///< omega_i [rad/s] of the integral; 0: none
  std::optional<Eigen::Vector3d> hold;            ///< x, y [m], yaw [rad]; unset: start pose
  double abort_error = 0.5, abort_yaw = 90.0 * M_PI / 180.0;
  bool use_wheel = false;  ///< a wheel is fitted
  int line = 0;
};

struct JointTrackingSpec {
  std::vector<int> links;  ///< tracked links (the ground station sends them nothing else)
  double gain = 2.0;       ///< [1/s]
  double max_speed = 30.0 * M_PI / 180.0;    ///< [rad/s]
  double abort_error = 20.0 * M_PI / 180.0;  ///< [rad]
  int line = 0;
};

struct EeTrackingSpec {
  int link = -1;             ///< leaf link whose distal point is the end effector
  std::vector<int> links;    ///< the links of its arm (commanded by the loop)
  bool mocap_sensor = true;  ///< false: joints from telemetry, base from mocap, through the model
  double start = 1.0, duration = 20.0, settle = 2.0;  ///< [s]
  Eigen::Vector2d delta = Eigen::Vector2d(0.0, 0.2);  ///< line end minus start, in I [m]
  double gain = 1.0;                                  ///< [1/s]
  double max_speed = 10.0 * M_PI / 180.0;             ///< [rad/s]
  double abort_error = 0.05;                          ///< [m]
  int line = 0;
  int line_line = 0;  ///< line of the `line:` map (feasibility refusals point there)
  // The law (resolved_rate.hpp).
  double damping_max = 0.05;        ///< lambda_max [m/rad]
  double damping_threshold = 0.05;  ///< eps: the damping acts below it [m/rad]
  double null_gain = 0.5;           ///< g_n [1/s]
  std::vector<double> posture;      ///< q_p per arm link [rad]; empty: the start pose
  double posture_weight = 0.1;      ///< w_p [-]
  double limit_weight = 0.01;       ///< w_l [-]
  double manipulability_weight = 0.01;  ///< w_m [rad^2]
  bool hold_base_yaw = false;          ///< the base-attitude task (base_yaw:)
  double base_yaw_gain = 1.0;          ///< [1/s]
  std::optional<double> base_yaw;      ///< held yaw [rad]; unset: the start yaw
  // Feasibility before the run (ee_plan.hpp).
  bool check = true;
  double joint_margin = 2.0 * M_PI / 180.0;  ///< [rad] below the firmware limit
  double speed_margin = 0.8;                 ///< of max_speed, for the law's own rate
  double singular_min = 0.02;                ///< [m/rad] smallest singular value allowed
  double reach_margin = 0.02;                ///< [m] inside the reachable annulus
  double plan_tolerance = 1e-3;              ///< [m] planned end effector off the line
};

/// What the `control:` section keeps in Scenario::sections["control"].
struct ControlSpec : ScenarioSectionData {
  MocapStreamSpec mocap;
  std::optional<StationKeepingSpec> station_keeping;
  std::optional<JointTrackingSpec> joint_tracking;
  std::optional<EeTrackingSpec> end_effector;
  std::string file;  ///< the scenario file, for errors found after loading
  int line = 0;      ///< line of the `control:` map
};

/// Reads a `control:` map against the draft scenario (testbed, timestep, ground station,
/// commands). Throws InputError.
ControlSpec parseControlSpec(const YAML::Node& n, const YamlCtx& ctx, const Scenario& draft);

/// The `control:` section of the scenario loader (scenario_section.hpp).
SectionSpec section();

/// The section's data of a loaded scenario, or nullptr when it has none.
const ControlSpec* controlOf(const Scenario& s);

/// Per link (link order, `n` links), 1 when one of the loops of `spec` commands the link: the
/// ground station's plan sends it nothing (ControlStage::ownsLink, GroundStation::plans).
std::vector<char> loopLinks(const ControlSpec& spec, int n);

}  // namespace fssim::control
