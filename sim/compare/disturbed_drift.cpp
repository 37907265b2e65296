#include "fssim/compare/disturbed_drift.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::compare {

namespace {
// Planar state [x, y, yaw, L_z, P_x, P_y]; full state [p (3), quat wxyz (4), L_O (3), P (3)].
constexpr int kPlanarSize = 6;
constexpr int kFullSize = 13;
}  // namespace

DisturbedDriftPropagator::DisturbedDriftPropagator(const dyn::Model& model,
                                                   const dyn::JointTrajectory& traj,
                                                   const devices::DisturbanceModel* dist,
                                                   const dyn::DriftOptions& opt)
    : m_(model),
      traj_(traj),
      dist_(dist),
      opt_(opt),
      ws_(model),
      q_(model.n),
      qd_(model.n),
      kin_(static_cast<std::size_t>(model.n + 1)),
      wrench_(static_cast<std::size_t>(model.n + 1), devices::Wrench::Zero()) {
  if (traj.size() != model.n)
    throw std::invalid_argument(
        "DisturbedDriftPropagator: trajectory and model joint counts differ");
  if (dist_ != nullptr && dist_->numBodies() != model.n + 1)
    throw std::invalid_argument(
        "DisturbedDriftPropagator: disturbance model and model bodies differ");
}

dyn::Vec6 DisturbedDriftPropagator::momentum(double t, const dyn::BasePose& pose,
                                             const dyn::Vec6& t0) {
  traj_.evaluate(t, q_, qd_);
  dyn::forwardKinematics(m_, pose, q_, ws_);
  dyn::twists(m_, t0, qd_, ws_);
  return dyn::momentumAbout(m_, ws_, Eigen::Vector3d::Zero());
}

dyn::BasePose DisturbedDriftPropagator::poseOf(const State& y) const {
  if (opt_.dof == dyn::BaseDof::Planar) return dyn::planarPose(y[0], y[1], y[2], z_);
  dyn::BasePose p;
  p.p_I_B = y.head<3>();
  p.R_IB = Eigen::Quaterniond(y[3], y[4], y[5], y[6]).normalized().toRotationMatrix();
  return p;
}

dyn::Vec6 DisturbedDriftPropagator::momentumOf(const State& y) const {
  dyn::Vec6 h = dyn::Vec6::Zero();
  if (opt_.dof == dyn::BaseDof::Planar) {
    h[2] = y[3];
    h[3] = y[4];
    h[4] = y[5];
  } else {
    h = y.segment<6>(7);
  }
  return h;
}

dyn::Vec6 DisturbedDriftPropagator::twistAt(double t, const State& y) {
  traj_.evaluate(t, q_, qd_);
  const dyn::BasePose pose = poseOf(y);
  dyn::forwardKinematics(m_, pose, q_, ws_);
  dyn::massMatrix(m_, ws_);
  // Momentum moved from the I origin to the base CoM (thesis Eq. 29 with non-zero momentum).
  const dyn::Vec6 h_O = momentumOf(y);
  dyn::Vec6 h0 = h_O;
  h0.head<3>() -= pose.p_I_B.cross(h_O.tail<3>());
  dyn::Vec6 t0;
  if (opt_.dof == dyn::BaseDof::Planar)
    t0 = dyn::planarSelection() * dyn::planarBaseRateFromMomentum(ws_, qd_, h0);
  else
    t0 = dyn::baseTwistFromMomentum(ws_, qd_, h0);
  dyn::twists(m_, t0, qd_, ws_);
  return t0;
}

dyn::Vec6 DisturbedDriftPropagator::externalWrenchAboutOrigin() {
  const int nb = m_.n + 1;
  dyn::Vec6 w_O = dyn::Vec6::Zero();
  if (dist_ != nullptr && dist_->active()) {
    // The disturbance model sees each body's frame, CoM and velocities in I.
    for (int b = 0; b < nb; ++b) {
      const dyn::BodyState& bs = ws_.body[static_cast<std::size_t>(b)];
      devices::BodyKinematics& k = kin_[static_cast<std::size_t>(b)];
      k.R_IB = bs.R_IL;
      k.p_I = bs.o_I;
      k.p_I_com = bs.r_I;
      k.v_I_com = bs.v;
      k.omega_I = bs.omega;
    }
    dist_->wrenches(std::span<const devices::BodyKinematics>(kin_),
                    std::span<devices::Wrench>(wrench_));
    for (int b = 0; b < nb; ++b) {
      const devices::Wrench& w = wrench_[static_cast<std::size_t>(b)];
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

void DisturbedDriftPropagator::rhs(double t, const State& y, State& ydot) {
  const dyn::Vec6 t0 = twistAt(t, y);
  const dyn::Vec6 hdot = externalWrenchAboutOrigin();
  if (opt_.dof == dyn::BaseDof::Planar) {
    ydot << t0[3], t0[4], t0[2], hdot[2], hdot[3], hdot[4];
    return;
  }
  // pdot = rdot_0; quaternion derivative 1/2 (0, omega_I) (x) q; momentum balance.
  const Eigen::Vector3d w = t0.head<3>();
  const double qw = y[3];
  const Eigen::Vector3d qv = y.segment<3>(4);
  ydot.head<3>() = t0.tail<3>();
  ydot[3] = -0.5 * w.dot(qv);
  ydot.segment<3>(4) = 0.5 * (qw * w + w.cross(qv));
  ydot.segment<6>(7) = hdot;
}

std::vector<dyn::DriftSample> DisturbedDriftPropagator::run(double t_begin,
                                                            const dyn::BasePose& pose0, double yaw0,
                                                            const dyn::Vec6& h_O,
                                                            const std::vector<double>& times) {
  z_ = pose0.p_I_B.z();
  State y;
  if (opt_.dof == dyn::BaseDof::Planar) {
    y.resize(kPlanarSize);
    y << pose0.p_I_B.x(), pose0.p_I_B.y(), yaw0, h_O[2], h_O[3], h_O[4];
  } else {
    y.resize(kFullSize);
    Eigen::Quaterniond q(pose0.R_IB);
    q.normalize();
    y << pose0.p_I_B, q.w(), q.x(), q.y(), q.z(), h_O;
  }
  auto f = [this](double t, const State& s, State& sd) { rhs(t, s, sd); };
  auto project = [this](State& s) {
    if (opt_.dof == dyn::BaseDof::Full) s.segment<4>(3).normalize();
  };
  const std::vector<double>& bp = traj_.breakpoints();
  stats_ = dyn::Dopri5Stats{};
  std::vector<dyn::DriftSample> out;
  out.reserve(times.size());
  double t = t_begin;
  for (double t_out : times) {
    if (t_out < t)
      throw std::invalid_argument("DisturbedDriftPropagator: output times must ascend");
    // Piecewise between breakpoints, so that every step sees a smooth joint trajectory.
    auto it = std::upper_bound(bp.begin(), bp.end(), t);
    while (t < t_out) {
      const double t_next = (it != bp.end() && *it < t_out) ? *it++ : t_out;
      if (opt_.dof == dyn::BaseDof::Full)
        dyn::dopri5(f, t, t_next, y, opt_.ode, stats_, project);
      else
        dyn::dopri5(f, t, t_next, y, opt_.ode, stats_, dyn::NoProjection{});
      t = t_next;
    }
    dyn::DriftSample s;
    s.t = t_out;
    s.pose = poseOf(y);
    s.yaw =
        opt_.dof == dyn::BaseDof::Planar ? y[2] : std::atan2(s.pose.R_IB(1, 0), s.pose.R_IB(0, 0));
    s.t0 = twistAt(t_out, y);
    out.push_back(s);
  }
  h_end_ = momentumOf(y);
  return out;
}

}  // namespace fssim::compare
