#pragma once
/// @file runner.hpp
/// @brief Runs a loaded scenario: MuJoCo model of the scenario's testbed and bearing model, the
/// emulated devices around it (fssim/devices/device_set.hpp), the ground station's 10 Hz
/// command loop, captures, recording, divergence detection; then writes the outputs
/// (outputs.hpp) and carries out the render requests.
///
/// Per physics step k (t = k dt, kept exact by setting d->time = k dt):
/// 1. ground-station tick (every steps_per_tick steps): one velocity command per link
///    (command_plan.hpp) sent through DeviceSet::setVelocityCommand;
/// 2. DeviceSet::beforeStep (firmware ticks, servo loops -> d->ctrl; the disturbances act through
///    the devices' passive-force hook); telemetry emitted this step is recorded and what
///    survives the UDP path is received (the ground station keeps the newest accepted position
///    per link);
/// 3. state row (every state_every steps, and at the end) and due captures, from the state at t;
/// 4. stepAfterForward (physics_step.hpp: mj_step's result, without redoing the position and
///    velocity stages of the forward pass that d already holds), then mj_forward so that devices
///    and recording see current derived quantities;
/// 5. divergence check: non-finite qpos/qvel or any MuJoCo warning counter stops the run,
///    keeping what was recorded (RunResult::complete = false).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "fssim/devices/mocap.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/scenario/state_sampler.hpp"

namespace fssim {

struct RunOptions {
  std::filesystem::path out_dir;  ///< empty: the scenario's outputs.dir
  bool write_files = true;        ///< write the outputs (otherwise results stay in memory)
  bool render = true;             ///< carry out the scenario's render requests (needs files)
  bool progress = true;           ///< progress bar on stderr when it is a terminal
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

  Eigen::Vector3d base_start = Eigen::Vector3d::Zero();  ///< x, y, yaw at t = 0
  Eigen::Vector3d base_end = Eigen::Vector3d::Zero();    ///< x, y, yaw at t_end
  std::vector<devices::Pose2> ee_end;                    ///< true end-effector poses at t_end
  std::vector<std::string> ee_names;
  std::vector<LinkSummary> links;
  Eigen::Matrix<double, 6, 1> momentum_max_abs = Eigen::Matrix<double, 6, 1>::Zero();  ///< P, L
  double com_drift = 0.0;  ///< max |c(t) - c(0)| over the rows [m]

  double wall_seconds = 0.0;  ///< never written to a file
  std::filesystem::path out_dir;
  std::vector<std::filesystem::path> files;
  std::vector<std::string> notices;  ///< e.g. render notices
};

/// Runs `s`. Throws fssim::InputError only for problems found at run time that belong to the
/// input (e.g. a render request); divergence is reported in the result, not thrown.
RunResult runScenario(const Scenario& s, const RunOptions& opt = {});

/// The short stdout summary of a run (base drift, end effectors, peak torques, momentum
/// residual, wall time, real-time factor).
std::string formatSummary(const Scenario& s, const RunResult& r);

}  // namespace fssim
