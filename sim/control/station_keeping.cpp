#include "fssim/control/station_keeping.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::control {

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kTimeEps = 1e-9;
constexpr double kTorqueSlack = 1e-9;  // relative: a torque cut by less is met
double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }
}  // namespace

AlphaBeta::AlphaBeta(double bandwidth, double T, bool wrap) : T_(T), wrap_(wrap) {
  const double p = std::exp(-bandwidth * T);
  alpha_ = 1.0 - p * p;
  beta_ = (1.0 - p) * (1.0 - p);
}

void AlphaBeta::update(double t, double z) {
  if (!started_) {
    x_ = z;
    v_ = 0.0;
    t_ = t;
    started_ = true;
    return;
  }
  const double dt = t - t_;
  const double x_pred = x_ + v_ * dt;
  const double r = wrap_ ? wrap(z - x_pred) : z - x_pred;
  x_ = x_pred + alpha_ * r;
  v_ += beta_ / T_ * r;
  t_ = t;
}

StationKeeping::StationKeeping(const StationKeepingSpec& spec, const Scenario& s,
                               const CompiledModel& cm, double mocap_rate)
    : spec_(spec),
      T_(1.0 / spec.rate_hz),
      alloc_(s.testbed.base.actuators.thrusters),
      u_(Eigen::VectorXd::Zero(s.testbed.base.actuators.thrusters.count())),
      u_ff_(u_),
      hi_(u_),
      alloc_force_(s.testbed.base.actuators.thrusters.force) {
  const Testbed& tb = s.testbed;
  // The hold: the ground tick, a whole number of loop periods (control_spec.cpp refuses other
  // rates above the ground station's); T itself when the loop is not faster than the ground
  // station: bit for bit the unheld law.
  T_ff_ = T_ * std::max(1.0, std::round(1.0 / (s.ground_rate_hz * T_)));
  const std::string key = "control.station_keeping";
  for (const auto& [w, k] :
       {std::pair{spec.bandwidth, "bandwidth"}, std::pair{spec.yaw_bandwidth, "yaw_bandwidth"}})
    if (w * T_ > kMaxBandwidthPeriod)
      throw InputError(s.file, spec.line, key + "." + k,
                       fmt::format("{} {} rad/s at {} Hz makes the sampled loop unstable or "
                                   "underdamped: bandwidth x period must be at most {} (is {})",
                                   k, w, spec.rate_hz, kMaxBandwidthPeriod, w * T_));
  if (!alloc_.fullyControllable())
    throw InputError(s.file, spec.line, key,
                     "the base's thrusters cannot produce every planar force and torque "
                     "(+-x, +-y, +-z torque) with non-negative thrusts");
  // What the actuators can give along each axis: the smallest pure force over +-x, +-y (in
  // B), and the pure torque of the thrusters plus the wheel's.
  force_authority_ = std::min(alloc_.authority(0), alloc_.authority(1));
  torque_authority_ = alloc_.authority(2) + (tb.base.actuators.wheel.fitted && spec.use_wheel
                                                 ? tb.base.actuators.wheel.torque_limit
                                                 : 0.0);
  hold_ = spec.hold.value_or(s.base_initial);
  marker_xy_ = tb.base.marker.head<2>();
  z_ = tb.base.com_height;
  base_body_ = cm.index().base_body;
  for (int a = 0; a < 3; ++a)
    obs_[a] = AlphaBeta(spec.estimator_bandwidth, 1.0 / mocap_rate, a == 2);
  model_ = std::make_unique<dyn::Model>(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  ws_ = std::make_unique<dyn::Workspace>(*model_);
  q_ = s.q_initial;
  qd_ = Eigen::VectorXd::Zero(tb.numJoints());
  const ReactionWheel& rw = tb.base.actuators.wheel;
  wheel_ = spec.use_wheel && rw.fitted;
  J_w_ = rw.inertia;
  wheel_limit_ = rw.torque_limit;
  wheel_speed_limit_ = rw.speed_limit;
  gas_budget_ = gas_left_ = tb.base.actuators.thrusters.propellant;
  // Exhaust speed [m/s]: a valve's thrust over its gas flow (force > 0, checked on load).
  const ThrusterSet& ts = tb.base.actuators.thrusters;
  gas_exhaust_ = ts.force / ts.massFlow();
}

void StationKeeping::sense(const Sensors& s) {
  if (s.mocap == nullptr || s.mocap->t <= t_frame_ + kTimeEps) return;
  t_frame_ = s.mocap->t;
  const devices::Pose2& m = s.mocap->base;
  // The marker seen, moved to the base CoM.
  const double c = std::cos(m.theta), sn = std::sin(m.theta);
  const double x = m.x - (c * marker_xy_.x() - sn * marker_xy_.y());
  const double y = m.y - (sn * marker_xy_.x() + c * marker_xy_.y());
  obs_[0].update(t_frame_, x);
  obs_[1].update(t_frame_, y);
  obs_[2].update(t_frame_, m.theta);
}

Eigen::Vector3d StationKeeping::feedforward(const Sensors& s, const dyn::BasePose& pose) {
  for (std::size_t i = 0; i < s.telemetry.size(); ++i) {
    q_[static_cast<Eigen::Index>(i)] = s.telemetry[i].position;
    qd_[static_cast<Eigen::Index>(i)] = s.sent[i];
  }
  dyn::forwardKinematics(*model_, pose, q_, *ws_);
  dyn::massMatrix(*model_, *ws_);
  if (!spec_.feedforward) return Eigen::Vector3d::Zero();
  // The arm's momentum relative to the base [P_x, P_y, L_z] = S^T H0m qmdot at the velocities
  // the ground station commands (configuration from telemetry); its change since the last
  // tick is the reaction the base must be given over this one to stay put.
  // A loop faster than the ground station holds the change over T_ff (station_keeping.hpp).
  if (t_arm_ >= 0.0 && s.t < t_arm_ + T_ff_ - kTimeEps) return w_ff_;
  dyn::Vec6 hm;
  hm.noalias() = dyn::H0m(*ws_) * qd_;
  const Eigen::Vector3d h = dyn::planarSelection().transpose() * hm;
  w_ff_ = t_arm_ < 0.0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d((h - h_arm_) / T_ff_);
  h_arm_ = h;
  t_arm_ = s.t;
  return w_ff_;
}

// One loop's desired acceleration (station_keeping.hpp): the PD within the errors whose
// approach the actuators can brake, beyond them the approach at the braking curve's rate.
// e_p: the error with its integral term; v: its rate; a_max: the braking acceleration;
// `linear`: the PD's (the integral may integrate).
template <class V>
V StationKeeping::approach(const V& e_p, const V& v, double w, double zeta, double a_max,
                           bool& linear) {
  const double n = e_p.norm();
  linear = n <= 8.0 * a_max * zeta * zeta / (w * w);
  if (linear) return -w * w * e_p - 2.0 * zeta * w * v;
  return -2.0 * zeta * w * (v + std::sqrt(2.0 * a_max / n) * e_p);
}

void StationKeeping::tick(const Sensors& s, Commands& out) {
  out.thrust_set = true;
  out.wheel_set = wheel_;
  u_.setZero();
  out.wheel_torque = 0.0;
  out.base_wrench_set = true;
  out.base_wrench = {0.0, 0.0, 0.0};
  if (!obs_[0].started()) {
    for (double& v : out.thrust) v = 0.0;
    return;
  }
  const double t = s.t;
  const Eigen::Vector3d p(obs_[0].position(t), obs_[1].position(t), obs_[2].position(t));
  const Eigen::Vector3d v(obs_[0].velocity(), obs_[1].velocity(), obs_[2].velocity());
  err_ << p.x() - hold_.x(), p.y() - hold_.y(), wrap(p.z() - hold_.z());
  const dyn::BasePose pose = dyn::planarPose(p.x(), p.y(), p.z(), z_);
  const Eigen::Vector3d w_ff = feedforward(s, pose);
  const dyn::Mat63 S = dyn::planarSelection();
  const Eigen::Matrix3d M_c = S.transpose() * dyn::H0(*ws_) * S;
  // What the actuators give now: the thrusters only while the ground station's count of the gas
  // it commanded says the tank holds some.
  const bool gas = gas_left_ > 0.0;
  const double force = gas ? force_authority_ : 0.0;
  const double torque = gas ? torque_authority_ : (wheel_ ? wheel_limit_ : 0.0);
  // Desired accelerations [x, y, yaw], braking within kBrakeShare of the authority.
  const Eigen::Vector3d e_p = err_ + spec_.integral_bandwidth * err_int_;
  bool linear[2] = {true, true};
  const Eigen::Vector2d a_xy =
      approach<Eigen::Vector2d>(e_p.head<2>(), v.head<2>(), spec_.bandwidth, spec_.damping,
                                kBrakeShare * force / M_c(0, 0), linear[0]);
  const Eigen::Matrix<double, 1, 1> a_yaw = approach<Eigen::Matrix<double, 1, 1>>(
      e_p.tail<1>(), v.tail<1>(), spec_.yaw_bandwidth, spec_.yaw_damping,
      kBrakeShare * torque / M_c(2, 2), linear[1]);
  const Eigen::Vector3d w_fb = feedback(M_c, Eigen::Vector3d(a_xy.x(), a_xy.y(), a_yaw(0)),
                                        w_ff, force, torque);
  w_ = w_fb + w_ff;
  const double tau_m = gas ? allocate(w_ff, w_fb, p.z(), s.wheel_speed)
                           : wheelOnly(w_ff.z() + w_fb.z());
  out.wheel_torque = tau_m;
  // Anti-windup: the integral integrates a loop's error only while that loop is linear and the
  // allocation neither saturated nor gated.
  if (!saturated_ && !gated_ && spec_.integral_bandwidth > 0.0) {
    if (linear[0]) err_int_.head<2>() += T_ * err_.head<2>();
    if (linear[1]) err_int_.z() += T_ * err_.z();
  }
  ++ticks_;
  if (saturated_) ++saturated_ticks_;
  if (gated_) ++gated_ticks_;
  for (std::size_t k = 0; k < out.thrust.size(); ++k)
    out.thrust[k] = u_[static_cast<Eigen::Index>(k)];
  gas_left_ -= T_ * u_.sum() / gas_exhaust_;
  if (gas && !(gas_left_ > 0.0)) t_gas_out_ = t;
  // The wrench these demands give the base, in B: the thrusts', less the motor's torque.
  const Eigen::Vector3d w_B = alloc_.wrench(u_);
  out.base_wrench = {w_B.x(), w_B.y(), w_B.z() - tau_m};
}

// The feedback wrench M_c a_d, gated, its force within what the actuators can give: while the
// arm's reaction alone exceeds what the actuators can give on an axis, the feedback on that axis
// waits (it would only add impulse out of phase with the reaction, to be taken back later); the
// base then moves about as it would free, less what the actuators absorb in phase. A force
// demand beyond what is left for the feedback is cut to it, and the torque is then the one that
// gives the yaw acceleration with the force delivered: tau = (M_yy - m^T M_t^-1 m) a_yaw +
// m^T M_t^-1 f (M_c = [M_t m; m^T M_yy]), not the coupling of an acceleration that will not be.
Eigen::Vector3d StationKeeping::feedback(const Eigen::Matrix3d& M_c, const Eigen::Vector3d& a_d,
                                         const Eigen::Vector3d& w_ff, double force,
                                         double torque) {
  Eigen::Vector3d w_fb = M_c * a_d;
  gated_ = false;
  if (w_ff.head<2>().norm() > force) {
    w_fb.head<2>().setZero();
    gated_ = true;
  }
  const double f_left = std::max(0.0, force - w_ff.head<2>().norm());
  const double f = w_fb.head<2>().norm();
  if (gated_ || f > f_left) {
    const Eigen::Vector2d f_del = f > f_left ? Eigen::Vector2d(w_fb.head<2>() * (f_left / f))
                                             : Eigen::Vector2d(w_fb.head<2>());
    const Eigen::Matrix2d M_t = M_c.topLeftCorner<2, 2>();
    const Eigen::Vector2d m = M_c.topRightCorner<2, 1>();
    const Eigen::Vector2d Mi_m = M_t.ldlt().solve(m);
    w_fb.head<2>() = f_del;
    w_fb.z() = (M_c(2, 2) - m.dot(Mi_m)) * a_d.z() + Mi_m.dot(f_del);
  }
  if (std::abs(w_ff.z()) > torque) {
    w_fb.z() = 0.0;
    gated_ = true;
  }
  return w_fb;
}

// The feedforward (the arm's reaction, in phase) takes the actuators first, the feedback what
// is left: under saturation the base is not given impulse out of phase with the reaction.
// Thrusts into u_; returns the wheel motor's torque.
double StationKeeping::allocate(const Eigen::Vector3d& w_ff, const Eigen::Vector3d& w_fb,
                                double yaw, double Omega) {
  const double c = std::cos(yaw), sn = std::sin(yaw);
  double tau_m = 0.0;
  bool sat = false;
  for (int stage = 0; stage < 2; ++stage) {
    const Eigen::Vector3d& w = stage == 0 ? w_ff : w_fb;
    // Torque: the wheel first (unloaded by the thrusters near its speed limit), within what
    // the first stage left of its torque range.
    double tau_thr = w.z();
    if (wheel_) {
      const double tau_u = stage == 1 && std::abs(Omega) > 0.5 * wheel_speed_limit_
                               ? -spec_.wheel_unload * J_w_ * Omega
                               : 0.0;
      const double tau = std::clamp(tau_u - w.z(), -wheel_limit_ - tau_m, wheel_limit_ - tau_m);
      tau_m += tau;
      tau_thr = w.z() + tau;  // base torque = thrusters' - the motor's
    }
    const Eigen::Vector3d w_B(c * w.x() + sn * w.y(), -sn * w.x() + c * w.y(), tau_thr);
    if (stage == 0) {
      sat = !alloc_.solve(w_B, u_);
      u_ff_ = u_;
      continue;
    }
    hi_ = Eigen::VectorXd::Constant(u_.size(), alloc_force_) - u_ff_;
    sat = !alloc_.solve(w_B, u_, &hi_) || sat;
    u_ += u_ff_;
  }
  saturated_ = sat;
  return tau_m;
}

// The tank counted empty: the wheel alone gives the torque (no unloading: nothing would hold
// the base against it), the thrusters stay shut; saturated when the wheel's limit cuts it.
double StationKeeping::wheelOnly(double tau_z) {
  u_.setZero();
  const double tau_m = wheel_ ? std::clamp(-tau_z, -wheel_limit_, wheel_limit_) : 0.0;
  saturated_ = std::abs(tau_m + tau_z) > kTorqueSlack * wheel_limit_ || !wheel_;
  return tau_m;
}

void StationKeeping::observeTruth(double, const mjModel*, const mjData* d) {
  // The base body's origin is the base CoM.
  const mjtNum* p = d->xpos + 3 * base_body_;
  const mjtNum* R = d->xmat + 9 * base_body_;
  const double e_pos = std::hypot(p[0] - hold_.x(), p[1] - hold_.y());
  const double e_yaw = wrap(std::atan2(R[3], R[0]) - hold_.z());
  pos_.add(e_pos);
  yaw_.add(e_yaw);
  if (!why_.empty()) return;
  if (e_pos > spec_.abort_error)
    why_ = fmt::format(
        "station keeping: the base is {:.4g} m from its hold point (abort_error "
        "{:.4g} m): the loop does not hold it",
        e_pos, spec_.abort_error);
  else if (std::abs(e_yaw) > spec_.abort_yaw)
    why_ = fmt::format(
        "station keeping: the base is turned {:.4g} deg from its hold attitude "
        "(abort_yaw_deg {:.4g}): the loop does not hold it",
        e_yaw / kDeg, spec_.abort_yaw / kDeg);
}

ControllerReport StationKeeping::report() const {
  ControllerReport r;
  r.name = name();
  r.figures = {{"rate_hz", spec_.rate_hz},
               {"bandwidth_rad_s", spec_.bandwidth},
               {"yaw_bandwidth_rad_s", spec_.yaw_bandwidth},
               {"hold_x_m", hold_.x()},
               {"hold_y_m", hold_.y()},
               {"hold_yaw_rad", hold_.z()},
               {"position_error_true_max_m", pos_.max},
               {"position_error_true_rms_m", pos_.rms()},
               {"yaw_error_true_max_rad", yaw_.max},
               {"yaw_error_true_rms_rad", yaw_.rms()},
               {"ticks", static_cast<double>(ticks_)},
               {"force_authority_N", force_authority_},
               {"torque_authority_Nm", torque_authority_},
               {"feedback_gated_ticks", static_cast<double>(gated_ticks_)},
               {"allocation_saturated_ticks", static_cast<double>(saturated_ticks_)},
               {"allocation_saturated_s", static_cast<double>(saturated_ticks_) * T_}};
  r.errors = {{"position error", "position_error_true_max_m", false, pos_.max, pos_.rms(),
               spec_.abort_error, "abort_error"},
              {"yaw error", "yaw_error_true_max_rad", true, yaw_.max, yaw_.rms(), spec_.abort_yaw,
               "abort_yaw_deg"}};
  if (gated_ticks_ > 0)
    r.notes.push_back(
        fmt::format("the arm's reaction exceeded the actuators' authority ({:.3g} N, "
                    "{:.3g} N m) in {} ticks: feedback suspended there",
                    force_authority_, torque_authority_, gated_ticks_));
  if (t_gas_out_ >= 0.0)
    r.notes.push_back(fmt::format("the gas commanded spent the thrusters' {:.3g} kg at t = {:.4g} s "
                                  "(the ground station's count): the wheel alone held the yaw "
                                  "after it, the position was left free",
                                  gas_budget_, t_gas_out_));
  if (saturated_ticks_ > 0)
    r.notes.push_back(
        fmt::format("the thrusters could not give the demanded wrench in {} of {} "
                    "ticks ({} s)",
                    saturated_ticks_, ticks_, static_cast<double>(saturated_ticks_) * T_));
  return r;
}

std::vector<std::string> StationKeeping::columns() const {
  return {"sk_err_x", "sk_err_y", "sk_err_yaw", "sk_fx", "sk_fy", "sk_tau", "sk_saturated"};
}

void StationKeeping::sample(double* out) const {
  for (int k = 0; k < 3; ++k) out[k] = err_[k];
  for (int k = 0; k < 3; ++k) out[3 + k] = w_[k];
  out[6] = saturated_ ? 1.0 : 0.0;
}

}  // namespace fssim::control
