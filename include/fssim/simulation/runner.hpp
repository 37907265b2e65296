#pragma once
/// @file runner.hpp
/// @brief Runs a scenario to its end: a loop over the step API (simulation.hpp) with the
/// recorders of `fssim run`: state rows, the telemetry log, captures, the run's figures; the
/// output files are written by outputs.hpp and renders by the render part, both from what was
/// recorded (the runner renders nothing).
///
/// Per physics step k (t = k dt):
/// 1. Simulation::updateDevices (the ground station's tick sends the plan's commands; devices
///    at t; telemetry emitted at t is logged, and marked accepted when it reaches the ground
///    station through the emulated UDP path);
/// 2. a state row (every state_every steps, and at the end) and due captures, from the state
///    at t with the torques that act over [t, t + dt) (the base actuators' and the closed loops'
///    columns appended when present: Simulation::extraColumns);
/// 3. Simulation::integrate, which stops the run on divergence (non-finite state or a MuJoCo
///    warning), keeping what was recorded (RunResult::complete = false).

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fssim/control/report.hpp"
#include "fssim/devices/mocap.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/simulation/state_sampler.hpp"
#include "fssim/simulation/vehicles.hpp"

namespace fssim {

struct RunOptions {
  std::filesystem::path out_dir;  ///< empty: the scenario's outputs.dir
  bool write_files = true;        ///< write the outputs (otherwise results stay in memory)
  bool progress = true;           ///< progress bar on stderr when it is a terminal
  /// > 0: one state row every this many steps instead of the scenario's outputs.state_every.
  int state_every = 0;
  /// > 0: stop after this much simulated time (shortened runs for tests); the summary records
  /// the shortened duration.
  double max_duration = 0.0;
};

/// One telemetry datagram emitted by a link's firmware.
struct TelemetryRecord {
  double t = 0.0;  ///< firmware tick time [s]
  int link = 0;
  float position = 0.0f;  ///< packet fields, as sent (float32)
  float velocity = 0.0f;
  float torque = 0.0f;
  float checksum = 0.0f;
  bool accepted = false;     ///< arrived and passed the checksum at the ground station
  double t_received = -1.0;  ///< when it was received [s]; -1 when it never was
};

/// One capture: motion capture of base and end effectors plus the joint readings.
struct CaptureRecord {
  double t = 0.0;
  std::string label;
  bool at_rest = false;           ///< the rest criteria held (false: timed out / time trigger)
  devices::MocapSample mocap;     ///< VICON poses (with the configured noise)
  std::vector<double> q_reading;  ///< last accepted telemetry position per link [rad]
  std::vector<double> q_true;     ///< simulated joint positions [rad]
};

/// Per-link figures of a run.
struct LinkSummary {
  std::string name;
  double q_end = 0.0;
  double peak_torque = 0.0;  ///< max |tau| over the recorded rows [N m]
  double peak_speed = 0.0;   ///< max |qdot| over the recorded rows [rad/s]
  long packets_sent = 0, packets_accepted = 0, packets_lost = 0, packets_rejected = 0;
  long commands_refused = 0, limit_stops = 0;
};

struct RunResult {
  bool complete = false;
  std::string error;   ///< why the run stopped early
  double t_end = 0.0;  ///< last simulated time [s]
  long steps = 0;      ///< physics steps done
  StateSamples state;
  std::vector<TelemetryRecord> telemetry;
  std::vector<CaptureRecord> captures;
  /// The firmware's joint-limit rule at work (firmware.hpp, CommandEvent): every Refused and
  /// LimitStop event, in time order. Drawn on the renders (render_job.hpp); never in a file;
  /// empty for a streamed recording (RecordSink: the twin renders nothing from it).
  std::vector<devices::CommandEvent> rule_events;
  /// Rows a RecordSink took instead of `state` and `telemetry` (the twin's streamed recording,
  /// run_recorder.hpp): summary.json counts them with the rows kept.
  int64_t streamed_state_rows = 0, streamed_telemetry_rows = 0;

  Eigen::Vector3d base_start = Eigen::Vector3d::Zero();  ///< x, y, yaw at t = 0
  Eigen::Vector3d base_end = Eigen::Vector3d::Zero();    ///< x, y, yaw at t_end
  std::vector<devices::Pose2> ee_end;                    ///< true end-effector poses at t_end
  std::vector<std::string> ee_names;
  std::vector<LinkSummary> links;
  std::optional<CaptureResult> capture;  ///< the scenario's capture (none without one)
  std::vector<VehicleSummary> vehicles;  ///< per testbed vehicle (none without vehicles)
  Eigen::Matrix<double, 6, 1> momentum_max_abs = Eigen::Matrix<double, 6, 1>::Zero();  ///< P, L
  double com_drift = 0.0;  ///< max |c(t) - c(0)| over the rows [m]
  /// MuJoCo warnings raised while this run stepped (mujoco_messages.hpp), and the first one.
  std::size_t mujoco_warnings = 0;
  std::string first_mujoco_warning;
  /// Physics the model does not represent, seen in the recorded rows (the run is "flagged"):
  /// a base air pad's centre beyond the table's edge under the contact bearing model; a joint
  /// past its travel by more than kLimitFlagTol while its firmware made no limit stop.
  std::vector<std::string> physics_flags;
  /// Base actuators and closed loops (empty when the scenario has neither).
  control::RunControlReport control;

  double wall_seconds = 0.0;  ///< simulation only (no file writing, no renders); never in a file
  std::filesystem::path out_dir;
  std::vector<std::filesystem::path> files;
  std::vector<std::string> notices;  ///< e.g. render notices
};

/// Physics steps a run of `s` takes: the scenario's, or fewer for a shortened run
/// (opt.max_duration), at least 1.
long runSteps(const Scenario& s, const RunOptions& opt);

/// Runs `sim` from its current state (normally just opened or reset) to the end of its
/// scenario, recording as the scenario says; writes nothing. Divergence is reported in the
/// result, not thrown. Needs a Simulation opened from a scenario.
RunResult runSimulation(Simulation& sim, const RunOptions& opt = {});

/// Opens `s` (one model compilation), runs it and, when opt.write_files, writes its outputs
/// (outputs.hpp). Throws fssim::InputError for what the compiled model refuses.
RunResult runScenario(const Scenario& s, const RunOptions& opt = {});

/// The short stdout summary of a run (base drift, end effectors, peak torques, momentum
/// residual, wall time, real-time factor).
std::string formatSummary(const Scenario& s, const RunResult& r);

}  // namespace fssim
