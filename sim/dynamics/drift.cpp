#include "fssim/dynamics/drift.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::dyn {

namespace {
// State sizes: pose (planar [x, y, yaw]; full [p (3), quat wxyz (4)]), then the momentum when
// it is integrated (planar [L_z, P_x, P_y]; full [L_O (3), P (3)]).
constexpr int kPlanarPose = 3;
constexpr int kFullPose = 7;
}  // namespace

DriftPropagator::DriftPropagator(const Model& model, const JointTrajectory& traj,
                                 const DriftOptions& opt, DriftTerms terms)
    : m_(model),
      traj_(traj),
      opt_(opt),
      terms_(std::move(terms)),
      ws_(model),
      q_(model.n),
      qd_(model.n),
      w_(static_cast<std::size_t>(model.n + 1), Vec6::Zero()) {
  if (traj.size() != model.n)
    throw std::invalid_argument("DriftPropagator: trajectory and model joint counts differ");
  if (integratesMomentum() && opt_.attitude == AttitudeMode::Frozen)
    throw std::invalid_argument(
        "DriftPropagator: external wrenches need the propagated attitude, not the frozen one");
  for (const ExternalWrenches* src : terms_.wrenches)
    if (src == nullptr) throw std::invalid_argument("DriftPropagator: null wrench source");
  // The largest state, so that start() never allocates.
  y_.resize(13);
}

Vec6 DriftPropagator::momentum(double t, const BasePose& pose, const Vec6& t0) {
  traj_.evaluate(t, q_, qd_);
  forwardKinematics(m_, pose, q_, ws_);
  twists(m_, t0, qd_, ws_);
  Vec6 h = momentumAbout(m_, ws_, Eigen::Vector3d::Zero());
  if (terms_.internal != nullptr) h.head<3>() += terms_.internal->angularMomentum(t, pose);
  return h;
}

BasePose DriftPropagator::poseOf(const State& y) const {
  if (opt_.dof == BaseDof::Planar) return planarPose(y[0], y[1], y[2], z_);
  BasePose p;
  p.p_I_B = y.head<3>();
  p.R_IB = Eigen::Quaterniond(y[3], y[4], y[5], y[6]).normalized().toRotationMatrix();
  return p;
}

Vec6 DriftPropagator::momentumOf(const State& y) const {
  if (!integratesMomentum()) return h_O_;
  Vec6 h = Vec6::Zero();
  if (opt_.dof == BaseDof::Planar) {
    h[2] = y[3];
    h[3] = y[4];
    h[4] = y[5];
  } else {
    h = y.segment<6>(7);
  }
  return h;
}

Vec6 DriftPropagator::twistAt(double t, const State& y) {
  traj_.evaluate(t, q_, qd_);
  BasePose pose = poseOf(y);
  if (opt_.attitude == AttitudeMode::Frozen) pose.R_IB = R_frozen_;
  forwardKinematics(m_, pose, q_, ws_);
  massMatrix(m_, ws_);
  // Momentum moved from the I origin to the base CoM (thesis Eq. 29 with non-zero momentum),
  // less what the internal rotor carries.
  const Vec6 h_O = momentumOf(y);
  Vec6 h0 = h_O;
  h0.head<3>() -= pose.p_I_B.cross(h_O.tail<3>());
  if (terms_.internal != nullptr) h0.head<3>() -= terms_.internal->angularMomentum(t, pose);
  Vec6 t0;
  if (opt_.dof == BaseDof::Planar)
    t0 = planarSelection() * planarBaseRateFromMomentum(ws_, qd_, h0);
  else
    t0 = baseTwistFromMomentum(ws_, qd_, h0);
  // The wrench sources see the body twists of this state.
  if (integratesMomentum()) twists(m_, t0, qd_, ws_);
  return t0;
}

Vec6 DriftPropagator::momentumRate(double t) {
  const int nb = m_.n + 1;
  Vec6 w_O = Vec6::Zero();
  for (ExternalWrenches* src : terms_.wrenches) {
    src->wrenches(t, ws_, std::span<Vec6>(w_));
    for (int b = 0; b < nb; ++b) {
      const Vec6& w = w_[static_cast<std::size_t>(b)];
      const Eigen::Vector3d& r = ws_.body[static_cast<std::size_t>(b)].r_I;
      w_O.head<3>() += w.head<3>() + r.cross(w.tail<3>());
      w_O.tail<3>() += w.tail<3>();
    }
  }
  // Gravity at each CoM (the planar rows S^T never see it).
  if (m_.gravity_I.squaredNorm() > 0.0) {
    for (int b = 0; b < nb; ++b) {
      const double mass = b == 0 ? m_.base_mass : m_.links[static_cast<std::size_t>(b - 1)].mass;
      const Eigen::Vector3d f = mass * m_.gravity_I;
      w_O.head<3>() += ws_.body[static_cast<std::size_t>(b)].r_I.cross(f);
      w_O.tail<3>() += f;
    }
  }
  return w_O;
}

void DriftPropagator::rhs(double t, const State& y, State& ydot) {
  const Vec6 t0 = twistAt(t, y);
  const bool integrated = integratesMomentum();
  const Vec6 hdot = integrated ? momentumRate(t) : Vec6::Zero();
  if (opt_.dof == BaseDof::Planar) {
    ydot.head<3>() << t0[3], t0[4], t0[2];
    if (integrated) ydot.tail<3>() << hdot[2], hdot[3], hdot[4];
    return;
  }
  // pdot = rdot_0; quaternion derivative 1/2 (0, omega_I) (x) q; momentum balance.
  const Eigen::Vector3d w = t0.head<3>();
  const double qw = y[3];
  const Eigen::Vector3d qv = y.segment<3>(4);
  ydot.head<3>() = t0.tail<3>();
  ydot[3] = -0.5 * w.dot(qv);
  ydot.segment<3>(4) = 0.5 * (qw * w + w.cross(qv));
  if (integrated) ydot.segment<6>(7) = hdot;
}

void DriftPropagator::start(double t, const BasePose& pose0, double yaw0, const Vec6& h_O) {
  t_ = t;
  h_O_ = h_O;
  R_frozen_ = pose0.R_IB;
  z_ = pose0.p_I_B.z();
  const int extra = integratesMomentum() ? 3 : 0;
  if (opt_.dof == BaseDof::Planar) {
    y_.resize(kPlanarPose + extra);
    y_.head<3>() << pose0.p_I_B.x(), pose0.p_I_B.y(), yaw0;
    if (extra > 0) y_.tail<3>() << h_O[2], h_O[3], h_O[4];
  } else {
    y_.resize(kFullPose + 2 * extra);
    Eigen::Quaterniond q(pose0.R_IB);
    q.normalize();
    y_.head<7>() << pose0.p_I_B, q.w(), q.x(), q.y(), q.z();
    if (extra > 0) y_.tail<6>() = h_O;
  }
  stats_ = Dopri5Stats{};
}

DriftSample DriftPropagator::advance(double t_out) {
  if (t_out < t_) throw std::invalid_argument("DriftPropagator: output times must ascend");
  auto f = [this](double t, const State& s, State& sd) { rhs(t, s, sd); };
  auto project = [](State& s) { s.segment<4>(3).normalize(); };
  // Integrate piecewise between breakpoints so that every step sees a smooth input.
  const std::vector<double>& bp = traj_.breakpoints();
  auto it = std::upper_bound(bp.begin(), bp.end(), t_);
  while (t_ < t_out) {
    const double t_next = (it != bp.end() && *it < t_out) ? *it++ : t_out;
    if (opt_.dof == BaseDof::Full)
      dopri5(f, t_, t_next, y_, opt_.ode, stats_, project);
    else
      dopri5(f, t_, t_next, y_, opt_.ode, stats_, NoProjection{});
    t_ = t_next;
  }
  return sample(t_out);
}

DriftSample DriftPropagator::sample(double t) {
  DriftSample s;
  s.t = t;
  s.pose = poseOf(y_);
  s.yaw = opt_.dof == BaseDof::Planar ? y_[2] : std::atan2(s.pose.R_IB(1, 0), s.pose.R_IB(0, 0));
  s.t0 = twistAt(t, y_);
  s.h_O = momentumOf(y_);
  return s;
}

std::vector<DriftSample> DriftPropagator::run(double t_begin, const BasePose& pose0, double yaw0,
                                              const Vec6& h_O, const std::vector<double>& times) {
  start(t_begin, pose0, yaw0, h_O);
  std::vector<DriftSample> out;
  out.reserve(times.size());
  for (double t_out : times) out.push_back(advance(t_out));
  return out;
}

}  // namespace fssim::dyn
