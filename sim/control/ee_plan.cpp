#include "fssim/control/ee_plan.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "control/driver_feedforward.hpp"
#include "fssim/control/resolved_rate.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::control {

namespace {
constexpr double kTimeEps = 1e-9;
constexpr int kSubsteps = 5;       // midpoint steps of the base per ground-station tick
constexpr int kReachSamples = 400;  // points of the line checked against the reach
constexpr int kLagSubsteps = 5;     // backward-Euler steps of the drivers' lag per tick
constexpr double kDeg = 180.0 / M_PI;

double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

Eigen::Vector2d eePosition(const dyn::Model& m, const dyn::Workspace& ws, int link) {
  const double len = m.links[static_cast<std::size_t>(link)].length;
  return dyn::pointPosition(ws, link + 1, Eigen::Vector3d(len, 0, 0)).head<2>();
}

// R_min, R_max of the virtual manipulator of the arm (ee_plan.hpp), and the system CoM, from
// the model at the configuration in ws.
void virtualManipulator(const dyn::Model& m, const dyn::Workspace& ws, const EeTrackingSpec& e,
                        Eigen::Vector2d& rc, EePlan& p) {
  const Eigen::Vector3d r_c = dyn::systemCom(m, ws);
  rc = r_c.head<2>();
  // The base composite: the base with every link not in this arm (held).
  double mu = m.total_mass;
  Eigen::Vector3d first = m.total_mass * r_c;
  for (int l : e.links) {
    const auto& L = m.links[static_cast<std::size_t>(l)];
    mu -= L.mass;
    first -= L.mass * ws.body[static_cast<std::size_t>(l + 1)].r_I;
  }
  const Eigen::Vector3d c_b = first / mu;
  const double M = m.total_mass;
  std::vector<double> len;
  len.push_back(mu / M * (ws.body[static_cast<std::size_t>(e.links[0] + 1)].o_I - c_b).head<2>().norm());
  for (std::size_t i = 0; i < e.links.size(); ++i) {
    const int l = e.links[i];
    const auto& B = ws.body[static_cast<std::size_t>(l + 1)];
    const Eigen::Vector2d R = (B.r_I - B.o_I).head<2>();
    const Eigen::Vector2d D =
        i + 1 < e.links.size()
            ? ws.body[static_cast<std::size_t>(e.links[i + 1] + 1)].o_I.head<2>()
            : eePosition(m, ws, l);
    const double before = mu;
    mu += m.links[static_cast<std::size_t>(l)].mass;
    len.push_back(((before / M) * R + (mu / M) * (D - B.r_I.head<2>())).norm());
  }
  double sum = 0.0, big = 0.0;
  for (double v : len) {
    sum += v;
    big = std::max(big, v);
  }
  p.reach_max = sum;
  p.reach_min = std::max(0.0, 2.0 * big - sum);
}

bool fail(EePlan& p, double s, std::string why) {
  p.s_fail = s;
  p.reason = std::move(why);
  return false;
}

bool checkReach(const EeLine& line, const Eigen::Vector2d& rc, const EeTrackingSpec& e,
                EePlan& p) {
  for (int i = 0; i <= kReachSamples; ++i) {
    const double s = static_cast<double>(i) / kReachSamples;
    const double r = (line.x0 + s * line.delta - rc).norm();
    if (r > p.reach_max - e.reach_margin || r < p.reach_min + e.reach_margin)
      return fail(p, s,
                  fmt::format("the line leaves the reachable workspace at s = {:.2f}: {:.3f} m "
                              "from the system's centre of mass, which stays put (zero "
                              "momentum), where the free-floating arm reaches {:.3f} to {:.3f} m "
                              "(less reach_margin {} m)",
                              s, r, p.reach_min, p.reach_max, e.reach_margin));
  }
  return true;
}

// Base rate [xdot, ydot, yawdot] for the arm's rates at (q, base b).
Eigen::Vector3d baseRate(const dyn::Model& m, dyn::Workspace& ws, const Eigen::VectorXd& q,
                         const Eigen::Vector3d& b, const Eigen::VectorXd& qd_full) {
  dyn::forwardKinematics(m, dyn::planarPose(b.x(), b.y(), b.z(), m.base_com_height), q, ws);
  dyn::massMatrix(m, ws);
  return dyn::planarBaseRateFromMomentum(ws, qd_full, dyn::Vec6::Zero());
}

struct PlanState {
  Eigen::VectorXd q, qd_full;
  Eigen::Vector3d b;
};

// Holds the arm's rates over one tick of h, integrating the base (midpoint); checks the limits.
bool advance(const dyn::Model& m, dyn::Workspace& ws, const EeTrackingSpec& e, const Testbed& tb,
             double h, double s, PlanState& st, EePlan& p) {
  const double dt = h / kSubsteps;
  for (int k = 0; k < kSubsteps; ++k) {
    const Eigen::Vector3d b1 = baseRate(m, ws, st.q, st.b, st.qd_full);
    const Eigen::VectorXd qm = st.q + 0.5 * dt * st.qd_full;
    const Eigen::Vector3d b2 = baseRate(m, ws, qm, st.b + 0.5 * dt * b1, st.qd_full);
    st.q += dt * st.qd_full;
    st.b += dt * b2;
  }
  for (int l : e.links) {
    const double lim = tb.links[static_cast<std::size_t>(l)].servo.joint_limit;
    p.joint_peak = std::max(p.joint_peak, std::abs(st.q[l]));
    if (std::abs(st.q[l]) > lim - e.joint_margin)
      return fail(p, s,
                  fmt::format("joint {} reaches {:.1f} deg at s = {:.2f}: past the {:.0f} deg "
                              "firmware limit less joint_margin_deg {:.3g}",
                              tb.links[static_cast<std::size_t>(l)].name, st.q[l] * kDeg, s,
                              lim * kDeg, e.joint_margin * kDeg));
  }
  return true;
}

// Checks of one tick's law evaluation.
bool checkStep(const RateStep& r, const EeTrackingSpec& e, double s, EePlan& p) {
  // The end-effector rows' own singular value [m/rad] (the base-yaw row has other units).
  p.sigma_min = std::min(p.sigma_min, r.sigma_ee);
  p.speed_peak = std::max(p.speed_peak, r.task_peak);
  if (r.sigma_ee < e.singular_min)
    return fail(p, s,
                fmt::format("the planned joint path meets a dynamic singularity at s = {:.2f}: "
                            "the generalized Jacobian's smallest singular value is {:.3g}, below "
                            "singular_min {:.3g} (path-dependent workspace)",
                            s, r.sigma_ee, e.singular_min));
  if (r.task_peak > e.speed_margin * e.max_speed)
    return fail(p, s,
                fmt::format("the line needs {:.2f} deg/s of a joint at s = {:.2f}, above "
                            "speed_margin {} x max_speed_deg_s {:.3g}: lengthen the line's "
                            "duration",
                            r.task_peak * kDeg, s, e.speed_margin, e.max_speed * kDeg));
  return true;
}


// The drivers' lag seen at the end effector, and what the loop leaves of it (ee_plan.hpp, 3.).
// With dq = q_set - q the arm's lag behind its drivers' integrated setpoints, their PI
// velocity loops (B = Kt Kp, K = Kt Ki per joint, driverGains) on the planar free-floating
// inertia H*_p = Hm + H0m^T S J_b of the arm's joints give  H*_p dq'' + B dq' + K dq = 0
// between ticks, and each tick's step of the held rates steps dq' by it. Integrated by backward
// Euler (kLagSubsteps per tick); d = J*_e dq its end-effector image; the loop's residual
// e_{k+1} = (1 - g h) e_k + (d_{k+1} - d_k).
class ServoLag {
 public:
  ServoLag(const dyn::Model& m, const Testbed& tb, const EeTrackingSpec& e, double h)
      : e_(e), h_(h), na_(static_cast<Eigen::Index>(e.links.size())), Jb_(3, m.n), Js_(3, m.n),
        p_L_(m.links[static_cast<std::size_t>(e.link)].length, 0, 0) {
    B_.setZero(na_);
    K_.setZero(na_);
    dq_.setZero(na_);
    v_.setZero(na_);
    qd_prev_.setZero(na_);
    for (Eigen::Index j = 0; j < na_; ++j) {
      const DriverGains g = driverGains(tb, e.links[static_cast<std::size_t>(j)]);
      B_[j] = g.B;
      K_[j] = g.K;
    }
  }
  // At a tick: ws at the tick's state (massMatrix), qd the arm's rates held over the tick
  // (spec.links order). Advances the lag over the tick; returns the loop's residual |e| [m].
  double update(const dyn::Model& m, dyn::Workspace& ws, const Eigen::VectorXd& qd) {
    dyn::planarBaseJacobian(ws, Jb_);
    const Eigen::MatrixXd Hs =
        dyn::Hm(ws) + dyn::H0m(ws).transpose() * dyn::planarSelection() * Jb_;
    Eigen::MatrixXd H(na_, na_);
    for (Eigen::Index i = 0; i < na_; ++i)
      for (Eigen::Index j = 0; j < na_; ++j)
        H(i, j) = Hs(e_.links[static_cast<std::size_t>(i)], e_.links[static_cast<std::size_t>(j)]);
    v_ += qd - qd_prev_;
    qd_prev_ = qd;
    const double dt = h_ / kLagSubsteps;
    Eigen::MatrixXd A = H;
    A.diagonal() += dt * B_ + dt * dt * K_;
    const Eigen::LLT<Eigen::MatrixXd> llt(A);
    for (int k = 0; k < kLagSubsteps; ++k) {
      const Eigen::VectorXd a = llt.solve(-(B_.cwiseProduct(v_) + K_.cwiseProduct(dq_ + dt * v_)));
      v_ += dt * a;
      dq_ += dt * v_;
    }
    dyn::planarGeneralizedJacobian(m, ws, e_.link + 1, p_L_, Js_);
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    for (Eigen::Index j = 0; j < na_; ++j)
      d += Js_.block<2, 1>(0, e_.links[static_cast<std::size_t>(j)]) * dq_[j];
    e_res_ = (1.0 - e_.gain * h_) * e_res_ + (d - d_prev_);
    d_prev_ = d;
    return e_res_.norm();
  }

 private:
  const EeTrackingSpec& e_;
  double h_;
  Eigen::Index na_;
  Eigen::VectorXd B_, K_, dq_, v_, qd_prev_;
  Eigen::MatrixXd Jb_, Js_;
  Eigen::Vector3d p_L_;
  Eigen::Vector2d d_prev_ = Eigen::Vector2d::Zero(), e_res_ = Eigen::Vector2d::Zero();
};

}  // namespace

double EeLine::progress(double t) const {
  const double tau = std::clamp((t - start) / duration, 0.0, 1.0);
  return 0.5 * (1.0 - std::cos(M_PI * tau));
}

EeLine lineOf(const EeTrackingSpec& spec, const Scenario& s) {
  const dyn::Model m(s.testbed, dyn::gravityFor(s.testbed, BearingModel::Ideal));
  dyn::Workspace ws(m);
  const Eigen::Vector3d& b = s.base_initial;
  dyn::forwardKinematics(m, dyn::planarPose(b.x(), b.y(), b.z(), m.base_com_height),
                         s.q_initial, ws);
  EeLine l;
  l.x0 = eePosition(m, ws, spec.link);
  l.delta = spec.delta;
  l.start = spec.start;
  l.duration = spec.duration;
  return l;
}

EePlan planEeLine(const EeTrackingSpec& e, const Scenario& s) {
  const Testbed& tb = s.testbed;
  const dyn::Model m(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  dyn::Workspace ws(m);
  const EeLine line = lineOf(e, s);
  PlanState st{s.q_initial, Eigen::VectorXd::Zero(m.n), s.base_initial};
  EePlan p;
  p.sigma_min = INFINITY;
  dyn::forwardKinematics(m, dyn::planarPose(st.b.x(), st.b.y(), st.b.z(), m.base_com_height),
                         st.q, ws);
  Eigen::Vector2d rc;
  virtualManipulator(m, ws, e, rc, p);
  if (!checkReach(line, rc, e, p)) return p;
  ResolvedRate rr(m, tb, e, s.q_initial);
  const double h = 1.0 / s.ground_rate_hz, yaw_hold = e.base_yaw.value_or(s.base_initial.z());
  const double t_end = e.start + e.duration + e.settle;
  ServoLag lag(m, tb, e, h);
  double lag_err = 0.0;  // the drivers' lag the loop leaves [m]
  const bool lagging = s.devices.servo != devices::ServoMode::Ideal;  // ideal: no driver
  for (long k = 0;; ++k) {
    const double t = e.start + static_cast<double>(k) * h;
    if (t > t_end + kTimeEps) break;
    const double sp = line.progress(t);
    dyn::forwardKinematics(m, dyn::planarPose(st.b.x(), st.b.y(), st.b.z(), m.base_com_height),
                           st.q, ws);
    dyn::massMatrix(m, ws);
    const Eigen::Vector2d x = eePosition(m, ws, e.link);
    const double err = (x - line.reference(t)).norm();
    p.error_max = std::max(p.error_max, err);
    p.servo_error_max = std::max(p.servo_error_max, lag_err);
    p.predicted_error_max = std::max(p.predicted_error_max, err + lag_err);
    p.yaw_max = std::max(p.yaw_max, std::abs(wrap(st.b.z() - s.base_initial.z())));
    if (err + lag_err > e.plan_tolerance) {
      fail(p, sp,
           fmt::format("the end effector is predicted to fall {:.3g} mm off the line at s = "
                       "{:.2f} ({:.3g} mm in the plan, {:.3g} mm of the drivers' lag the loop "
                       "leaves; feasibility tolerance {:.3g} mm)",
                       (err + lag_err) * 1e3, sp, err * 1e3, lag_err * 1e3,
                       e.plan_tolerance * 1e3));
      return p;
    }
    Eigen::Vector3d v;
    v.head<2>() = (line.reference(t + h) - line.reference(t)) / h +
                  e.gain * (line.reference(t) - x);
    v[2] = e.base_yaw_gain * wrap(yaw_hold - st.b.z());
    if (!checkStep(rr.step(ws, st.q, v), e, sp, p)) return p;
    for (std::size_t j = 0; j < e.links.size(); ++j)
      st.qd_full[e.links[j]] = rr.qdot()[static_cast<Eigen::Index>(j)];
    if (lagging) lag_err = lag.update(m, ws, rr.qdot());
    if (!advance(m, ws, e, tb, h, sp, st, p)) return p;
  }
  return p;
}

}  // namespace fssim::control
