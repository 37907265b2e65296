#include "fssim/devices/device_set.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "fssim/devices/wrench_projection.hpp"

namespace fssim::devices {

namespace {
// Schedules compare times with this slack so that k * period lands on its physics step.
constexpr double kTimeEps = 1e-9;

// Joint-space response A = S M^-1 S^T of the dofs `dadr` from d's factorized mass matrix, one
// column per unit generalized force. `unit` and `col` are nv-long scratch.
void jointResponse(const mjModel* m, mjData* d, const std::vector<int>& dadr,
                   std::vector<mjtNum>& unit, std::vector<mjtNum>& col, Eigen::MatrixXd& A) {
  const int n = static_cast<int>(dadr.size());
  for (int j = 0; j < n; ++j) {
    std::fill(unit.begin(), unit.end(), 0.0);
    unit[dadr[j]] = 1.0;
    mj_solveM(m, d, col.data(), unit.data(), 1);
    for (int i = 0; i < n; ++i) A(i, j) = col[dadr[i]];
  }
}
}  // namespace

DeviceSet::DeviceSet(const CompiledModel& cm, const DeviceConfig& cfg, uint64_t seed,
                     const YamlCtx& cfg_ctx, mjData* scratch)
    : n_(cm.numLinks()), cfg_(cfg), dist_(cm.testbed(), cfg, cfg_ctx), mocap_(cm, cfg.mocap, seed) {
  const Testbed& tb = cm.testbed();
  const mjModel* m = cm.mj();
  const ModelIndex& ix = cm.index();
  Rng phase_rng(seed, 0x7068617365ull);
  servo_period_ = std::numeric_limits<double>::infinity();
  double fw_period = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n_; ++i) {
    const Link& L = tb.links[i];
    const int j = ix.link_joint[i];
    const int a = ix.link_actuator[i];
    qadr_.push_back(m->jnt_qposadr[j]);
    dadr_.push_back(m->jnt_dofadr[j]);
    act_.push_back(a);
    const bool limited = m->actuator_ctrllimited[a];
    ctrl_lo_.push_back(limited ? m->actuator_ctrlrange[2 * a] : -mjMAXVAL);
    ctrl_hi_.push_back(limited ? m->actuator_ctrlrange[2 * a + 1] : mjMAXVAL);
    armature_.push_back(m->dof_armature[m->jnt_dofadr[j]]);

    const ServoSI si = servoSI(L.servo);
    servo_.emplace_back(si);
    servo_period_ = std::min(servo_period_, si.T);
    const double period = 1.0 / L.servo.firmware_rate_hz;
    fw_period = std::min(fw_period, period);
    const double phase = cfg.random_firmware_phase ? period * phase_rng.uniform() : 0.0;
    firmware_.emplace_back(L.servo.firmware_rate_hz, L.servo.encoder_counts_per_rad,
                           L.servo.joint_limit, phase);
    fw_phase_.push_back(phase);
    sensor_.emplace_back(cfg.torque_sensor, seed, 0x100 + static_cast<uint64_t>(i));
    channel_.emplace_back(cfg.telemetry_loss, cfg.telemetry_reorder, seed,
                          0x200 + static_cast<uint64_t>(i));
  }
  rejected_.assign(n_, 0);
  events_.reserve(static_cast<std::size_t>(n_) * (LinkFirmware::kPortCapacity + 4));
  servo_t_next_.assign(n_, 0.0);
  servo_t_last_.assign(n_, 0.0);
  sensor_tau_.assign(n_, 0.0);
  torque_.assign(n_, 0.0);

  // Bodies for the disturbances: base, then the links.
  body_id_.push_back(ix.base_body);
  for (int b : ix.link_body) body_id_.push_back(b);
  kin_.assign(body_id_.size(), BodyKinematics{});
  wrench_.assign(body_id_.size(), Wrench::Zero());
  cfrc_.assign(6 * m->nbody, 0.0);

  // Workspaces of the ideal servo.
  A_.setZero(n_, n_);
  A_ldlt_.compute(Eigen::MatrixXd::Identity(n_, n_));  // sized, and its state initialised
  v_prev_.setZero(n_);
  tau_prev_.setZero(n_);
  rhs_.setZero(n_);
  dtau_.setZero(n_);
  hold_.setZero(n_);
  track_.setZero(n_);
  unit_.assign(m->nv, 0.0);
  col_.assign(m->nv, 0.0);

  max_dt_ = fw_period;
  if (cfg_.servo != ServoMode::Emulated || n_ == 0) return;
  if (scratch) {
    computeMaxTimestep(m, scratch);
  } else {
    std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
    computeMaxTimestep(m, d.get());
  }
}

// Timestep bound: the loops of all joints act together through the joint-space response
// A = S M^-1 S^T (other joints free); the discrete P loops' one-step gain matrix is
// dt K_p K_t A, bounded by its largest eigenvalue at qpos0.
void DeviceSet::computeMaxTimestep(const mjModel* m, mjData* d) {
  mj_resetData(m, d);
  mj_forward(m, d);
  Eigen::MatrixXd A(n_, n_);
  jointResponse(m, d, dadr_, unit_, col_, A);
  // Scale row i by joint i's gain so that different drives are weighed by their own gains.
  Eigen::VectorXd g(n_);
  for (int i = 0; i < n_; ++i) g[i] = std::sqrt(servo_[i].si().Kp * servo_[i].si().Kt);
  const Eigen::MatrixXd G = g.asDiagonal() * A * g.asDiagonal();
  const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(G).eigenvalues().maxCoeff();
  max_dt_ = std::min(max_dt_, kLoopStepGain / lambda);
}

std::string DeviceSet::checkTimestep(double dt) const {
  if (!(dt > 0.0)) return fmt::format("timestep {} s must be positive", dt);
  if (dt > max_dt_ * (1.0 + 1e-12))
    return fmt::format(
        "timestep {} s is too large for the devices: at most {:.6g} s (one-step gain of the "
        "velocity loops at most {}, and the firmware period)",
        dt, max_dt_, kLoopStepGain);
  return "";
}

Arrival DeviceSet::setVelocityCommand(int link, double rad_per_s, double t, int64_t tag) {
  // The datagram carries a float32, as the ground station sends it.
  const float v = decodeCommand(encodeCommand(static_cast<float>(rad_per_s)));
  const Arrival a = firmware_[link].receive(v, t, tag);
  addEvent({link, CommandEvent::Kind::Queued, tag, t, v});
  if (a.displaced)
    addEvent({link, CommandEvent::Kind::Dropped, a.displaced_tag, t, a.displaced_value});
  return a;
}

void DeviceSet::addEvent(const CommandEvent& e) {
  if (events_.size() < events_.capacity())
    events_.push_back(e);
  else
    ++events_overflowed_;
}

void DeviceSet::start(const mjModel* m, mjData* d) {
  // Disturbances from now on in every evaluation of d; derived quantities (mass matrix, sites)
  // for the first step.
  if (dist_.active()) hook_.attach(d, &DeviceSet::passiveForces, this);
  data_ = d;
  mj_forward(m, d);
  const double t0 = d->time;
  for (int i = 0; i < n_; ++i) {
    servo_[i].reset(d->qpos[qadr_[i]]);
    servo_t_next_[i] = t0;
    servo_t_last_[i] = t0;
    sensor_[i].tareAtStartup();
    firmware_[i].schedule(t0 + fw_phase_[i]);  // phases are relative to the start
  }
  started_ = true;
}

bool DeviceSet::receiveTelemetry(int link, Telemetry& out, double* t_sent) {
  Datagram dg;
  while (channel_[link].receive(dg, t_sent)) {
    if (const auto t = parseTelemetry(dg)) {
      out = *t;
      return true;
    }
    ++rejected_[link];
  }
  return false;
}

void DeviceSet::beforeStep(const mjModel* m, mjData* d) {
  if (!started_) start(m, d);
  if (d != data_)
    throw std::logic_error("DeviceSet::beforeStep: called with another mjData than at its start");
  if (hook_.attached() && !PassiveForceHook::dispatching())
    throw std::logic_error(
        "DeviceSet: mjcb_passive was replaced; the disturbances would no longer be applied");
  const double t = d->time;
  const bool ideal = cfg_.servo == ServoMode::Ideal;

  for (int i = 0; i < n_; ++i) {
    const double q = d->qpos[qadr_[i]];
    // Firmware tick: readings from the driver (encoder) and the torque sensor, rule, packet.
    if (firmware_[i].due(t)) {
      const ServoDrive& s = servo_[i];
      const double cpr = s.si().counts_per_rad;
      FirmwareInputs in;
      if (ideal) {
        in.position_counts = std::llround(q * cpr);
        in.velocity_counts_s = d->qvel[dadr_[i]] * cpr;
      } else {
        in.position_counts = s.encoderCounts();
        in.velocity_counts_s = s.encoderVelocity() * cpr;
      }
      in.torque_reading = sensor_[i].read(sensor_tau_[i]);
      const double cmd = firmware_[i].tick(t, in);
      servo_[i].setCommand(cmd);
      const LinkFirmware::TickEvents& te = firmware_[i].lastTickEvents();
      for (int e = 0; e < te.n; ++e) {
        CommandEvent ev = te.ev[static_cast<std::size_t>(e)];
        ev.link = i;
        addEvent(ev);
      }
      channel_[i].send(firmware_[i].state().last_packet, t);
    }
    // Servo update when due (zero-order hold in between).
    if (!ideal && t + kTimeEps >= servo_t_next_[i]) {
      const double T = servo_[i].si().T;
      torque_[i] = std::clamp(servo_[i].update(q, t - servo_t_last_[i]), ctrl_lo_[i], ctrl_hi_[i]);
      servo_t_last_[i] = t;
      while (servo_t_next_[i] <= t + kTimeEps) servo_t_next_[i] += T;
    }
  }
  if (ideal) idealServo(m, d);

  for (int i = 0; i < n_; ++i) {
    d->ctrl[act_[i]] = torque_[i];
    // The sensor carries what reaches the link: output torque less the rotor's inertial share.
    sensor_tau_[i] = torque_[i] - armature_[i] * d->qacc[dadr_[i]];
  }
}

void DeviceSet::idealServo(const mjModel* m, mjData* d) {
  // Joint-space response A = S M^-1 S^T from the factorized mass matrix of the last forward.
  jointResponse(m, d, dadr_, unit_, col_, A_);
  A_ldlt_.compute(A_);
  const double dt = m->opt.timestep;
  const double h = d->time - t_prev_;
  // Deadbeat on the driver's profile with a one-step disturbance observer: the last step's
  // velocity change a_prev = (v - v_prev) / h reveals the bias (coupling, drag) the last torque
  // fought. tau_hold = tau_prev - A^-1 a_prev cancels it (no acceleration); dtau = A^-1 (sp - v)
  // / dt closes the error to the setpoint sp at t + dt (ramped by the driver's acceleration
  // limits) in one step.
  for (int i = 0; i < n_; ++i) {
    const double v = d->qvel[dadr_[i]];
    const double sp = servo_[i].advanceSetpoint(dt);
    rhs_[i] = have_prev_ && h > 0.0 ? -(v - v_prev_[i]) / h : 0.0;
    track_[i] = (sp - v) / dt;
  }
  hold_ = A_ldlt_.solve(rhs_);
  dtau_ = A_ldlt_.solve(track_);
  // tau = tau_hold + s dtau with the largest s in [0, 1] that keeps every joint within its
  // torque range: the accelerations stay in the commanded proportions, so a joint nobody
  // commands stays at rest while a large step ramps at the torque limit.
  double scale = 1.0;
  for (int i = 0; i < n_; ++i) {
    hold_[i] += have_prev_ ? tau_prev_[i] : 0.0;
    const double tau = hold_[i] + dtau_[i];
    const double bound = tau > ctrl_hi_[i] ? ctrl_hi_[i] : (tau < ctrl_lo_[i] ? ctrl_lo_[i] : tau);
    if (bound != tau && dtau_[i] != 0.0)
      scale = std::min(scale, std::max(0.0, (bound - hold_[i]) / dtau_[i]));
  }
  for (int i = 0; i < n_; ++i) {
    torque_[i] = std::clamp(hold_[i] + scale * dtau_[i], ctrl_lo_[i], ctrl_hi_[i]);
    tau_prev_[i] = torque_[i];
    v_prev_[i] = d->qvel[dadr_[i]];
  }
  t_prev_ = d->time;
  have_prev_ = true;
}

void DeviceSet::passiveForces(void* self, const mjModel* m, mjData* d) {
  DeviceSet& ds = *static_cast<DeviceSet*>(self);
  // Poses and twists of the state being evaluated, wrenches, then J^T w into qfrc_passive.
  for (std::size_t b = 0; b < ds.body_id_.size(); ++b)
    ds.kin_[b] = bodyKinematics(m, d, ds.body_id_[b]);
  ds.dist_.wrenches(ds.kin_, ds.wrench_);
  addBodyWrenches(m, d, ds.body_id_, ds.wrench_, ds.cfrc_, d->qfrc_passive);
}

}  // namespace fssim::devices
