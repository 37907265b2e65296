#pragma once
/// @file simulation.hpp
/// @brief One compiled simulation of the testbed, stepped from outside: the step API that
/// `fssim run`, the live twin, the Python module and sweeps share.
///
/// A Simulation holds one CompiledModel (compiled once, shared with whatever renders or
/// compares the same run), one mjData, the emulated devices (fssim/devices/device_set.hpp)
/// and the ground station (ground_station.hpp). Opened from a scenario it runs the scenario's
/// command plan unless told not to; opened from a testbed it has no plan, and the links move
/// only on the velocity commands sent to them.
///
/// Time is kept exact: after k steps time() = k dt. One step from t_k to t_k+1 is two stages,
/// which step() runs in turn and a recorder may separate to look at the state in between:
/// 1. updateDevices(): at a ground-station tick (every steps_per_tick steps, before the run's
///    last step) the plan's commands go out; then everything due at t_k runs (firmware ticks
///    take the commands sent at or before t_k, servo loops write the motor torques that act
///    over [t_k, t_k+1)); the telemetry the firmwares emitted at t_k and what reached the
///    ground station through the emulated UDP path are listed until the next updateDevices.
/// 2. integrate(): the physics step (bit for bit mj_step, physics_step.hpp), then the gas the
///    base's thrusters spent over it leaves the base body of the run's own model
///    (devices::BaseActuatorSet::spendGas, run_model.hpp), then mj_forward,
///    so that the state, the sites and the momentum read after it are current; a non-finite
///    state or any MuJoCo warning marks the simulation diverged and stops it.
///
/// Deterministic: the same scenario (or options), seed and sequence of calls give the same
/// numbers, bit for bit. reset() returns to the initial state with fresh devices seeded as at
/// the start. No heap allocation in step() (tested).

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fssim/control/control_stage.hpp"
#include "fssim/devices/base_actuator_set.hpp"
#include "fssim/devices/device_set.hpp"
#include "fssim/devices/mocap.hpp"
#include "fssim/devices/telemetry.hpp"
#include "fssim/model/compiled_model.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/capture.hpp"
#include "fssim/simulation/ground_station.hpp"
#include "fssim/simulation/run_model.hpp"

namespace fssim {

/// How a Simulation is opened from a scenario.
struct OpenOptions {
  bool run_plan = true;  ///< the scenario's ground station sends its command plan
  /// Smallest offscreen framebuffer the compiled model must offer for renders of this run [px]
  /// (the scenario's own render requests are always accounted for).
  int min_offwidth = 0, min_offheight = 0;
  /// The run steps its own copy of the mjModel (run_model.hpp) even when runNeedsOwnModel says
  /// it need not (it does whenever that says so).
  bool own_model = false;
  /// A compiled model to share instead of compiling one (another Simulation's modelPtr() of the
  /// same scenario); it must have the scenario's bearing model, integrator and timestep and its
  /// testbed's links and vehicles (std::invalid_argument otherwise). nullptr: compile.
  CompiledModelPtr shared_model;
};

/// A testbed opened without a scenario.
struct TestbedOptions {
  std::optional<BearingModel> bearing;  ///< default: the testbed file's
  Integrator integrator = Integrator::RK4;
  double timestep = 0.0;  ///< [s]; 0 = the testbed's
  uint64_t seed = 0;
  devices::DeviceConfig devices;
  Eigen::VectorXd q_initial;                               ///< [rad], link order; empty = zeros
  Eigen::Vector3d base_initial = Eigen::Vector3d::Zero();  ///< x, y [m], yaw [rad]
  double ground_rate_hz = 0.0;  ///< ground-station loop [Hz]; 0 = the firmware's
};

/// A datagram a link's firmware emitted at its tick (before the UDP path).
struct EmittedTelemetry {
  int link = 0;
  double t_sent = 0.0;        ///< firmware tick [s]
  devices::Datagram bytes{};  ///< the 16 bytes on the wire
};

/// A datagram that reached the ground station and passed the checksum.
struct ReceivedTelemetry {
  int link = 0;
  double t_sent = 0.0;      ///< firmware tick it was sent at [s]
  double t_received = 0.0;  ///< [s]
  devices::Telemetry value;
};

/// Base pose in I: position of the base CoM [m], orientation, and the planar yaw [rad]
/// (atan2 of the base x axis about I z, not unwrapped).
struct BaseState {
  Eigen::Vector3d p_I_B = Eigen::Vector3d::Zero();
  Eigen::Vector4d quat_IB = Eigen::Vector4d(1, 0, 0, 0);  ///< w, x, y, z
  double yaw = 0.0;
  Eigen::Vector3d omega_I = Eigen::Vector3d::Zero();  ///< [rad/s] in I
  Eigen::Vector3d v_I = Eigen::Vector3d::Zero();      ///< CoM velocity [m/s] in I
};

class Simulation {
 public:
  /// Opens `path` (any scenario file, with every part's sections: builtinSections()).
  static std::unique_ptr<Simulation> open(const std::filesystem::path& path,
                                          const OpenOptions& opt = {});
  /// Opens a loaded scenario: compiles its model once and checks the scenario against it (the
  /// MJCF generator's checks, the devices' timestep bound, the render cameras), each problem an
  /// InputError at the scenario key it concerns; then builds the devices and sets the initial
  /// state. Nothing has run when it returns.
  explicit Simulation(std::shared_ptr<const Scenario> scenario, const OpenOptions& opt = {});
  /// A testbed without a scenario: no command plan, no end time.
  Simulation(const Testbed& tb, const TestbedOptions& opt);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // ---- What runs ----------------------------------------------------------------------------
  const Scenario& scenario() const { return *scenario_; }
  const std::shared_ptr<const Scenario>& scenarioPtr() const { return scenario_; }
  const CompiledModel& model() const { return *cm_; }
  const CompiledModelPtr& modelPtr() const { return cm_; }
  /// The model this run steps and reads: its own copy when it has one (run_model.hpp), else
  /// the compiled model's. Everything that steps or samples this run uses this one.
  const mjModel* mj() const { return rm_.get(); }
  /// True when the run steps its own copy of the model.
  bool ownsModel() const { return rm_.owned(); }
  /// The run's own copy, whose fields may change between steps (reset() restores them);
  /// nullptr when the run steps the compiled model.
  mjModel* mutableModel() { return rm_.mutableCopy(); }
  /// The MuJoCo state (forward pass current after every integrate()).
  const mjData* data() const { return d_.get(); }
  int numLinks() const { return cm_->numLinks(); }
  bool runsPlan() const { return run_plan_; }
  /// True when one of the scenario's closed loops (control:) commands link i; they run whether
  /// or not the plan does.
  bool loopCommands(int link) const;

  // ---- Time -----------------------------------------------------------------------------------
  long stepIndex() const { return k_; }                          ///< steps done
  double time() const { return static_cast<double>(k_) * dt_; }  ///< [s]
  double timestep() const { return dt_; }                        ///< [s]
  /// Steps of the scenario (its duration / dt); -1 for a testbed opened without one.
  long totalSteps() const { return total_steps_; }
  bool finished() const { return total_steps_ >= 0 && k_ >= total_steps_; }
  /// Ends the run after `steps` steps instead (a shortened run; never beyond the scenario's
  /// end): no plan command at or after it, and integrate() refuses to go beyond it. Throws
  /// std::invalid_argument for steps < stepIndex() (the run is already past it).
  void endAfter(long steps);

  // ---- Commands -------------------------------------------------------------------------------
  /// The ground station sends `rad_per_s` to `link` now (as a float32 datagram on UDP port
  /// 4097); the firmware takes it at its next tick at or after time(), through the joint-limit
  /// rule and the driver's limits. It always enters the firmware's buffer; at a full buffer the
  /// newest waiting datagram is lost to make room (devices::Arrival says which, by its tag).
  /// `tag` (the caller's, >= 0) comes back in commandEvents() when a tick takes or refuses it.
  /// The closed loops see the float32 sent (Sensors::sent), as for the plan's commands.
  /// Throws std::out_of_range for a bad link, and std::invalid_argument for what the link's
  /// command decoder refuses on the wire: NaN, inf and |rad_per_s| > maxVelocityCommand
  /// (servo_params.hpp; 343.96 rad/s with the defaults).
  devices::Arrival sendVelocityCommand(int link, double rad_per_s, int64_t tag = -1);

  // ---- Stepping ------------------------------------------------------------------------------
  /// updateDevices() then integrate(). Throws fssim::Error (ErrorKind::Diverged) once diverged.
  void step();
  /// Steps until time() >= t (whole steps; never past a scenario's end; stops at a divergence).
  /// Returns the steps done. Throws std::invalid_argument for a non-finite t.
  long advanceTo(double t);
  /// The steps advanceTo(t) would take from here: the first k with k dt >= t (to within 1e-9 s),
  /// at most the scenario's end, minus stepIndex() (0 when t is not ahead). Throws
  /// std::invalid_argument for a non-finite t.
  long stepsTo(double t) const;
  void updateDevices();
  void integrate();
  bool diverged() const { return !error_.empty(); }
  /// Why the simulation stopped ("" while it runs).
  const std::string& error() const { return error_; }
  /// Back to the initial state, devices fresh and seeded as at the start, the run's own model
  /// (if any) back to the compiled model's fields.
  void reset();

  // ---- Reading --------------------------------------------------------------------------------
  BaseState base() const;
  double q(int link) const { return d_->qpos[cm_->index().link_qpos[link]]; }    ///< [rad]
  double qdot(int link) const { return d_->qvel[cm_->index().link_dof[link]]; }  ///< [rad/s]
  /// Motor output torques decided at the last updateDevices (acting until the next) [N m].
  const std::vector<double>& outputTorques() const { return tau_; }
  /// The torque sensor's last reading through the HX711 chain and firmware formula [N m].
  double torqueReading(int link) const { return dev_->torqueReading(link); }
  /// What became of velocity commands in the last updateDevices (the plan's and the loops'
  /// sends, Queued or Dropped; every firmware tick's Taken / Refused / LimitStop with the tag
  /// the command was sent with: firmware.hpp, CommandEvent), in order. Preallocated.
  std::span<const devices::CommandEvent> commandEvents() const { return dev_->events(); }
  /// Telemetry of the last updateDevices.
  std::span<const EmittedTelemetry> emittedTelemetry() const { return emitted_; }
  std::span<const ReceivedTelemetry> receivedTelemetry() const { return received_; }
  /// A motion-capture sample of the current state, with the scenario's mocap noise (each call
  /// draws from the mocap's seeded stream).
  devices::MocapSample captureMocap();
  /// Same, into `out` (reuses its storage: no heap allocation once `out` has been filled once).
  void captureMocap(devices::MocapSample& out);
  /// Total momentum [P; L]: linear [kg m/s] and angular about the system CoM [kg m^2/s], in I
  /// (state_sampler.hpp's definition).
  Eigen::Matrix<double, 6, 1> momentum() const;
  /// System CoM in I [m].
  Eigen::Vector3d centerOfMass() const;
  const GroundStation& groundStation() const { return gs_; }
  devices::DeviceSet& devices() { return *dev_; }
  const devices::DeviceSet& devices() const { return *dev_; }
  /// The base's thrusters and wheel (fssim/devices/base_actuator_set.hpp), or nullptr when the
  /// testbed fits none. Demands set here act from the next updateDevices.
  devices::BaseActuatorSet* baseActuators() { return act_.get(); }
  const devices::BaseActuatorSet* baseActuators() const { return act_.get(); }
  /// The scenario's closed loops (fssim/control/control_stage.hpp), or nullptr without a
  /// `control:` section. They run in updateDevices after the plan's commands; a loop's
  /// divergence check stops the simulation like a non-finite state.
  const control::ControlStage* control() const { return ctl_.get(); }
  /// The scenario's capture (fssim/simulation/capture.hpp), or nullptr without a `capture:`
  /// section: watched after every integrate(), its latch switches the weld on in the run's
  /// own model.
  const CaptureMonitor* capture() const { return cap_.get(); }
  /// State-row columns of the base actuators, the loops and the capture (empty without any),
  /// and their values now (after updateDevices: the actuators' output over the coming step).
  const std::vector<std::string>& extraColumns() const { return extra_columns_; }
  void sampleExtra(double* out) const;

 private:
  void init(const OpenOptions& opt);
  void setInitialState();
  void makeDevices();
  void collectTelemetry();
  devices::Arrival send(int link, double rad_per_s, double t, int64_t tag);

  std::shared_ptr<const Scenario> scenario_;
  CompiledModelPtr cm_;
  RunModel rm_;
  MjDataPtr d_;
  std::unique_ptr<devices::DeviceSet> dev_;
  std::unique_ptr<devices::BaseActuatorSet> act_;
  std::unique_ptr<control::ControlStage> ctl_;
  std::unique_ptr<CaptureMonitor> cap_;
  std::vector<std::string> extra_columns_;
  GroundStation gs_;
  bool run_plan_ = true;
  double dt_ = 0.0;
  long k_ = 0;
  long total_steps_ = -1;
  std::string error_;
  std::vector<double> tau_;
  std::vector<int64_t> ticks_seen_;
  std::vector<EmittedTelemetry> emitted_;
  std::vector<ReceivedTelemetry> received_;
};

}  // namespace fssim
