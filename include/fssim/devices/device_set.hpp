#pragma once
/// @file device_set.hpp
/// @brief All emulated devices of one testbed around a MuJoCo model: per link a firmware
/// (10 Hz), a servo drive, a torque sensor and a telemetry UDP path; the bearing/table
/// disturbances; the motion capture. Built once, preallocated: beforeStep() does no heap
/// allocation.
///
/// Use (the scenario loop):
/// ```cpp
/// DeviceSet dev(cm, cfg, seed);            // cm: the run's CompiledModel
/// const mjModel* m = cm.mj();
/// dev.setVelocityCommand(link, 0.1, t);   // ground station -> UDP port 4097, at time t
/// for (...) { dev.beforeStep(m, d); mj_step(m, d); }
/// Telemetry tm; while (dev.receiveTelemetry(link, tm)) { ... }  // FSS side, after the UDP path
/// ```
///
/// Timing. Firmware ticks and servo updates run on their own schedules (rate from ServoParams)
/// against d->time: at each beforeStep, a firmware tick runs if due, then the servo update if
/// due; the servo's torque is held (zero-order hold) in d->ctrl until its next update. With the
/// physics step dt dividing the servo period, the servo runs exactly at its rate; otherwise on
/// the first physics step at or after each due time, with the true elapsed time. When dt is
/// larger than the servo period the servo runs once per physics step (period dt): it stays
/// faithful only while that discrete loop is stable and well damped, which maxTimestep()
/// bounds; checkTimestep() is the scenario validator's test.
///
/// Writes: d->ctrl of the link motors (output torque). When any bearing/table disturbance is on,
/// the first beforeStep attaches a passive-force hook (passive_hook.hpp) to d: in every
/// evaluation of the dynamics (each RK4 stage too) the wrenches DisturbanceModel::wrenches() of
/// the state being evaluated, read from MuJoCo's fresh poses and com-based twists, are added to
/// d->qfrc_passive as J^T w (wrench_projection.hpp). The disturbances are thus a right-hand side
/// of the ODE, integrated as such, and cost no extra kinematics pass. d->xfrc_applied is left to
/// the caller. A DeviceSet drives one mjData at a time (the one of its first beforeStep).

#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fssim/devices/device_config.hpp"
#include "fssim/devices/disturbances.hpp"
#include "fssim/devices/firmware.hpp"
#include "fssim/devices/mocap.hpp"
#include "fssim/devices/passive_hook.hpp"
#include "fssim/devices/servo_drive.hpp"
#include "fssim/devices/telemetry.hpp"
#include "fssim/devices/torque_sensor.hpp"
#include "fssim/model/compiled_model.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim::devices {

class DeviceSet {
 public:
  /// The devices of `cm`'s testbed (ids from its index). `cm` must outlive the DeviceSet.
  /// Throws fssim::InputError if a name in the config is not in the testbed. The timestep
  /// bound needs a forward pass at qpos0: in `scratch` when given (an mjData of cm.mj(), whose
  /// state is then overwritten), else in an mjData of its own.
  DeviceSet(const CompiledModel& cm, const DeviceConfig& cfg, uint64_t seed,
            const YamlCtx& cfg_ctx = {}, mjData* scratch = nullptr);
  /// Not copyable or movable: the passive-force hook holds its address.
  DeviceSet(const DeviceSet&) = delete;
  DeviceSet& operator=(const DeviceSet&) = delete;

  /// The ground station sends `rad_per_s` to `link` at time t (as float32 on UDP port 4097);
  /// the firmware takes it at its next tick at or after t. It always enters the firmware's
  /// buffer; at a full buffer the newest waiting datagram is lost to make room (the result and a
  /// Dropped event say which). `tag` comes back in the events of what became of it.
  Arrival setVelocityCommand(int link, double rad_per_s, double t, int64_t tag = -1);

  /// What became of commands since clearEvents(): each send (Queued; Dropped for the datagram a
  /// full buffer lost to it) and each
  /// firmware tick's Taken / Refused / LimitStop, in order. Storage is reserved for what one
  /// step can produce (a send per link from the plan and from the loops, two events per tick,
  /// and a full buffer's worth per link); events beyond it are not listed (counted in
  /// eventsOverflowed), so a flood of sends between steps never allocates.
  std::span<const CommandEvent> events() const { return events_; }
  void clearEvents() { events_.clear(); }
  int64_t eventsOverflowed() const { return events_overflowed_; }

  /// Runs everything that is due at d->time and writes d->ctrl. Call before every mj_step, always
  /// with the same d. The first call tares the torque sensors, resets the encoders and attaches
  /// the disturbances to d, which must then outlive this DeviceSet (the hook is keyed on d's
  /// address and detached by the destructor). Throws std::logic_error when called with another
  /// mjData, or when somebody has replaced mjcb_passive since (the disturbances would be lost).
  void beforeStep(const mjModel* m, mjData* d);

  /// Next telemetry datagram of `link` that survived the UDP path and the checksum; false when
  /// none is waiting. `t_sent` receives the firmware tick time.
  bool receiveTelemetry(int link, Telemetry& out, double* t_sent = nullptr);
  /// Datagrams of `link` rejected by the checksum so far.
  int64_t rejectedPackets(int link) const { return rejected_[link]; }

  /// The datagram the firmware of `link` emitted at its last tick (before the UDP path).
  const Datagram& latestPacket(int link) const { return firmware_[link].state().last_packet; }
  const FirmwareState& firmwareState(int link) const { return firmware_[link].state(); }
  const ServoDrive& servo(int link) const { return servo_[link]; }
  const UdpChannel& channel(int link) const { return channel_[link]; }
  /// Torque the sensor of `link` carries now [N m]: actuator output minus the reflected rotor's
  /// share (armature * qacc).
  double sensorTorque(int link) const { return sensor_tau_[link]; }
  /// Last torque reading of `link` through the HX711 chain and the firmware formula [N m].
  double torqueReading(int link) const { return firmware_[link].state().torque; }
  /// Velocity the driver of `link` is programmed with [rad/s].
  double driverCommand(int link) const { return firmware_[link].state().driver_command; }
  /// Output torque written to the motor of `link` at the last beforeStep [N m].
  double outputTorque(int link) const { return torque_[link]; }

  MocapSample capture(const mjModel* m, const mjData* d) { return mocap_.capture(m, d); }
  /// Same, into `out` (reuses its storage: no allocation once `out` is sized).
  void capture(const mjModel* m, const mjData* d, MocapSample& out) { mocap_.capture(m, d, out); }
  Mocap& mocap() { return mocap_; }
  const DisturbanceModel& disturbances() const { return dist_; }
  /// Disturbance wrenches of the last evaluation of d's dynamics (the last RK4 stage after an
  /// mj_step; the current state after an mj_forward): [n; f] about each body's CoM, in I;
  /// 0 = base, 1 + i = link i.
  const std::vector<Wrench>& appliedWrenches() const { return wrench_; }

  /// Servo period of the drives [s] (the smallest over the links).
  double servoPeriod() const { return servo_period_; }
  /// Largest physics step for which the emulated velocity loops, when they must run once per
  /// physics step, stay stable and well damped: the largest eigenvalue of the one-step gain
  /// matrix dt K^1/2 A K^1/2 (K = K_p K_t per joint, A = S M^-1 S^T the joint-space response
  /// at qpos0) at most kLoopStepGain; never above the firmware period. For the ideal servo only
  /// the firmware bound applies.
  double maxTimestep() const { return max_dt_; }
  /// "" when `dt` is acceptable, else the reason (for the scenario validator).
  std::string checkTimestep(double dt) const;

  int numLinks() const { return n_; }
  const DeviceConfig& config() const { return cfg_; }

  /// Bound on the one-step gain g of the discrete velocity loops accepted by maxTimestep().
  /// With the encoder velocity being the mean over the last step, the P loop's poles solve
  /// z^2 - (1 - g/2) z + g/2 = 0: stable for g < 2, and for g <= 1 every pole has magnitude
  /// at most sqrt(1/2) (an error shrinks tenfold within 7 steps).
  static constexpr double kLoopStepGain = 1.0;

 private:
  void start(const mjModel* m, mjData* d);
  void computeMaxTimestep(const mjModel* m, mjData* d);
  void idealServo(const mjModel* m, mjData* d);
  // The passive-force handler: disturbance wrenches of d's state, into d->qfrc_passive.
  static void passiveForces(void* self, const mjModel* m, mjData* d);

  int n_ = 0;
  DeviceConfig cfg_;
  bool started_ = false;
  double servo_period_ = 0.0;
  double max_dt_ = 0.0;

  // Per link.
  std::vector<LinkFirmware> firmware_;
  std::vector<ServoDrive> servo_;
  std::vector<TorqueSensor> sensor_;
  std::vector<UdpChannel> channel_;
  std::vector<int64_t> rejected_;
  std::vector<double> servo_t_next_, servo_t_last_;
  std::vector<double> fw_phase_;  ///< first firmware tick after the start [s]
  std::vector<double> sensor_tau_, torque_, armature_;
  std::vector<int> qadr_, dadr_, act_;
  std::vector<double> ctrl_lo_, ctrl_hi_;

  // Ideal servo workspace: A = S M^-1 S^T, the previous step's velocity and torque.
  Eigen::MatrixXd A_;
  Eigen::LDLT<Eigen::MatrixXd> A_ldlt_;
  Eigen::VectorXd v_prev_, tau_prev_, rhs_, dtau_, hold_, track_;
  std::vector<mjtNum> unit_, col_;
  double t_prev_ = 0.0;
  bool have_prev_ = false;

  // Disturbances.
  DisturbanceModel dist_;
  std::vector<int> body_id_;  ///< MuJoCo body id of body index b
  std::vector<BodyKinematics> kin_;
  std::vector<Wrench> wrench_;
  std::vector<mjtNum> cfrc_;  ///< 6 * nbody scratch of the projection
  PassiveForceHook hook_;
  const mjData* data_ = nullptr;  ///< the mjData of the first beforeStep

  Mocap mocap_;
  void addEvent(const CommandEvent& e);  ///< listed while the reserved storage lasts
  std::vector<CommandEvent> events_;
  int64_t events_overflowed_ = 0;
};

}  // namespace fssim::devices
