#include "fssim/simulation/capture.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>


namespace fssim {

namespace {

// Slack when the step time meets the commanded latch time [s].
constexpr double kTimeEps = 1e-9;
constexpr double kDeg = M_PI / 180.0;

// Velocity of the material point at world position p of body b, in I [m/s].
Eigen::Vector3d pointVelocity(const mjModel* m, const mjData* d, int b, const mjtNum* p) {
  mjtNum vel[6];
  mj_objectVelocity(m, d, mjOBJ_BODY, b, vel, 0);  // [omega; v] at the body's CoM, in I
  const Eigen::Map<const Eigen::Vector3d> w(vel), v(vel + 3), c(d->xipos + 3 * b), x(p);
  return v + w.cross(x - c);
}

// CoM velocity (x, y) and yaw rate of body b.
Eigen::Vector3d planarTwist(const mjModel* m, const mjData* d, int b) {
  mjtNum vel[6];
  mj_objectVelocity(m, d, mjOBJ_BODY, b, vel, 0);
  return {vel[3], vel[4], vel[2]};
}

}  // namespace

const char* toString(CaptureResult::State s) {
  switch (s) {
    case CaptureResult::State::Approach:
      return "approach";
    case CaptureResult::State::Closing:
      return "closing";
    case CaptureResult::State::Latched:
      return "latched";
    case CaptureResult::State::Failed:
      return "failed";
  }
  return "?";
}

CaptureMonitor::CaptureMonitor(const CaptureSpec& spec, const CompiledModel& cm) : spec_(spec) {
  const ModelIndex& ix = cm.index();
  const Testbed& tb = cm.testbed();
  const auto t = static_cast<std::size_t>(
      std::find(ix.tool_link.begin(), ix.tool_link.end(), spec.tool) - ix.tool_link.begin());
  const auto v = static_cast<std::size_t>(spec.vehicle);
  tool_body_ = ix.link_body[static_cast<std::size_t>(spec.tool)];
  target_body_ = ix.vehicle_body[v];
  base_body_ = ix.base_body;
  tool_site_ = ix.tool_site[t];
  capture_site_ = ix.fixture_site[v];
  weld_ = ix.capture_weld[t * tb.vehicles.size() + v];
  first_link_body_ = *std::min_element(ix.link_body.begin(), ix.link_body.end());
  last_link_body_ = *std::max_element(ix.link_body.begin(), ix.link_body.end());
  closing_time_ = tb.links[static_cast<std::size_t>(spec.tool)].tool.closing_time;
  r_.vehicle = tb.vehicles[v].name;
  r_.tool = tb.links[static_cast<std::size_t>(spec.tool)].name;
  r_.peak_torque.assign(static_cast<std::size_t>(tb.numJoints()), 0.0);
}

void CaptureMonitor::reset() {
  CaptureResult fresh;
  fresh.vehicle = r_.vehicle;
  fresh.tool = r_.tool;
  fresh.peak_torque.assign(r_.peak_torque.size(), 0.0);
  r_ = fresh;
  touched_ = false;
}

CaptureGeometry CaptureMonitor::geometry(const mjModel* m, const mjData* d) const {
  const mjtNum* pT = d->site_xpos + 3 * tool_site_;
  const mjtNum* pC = d->site_xpos + 3 * capture_site_;
  const Eigen::Map<const Eigen::Vector3d> a(pT), b(pC);
  // Site frames: column 0 of the row-major site_xmat is (R00, R10, R20).
  const mjtNum* RT = d->site_xmat + 9 * tool_site_;
  const mjtNum* RC = d->site_xmat + 9 * capture_site_;
  const Eigen::Vector3d xT(RT[0], RT[3], RT[6]), nC(-RC[0], -RC[3], -RC[6]);
  CaptureGeometry g;
  g.distance = (a - b).norm();
  g.angle = std::abs(std::atan2(xT.cross(nC).z(), xT.dot(nC)));
  g.speed = (pointVelocity(m, d, tool_body_, pT) - pointVelocity(m, d, target_body_, pC)).norm();
  return g;
}

bool CaptureMonitor::inEnvelope(const CaptureGeometry& g, std::string* why) const {
  const CaptureEnvelope& e = spec_.envelope;
  if (g.distance > e.position) {
    if (why)
      *why = fmt::format("outside the envelope: the tool is {:.4g} m from the capture point "
                         "(at most {:.4g} m)",
                         g.distance, e.position);
    return false;
  }
  if (g.angle > e.angle) {
    if (why)
      *why = fmt::format("outside the envelope: the tool is {:.4g} deg off the capture axis "
                         "(at most {:.4g} deg)",
                         g.angle / kDeg, e.angle / kDeg);
    return false;
  }
  if (g.speed > e.speed) {
    if (why)
      *why = fmt::format("outside the envelope: relative speed {:.4g} m/s (at most {:.4g} m/s)",
                         g.speed, e.speed);
    return false;
  }
  return true;
}

bool CaptureMonitor::touching(const mjModel* m, const mjData* d) const {
  for (int i = 0; i < d->ncon; ++i) {
    const int b1 = m->geom_bodyid[d->contact[i].geom1], b2 = m->geom_bodyid[d->contact[i].geom2];
    const auto servicer = [&](int b) { return b >= first_link_body_ && b <= last_link_body_; };
    if ((b1 == target_body_ && servicer(b2)) || (b2 == target_body_ && servicer(b1))) return true;
  }
  return false;
}

void CaptureMonitor::fail(double t, const CaptureGeometry& g, const std::string& why) {
  r_.state = CaptureResult::State::Failed;
  r_.at_latch = g;
  if (std::isnan(r_.t_command)) r_.t_command = t;
  r_.reason = why;
}

// The weld of tool link (body1) and target (body2) on, with the relative pose of now.
void CaptureMonitor::latch(mjModel* m, const mjData* d, double t, const CaptureGeometry& g) {
  mjtNum* D = m->eq_data + mjNEQDATA * weld_;
  const int b1 = m->eq_obj1id[weld_], b2 = m->eq_obj2id[weld_];
  mjtNum anchor[3], diff[3], q1inv[4];
  mju_rotVecMat(anchor, D, d->xmat + 9 * b2);
  for (int k = 0; k < 3; ++k) diff[k] = d->xpos[3 * b2 + k] + anchor[k] - d->xpos[3 * b1 + k];
  mju_rotVecMatT(D + 3, diff, d->xmat + 9 * b1);
  mju_negQuat(q1inv, d->xquat + 4 * b1);
  mju_mulQuat(D + 6, q1inv, d->xquat + 4 * b2);
  m->eq_active[weld_] = 1;
  r_.state = CaptureResult::State::Latched;
  r_.t_latch = t;
  r_.at_latch = g;
  target_p0_ = m->body_mass[target_body_] * planarTwist(m, d, target_body_);
  base_twist0_ = planarTwist(m, d, base_body_);
}

void CaptureMonitor::trackWindow(const mjModel* m, const mjData* d, double t,
                                 const std::vector<double>& tau) {
  for (std::size_t i = 0; i < tau.size(); ++i)
    r_.peak_torque[i] = std::max(r_.peak_torque[i], std::abs(tau[i]));
  if (r_.window_complete) return;
  const Eigen::Vector3d p = m->body_mass[target_body_] * planarTwist(m, d, target_body_);
  r_.impulse = Eigen::Vector3d(p.x() - target_p0_.x(), p.y() - target_p0_.y(), 0.0);
  r_.base_dtwist = planarTwist(m, d, base_body_) - base_twist0_;
  if (t >= r_.t_latch + spec_.settle - kTimeEps) r_.window_complete = true;
}

bool CaptureMonitor::afterStep(mjModel* m, const mjData* d, double t,
                               const std::vector<double>& tau) {
  using S = CaptureResult::State;
  if (r_.state == S::Failed) return false;
  if (r_.state == S::Latched) {
    trackWindow(m, d, t, tau);
    return false;
  }
  const CaptureGeometry g = geometry(m, d);
  const bool touch = touching(m, d);
  if (touch && !touched_ && std::isnan(r_.t_first_contact)) r_.t_first_contact = t;
  const bool separated = touched_ && !touch;
  touched_ = touch;
  if (r_.state == S::Closing) {
    if (t < r_.t_command + closing_time_ - kTimeEps) return false;
    std::string why;
    if (!inEnvelope(g, &why)) {
      fail(t, g, "moved out while the jaws closed: " + why);
      return false;
    }
    latch(m, d, t, g);
    return true;
  }
  // The trigger: commanded, the first step at or after `at`; automatic, the first step the
  // tool is within `position` of the capture point. A bounce fails an automatic capture.
  const bool commanded = spec_.at.has_value();
  if (commanded ? t < *spec_.at - kTimeEps : g.distance > spec_.envelope.position) {
    if (!commanded && separated) {
      std::string why;
      inEnvelope(g, &why);
      fail(t, g, fmt::format("bounce: the servicer touched the target at t = {:.4g} s and "
                             "separated at t = {:.4g} s before the latch could trigger ({})",
                             r_.t_first_contact, t, why));
    }
    return false;
  }
  std::string why;
  if (!inEnvelope(g, &why)) {
    fail(t, g, why);
    return false;
  }
  r_.t_command = t;
  if (closing_time_ > 0) {
    r_.state = S::Closing;
    return false;
  }
  latch(m, d, t, g);
  return true;
}

CaptureResult CaptureMonitor::resultAtEnd(double t) const {
  CaptureResult r = r_;
  if (r.state != CaptureResult::State::Approach && r.state != CaptureResult::State::Closing)
    return r;
  const bool closing = r.state == CaptureResult::State::Closing;
  r.state = CaptureResult::State::Failed;
  r.reason = fmt::format("no latch by the end of the run (t = {:.4g} s){}", t,
                         closing     ? ": it ended while the tool closed"
                         : spec_.at ? ""
                                    : ": the tool never came inside the envelope");
  // No latch and no failure judged: no geometry of one (0 would read as a perfect alignment).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.at_latch.distance = r.at_latch.angle = r.at_latch.speed = nan;
  return r;
}

std::vector<std::string> CaptureMonitor::columns() {
  return {"capture_distance", "capture_angle", "capture_speed", "capture_latched"};
}

void CaptureMonitor::sample(const mjModel* m, const mjData* d, double* out) const {
  const CaptureGeometry g = geometry(m, d);
  out[0] = g.distance;
  out[1] = g.angle;
  out[2] = g.speed;
  out[3] = r_.latched() ? 1.0 : 0.0;
}

Eigen::Vector3d planarMomentum(const mjModel* m, mjData* d, const Eigen::Vector2d& o) {
  mj_subtreeVel(m, d);
  const double M = m->body_subtreemass[0];
  const Eigen::Map<const Eigen::Vector3d> vc(d->subtree_linvel), Lc(d->subtree_angmom),
      c(d->subtree_com);
  const Eigen::Vector3d P = M * vc;
  const Eigen::Vector2d r = c.head<2>() - o;
  return {P.x(), P.y(), Lc.z() + r.x() * P.y() - r.y() * P.x()};
}

LatchPrediction predictLatchedTwists(const CompiledModel& cm, const mjModel* m, const mjData* d,
                                     mjData* scratch, int tool_link, int vehicle,
                                     const Eigen::Vector3d& h_before) {
  const ModelIndex& ix = cm.index();
  if (ix.free_base) throw std::invalid_argument("the latch prediction needs ideal bearings");
  const int tool = ix.link_body[static_cast<std::size_t>(tool_link)];
  const int target = ix.vehicle_body[static_cast<std::size_t>(vehicle)];
  const int tdof = ix.vehicle_dof[static_cast<std::size_t>(vehicle)];
  mju_copy(scratch->qpos, d->qpos, m->nq);
  mju_copy(scratch->qvel, d->qvel, m->nv);
  // The combined system's state for base twist v: the target moving with the tool link.
  const auto state = [&](const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) scratch->qvel[ix.base_dof + k] = v[k];
    for (int k = 0; k < 3; ++k) scratch->qvel[tdof + k] = 0.0;
    mj_forward(m, scratch);
    const Eigen::Vector3d vt = pointVelocity(m, scratch, tool, scratch->xipos + 3 * target);
    mjtNum vel[6];
    mj_objectVelocity(m, scratch, mjOBJ_BODY, tool, vel, 0);
    const Eigen::Vector3d tw(vt.x(), vt.y(), vel[2]);
    for (int k = 0; k < 3; ++k) scratch->qvel[tdof + k] = tw[k];
    mj_forward(m, scratch);
    return std::make_pair(planarMomentum(m, scratch), tw);
  };
  const Eigen::Vector3d h0 = state(Eigen::Vector3d::Zero()).first;
  Eigen::Matrix3d H;
  for (int k = 0; k < 3; ++k) H.col(k) = state(Eigen::Vector3d::Unit(k)).first - h0;
  LatchPrediction p;
  p.base = H.fullPivLu().solve(h_before - h0);
  p.target = state(p.base).second;
  return p;
}

void applyLatchImpulse(const mjModel* m, mjData* d, int weld) {
  const int nv = m->nv;
  const int b1 = m->eq_obj1id[weld], b2 = m->eq_obj2id[weld];
  // The anchor in I (body2's point; body1's coincides at the latch).
  mjtNum p[3];
  mju_rotVecMat(p, m->eq_data + mjNEQDATA * weld, d->xmat + 9 * b2);
  for (int k = 0; k < 3; ++k) p[k] += d->xpos[3 * b2 + k];
  std::vector<mjtNum> jp1(3 * nv), jr1(3 * nv), jp2(3 * nv), jr2(3 * nv);
  mj_jac(m, d, jp1.data(), jr1.data(), p, b1);
  mj_jac(m, d, jp2.data(), jr2.data(), p, b2);
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMat J(6, nv);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < nv; ++i) {
      J(k, i) = jp1[static_cast<std::size_t>(k * nv + i)] - jp2[static_cast<std::size_t>(k * nv + i)];
      J(3 + k, i) =
          jr1[static_cast<std::size_t>(k * nv + i)] - jr2[static_cast<std::size_t>(k * nv + i)];
    }
  RowMat X(6, nv);  // rows: M^-1 J^T columns
  mj_solveM(m, d, X.data(), J.data(), 6);
  const Eigen::MatrixXd A = J * X.transpose();
  const Eigen::Map<Eigen::VectorXd> v(d->qvel, nv);
  const Eigen::VectorXd lambda = A.completeOrthogonalDecomposition().solve(J * v);
  const Eigen::VectorXd dv = -X.transpose() * lambda;
  for (int i = 0; i < nv; ++i) d->qvel[i] += dv[i];
  mj_forward(m, d);
}

}  // namespace fssim
