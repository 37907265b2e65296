#include "fssim/control/ee_plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fssim/control/resolved_rate.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::control {

namespace {
constexpr double kTimeEps = 1e-9;
constexpr int kSubsteps = 5;       // midpoint steps of the base per ground-station tick
constexpr int kReachSamples = 400;  // points of the line checked against the reach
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
    p.yaw_max = std::max(p.yaw_max, std::abs(wrap(st.b.z() - s.base_initial.z())));
    if (err > e.plan_tolerance) {
      fail(p, sp,
           fmt::format("the planned end effector falls {:.3g} mm off the line at s = {:.2f} "
                       "(feasibility tolerance {:.3g} mm)",
                       err * 1e3, sp, e.plan_tolerance * 1e3));
      return p;
    }
    Eigen::Vector3d v;
    v.head<2>() = (line.reference(t + h) - line.reference(t)) / h +
                  e.gain * (line.reference(t) - x);
    v[2] = e.base_yaw_gain * wrap(yaw_hold - st.b.z());
    if (!checkStep(rr.step(ws, st.q, v), e, sp, p)) return p;
    for (std::size_t j = 0; j < e.links.size(); ++j)
      st.qd_full[e.links[j]] = rr.qdot()[static_cast<Eigen::Index>(j)];
    if (!advance(m, ws, e, tb, h, sp, st, p)) return p;
  }
  return p;
}

}  // namespace fssim::control
