#pragma once
/// @file run_recorder.hpp
/// @brief The one recorder of a run: every path that runs a scenario (`fssim run` and sweeps
/// through runSimulation, the live twin, Python's fssim.run) records it here, so the same run
/// gives the same rows, columns, captures and summary objects whichever path ran it.
///
/// Called after each Simulation::updateDevices of step k (t = k dt), afterUpdate records:
/// - the telemetry log: every datagram a firmware emitted at t (RunResult::telemetry), marked
///   accepted when it reaches the simulation's ground station through the emulated UDP path
///   (or, with accept_on_arrival false, when the owner says so: markAccepted);
/// - a state row every state_every steps and at the final step: StateSampler's columns
///   (state_sampler.hpp) with the torques acting over [t, t + dt), then the true end-effector
///   pose of every leaf link (eeColumns: after com_z), then the vehicles' pose and twist
///   (vehicleColumns, vehicles.hpp: none without vehicles), then Simulation::extraColumns (base
///   actuators, closed loops); the pad-edge watch looks at each row;
/// - the scenario's captures when due (rest requests wait for the rest criteria; at the final
///   step a waiting one is taken as timed out).
/// finish() adds the run's figures (run_figures.hpp), the vehicles' (RunResult::vehicles), the base
/// actuators' and loops' report (control::makeReport) and the MuJoCo warnings raised while the run
/// stepped.
///
/// Where the rows go: without a RecordSink they are kept in the RunResult (fssim run, sweeps,
/// Python: storage reserved for the expected run, afterUpdate allocates nothing until it is
/// full); with one (the live twin's streamed recording, record_stream.hpp) each row goes to the
/// sink as soon as it is final and only a bounded window is kept. A telemetry record is final
/// once accepted, once it is older than RecorderOptions::accept_horizon (a datagram accepted
/// later is recorded as not accepted), or when the window of the newest records is full; the
/// same rule with or without a sink, so every path records the same bytes. The run's figures
/// (run_figures.hpp: RowFigures) are gathered row by row either way.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "fssim/model/mujoco_messages.hpp"
#include "fssim/simulation/pad_edge_watch.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/simulation/state_sampler.hpp"
#include "fssim/simulation/vehicles.hpp"
#include "fssim/util/record_window.hpp"

namespace fssim {

/// State-row columns of the end effectors, after StateSampler's: per leaf link (link order)
/// `<leaf>_ee_x`, `<leaf>_ee_y` [m], the position of its `<leaf>_ee` site (the tip) in I, and
/// `<leaf>_ee_theta` [rad], the rotation of the site frame's x axis about I z,
/// atan2(R(1,0), R(0,0)) in (-pi, pi] (not unwrapped): the noise-free motion capture (mocap.hpp).
std::vector<std::string> eeColumns(const CompiledModel& cm);

class RowFigures;

/// Where a recorder's final rows go instead of its RunResult (the live twin's files).
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual void stateRow(std::span<const double> row) = 0;
  virtual void telemetryRow(const TelemetryRecord& r) = 0;
  virtual void captureRow(const CaptureRecord& c) = 0;
};

struct RecorderOptions {
  int state_every = 1;      ///< one state row every this many steps (and at the final step)
  long expected_steps = 0;  ///< storage reserved for this many steps (it grows beyond)
  /// true: a telemetry record is accepted when the simulation's ground station receives it
  /// (fssim run); false: only by markAccepted (the twin: when it leaves for the ground station).
  bool accept_on_arrival = true;
  /// [s] simulated: a telemetry record not accepted this long after it was sent is final
  /// (the twin adds its own network's delay and jitter).
  double accept_horizon = 1.0;
  /// Rows go here instead of the RunResult (nullptr: kept); must outlive the recorder.
  RecordSink* sink = nullptr;
};

class RunRecorder {
 public:
  using RowHook = std::function<void(std::span<const double> row)>;

  RunRecorder(const Simulation& sim, const RecorderOptions& o);
  ~RunRecorder();

  /// After Simulation::updateDevices; `final`: the run's last step (a row, due captures).
  void afterUpdate(Simulation& sim, bool final);
  /// Sequence number of the telemetry record of `link` emitted at t_sent (0, 1, ... in
  /// emission order), not yet accepted and not yet final (-1: none).
  int64_t telemetryRecord(int link, double t_sent) const;
  /// Record i was accepted at time t [s] (no effect when it already was, or is final).
  void markAccepted(int64_t i, double t);
  /// Telemetry records still open (not yet final), and the most there can be.
  std::size_t openTelemetry() const { return open_.size(); }
  std::size_t telemetryWindow() const { return open_.capacity(); }

  /// Called with every state row as it is recorded (a live viewer).
  void setRowHook(RowHook hook) { hook_ = std::move(hook); }
  const std::vector<std::string>& columns() const { return r_.state.columns; }
  const RunResult& result() const { return r_; }

  /// Once the run stopped (`error` empty when complete): steps, t_end, figures, the control
  /// report, and the MuJoCo warnings `warnings` counted (the scope the stepping thread held
  /// while it ran the run). Then result() is the whole recording.
  void finish(const Simulation& sim, const std::string& error,
              const MujocoWarningScope& warnings);
  /// The recording, moved out (after finish).
  RunResult release() { return std::move(r_); }

 private:
  void logTelemetry(const Simulation& sim);
  void checkCaptures(Simulation& sim, bool final);
  void closeTelemetry(double t);
  void closeOldest();

  const Scenario& s_;
  RecorderOptions o_;
  StateSampler sampler_;
  devices::Mocap truth_;         ///< noise-free: the end-effector columns
  devices::MocapSample pose_;
  VehicleSampler vehicles_;
  int vehicle_col_ = 0;  ///< first vehicle column of a row
  PadEdgeWatch pads_;
  std::unique_ptr<RowFigures> figures_;
  RecordWindow<TelemetryRecord> open_;  ///< telemetry records not yet final
  std::vector<int64_t> accepted_;       ///< per link, final records accepted
  RunResult r_;
  std::vector<double> row_;
  std::vector<char> taken_;  ///< per capture request
  /// Per capture request, its record sized at construction and filled in place when taken (then
  /// moved into the result, whose capacity is reserved): a capture allocates nothing.
  std::vector<CaptureRecord> pending_;
  std::size_t next_capture_ = 0;
  double rest_since_ = -1.0;
  RowHook hook_;
};

}  // namespace fssim
