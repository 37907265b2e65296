#include "fssim/dynamics/drift.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::dyn {

HermiteTrajectory::HermiteTrajectory(std::vector<double> t, Eigen::MatrixXd q,
                                     Eigen::MatrixXd qdot)
    : t_(std::move(t)), q_(std::move(q)), qd_(std::move(qdot)) {
  if (t_.size() < 2 || static_cast<Eigen::Index>(t_.size()) != q_.cols() ||
      q_.cols() != qd_.cols() || q_.rows() != qd_.rows())
    throw std::invalid_argument("HermiteTrajectory: need K >= 2 samples of matching sizes");
  for (std::size_t k = 1; k < t_.size(); ++k)
    if (!(t_[k] > t_[k - 1]))
      throw std::invalid_argument("HermiteTrajectory: sample times must increase");
}

void HermiteTrajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q,
                                 Eigen::Ref<Eigen::VectorXd> qdot) const {
  // Segment k with t_k <= t < t_{k+1}; try the previous one and its neighbour first.
  std::size_t k = last_;
  const std::size_t K = t_.size();
  if (!(k + 1 < K && t_[k] <= t && t < t_[k + 1])) {
    if (k + 2 < K && t_[k + 1] <= t && t < t_[k + 2]) {
      ++k;
    } else {
      const auto it = std::upper_bound(t_.begin(), t_.end(), t);
      k = it == t_.begin() ? 0 : static_cast<std::size_t>(it - t_.begin()) - 1;
      k = std::min(k, K - 2);
    }
  }
  last_ = k;
  const double h = t_[k + 1] - t_[k];
  const double s = (t - t_[k]) / h;
  const double s2 = s * s, s3 = s2 * s;
  // Hermite basis and its derivative in s.
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
               d11 = 3 * s2 - 2 * s;
  const auto k0 = static_cast<Eigen::Index>(k);
  q = h00 * q_.col(k0) + (h10 * h) * qd_.col(k0) + h01 * q_.col(k0 + 1) +
      (h11 * h) * qd_.col(k0 + 1);
  qdot = (d00 / h) * q_.col(k0) + d10 * qd_.col(k0) + (d01 / h) * q_.col(k0 + 1) +
         d11 * qd_.col(k0 + 1);
}

DriftPropagator::DriftPropagator(const Model& model, const JointTrajectory& traj,
                                 const DriftOptions& opt)
    : m_(model), traj_(traj), opt_(opt), ws_(model), q_(model.n), qd_(model.n) {
  if (traj.size() != model.n)
    throw std::invalid_argument("DriftPropagator: trajectory and model joint counts differ");
}

Vec6 DriftPropagator::momentum(double t, const BasePose& pose, const Vec6& t0) {
  traj_.evaluate(t, q_, qd_);
  forwardKinematics(m_, pose, q_, ws_);
  twists(m_, t0, qd_, ws_);
  return momentumAbout(m_, ws_, Eigen::Vector3d::Zero());
}

BasePose DriftPropagator::poseOf(const State& y) const {
  if (opt_.dof == BaseDof::Planar) return planarPose(y[0], y[1], y[2], z_);
  BasePose p;
  p.p_I_B = y.head<3>();
  p.R_IB = Eigen::Quaterniond(y[3], y[4], y[5], y[6]).normalized().toRotationMatrix();
  return p;
}

Vec6 DriftPropagator::twistAt(double t, const State& y) {
  traj_.evaluate(t, q_, qd_);
  BasePose pose = poseOf(y);
  if (opt_.attitude == AttitudeMode::Frozen) pose.R_IB = R_frozen_;
  forwardKinematics(m_, pose, q_, ws_);
  massMatrix(m_, ws_);
  // Conserved momentum moved from the I origin to the base CoM.
  const Eigen::Vector3d& r0 = pose.p_I_B;
  Vec6 h0 = h_O_;
  h0.head<3>() -= r0.cross(h_O_.tail<3>());
  if (opt_.dof == BaseDof::Planar) return planarSelection() * planarBaseRateFromMomentum(ws_, qd_, h0);
  return baseTwistFromMomentum(ws_, qd_, h0);
}

void DriftPropagator::rhs(double t, const State& y, State& ydot) {
  const Vec6 t0 = twistAt(t, y);
  const Eigen::Vector3d w = t0.head<3>();
  if (opt_.dof == BaseDof::Planar) {
    ydot << t0[3], t0[4], t0[2];
    return;
  }
  // pdot = rdot_0; quaternion qdot = 1/2 (0, omega_I) (x) q.
  const double qw = y[3];
  const Eigen::Vector3d qv = y.segment<3>(4);
  ydot.head<3>() = t0.tail<3>();
  ydot[3] = -0.5 * w.dot(qv);
  ydot.segment<3>(4) = 0.5 * (qw * w + w.cross(qv));
}

std::vector<DriftSample> DriftPropagator::run(double t_begin, const BasePose& pose0, double yaw0,
                                              const Vec6& h_O, const std::vector<double>& times) {
  h_O_ = h_O;
  R_frozen_ = pose0.R_IB;
  z_ = pose0.p_I_B.z();
  State y;
  if (opt_.dof == BaseDof::Planar) {
    y.resize(3);
    y << pose0.p_I_B.x(), pose0.p_I_B.y(), yaw0;
  } else {
    y.resize(7);
    Eigen::Quaterniond q(pose0.R_IB);
    q.normalize();
    y << pose0.p_I_B, q.w(), q.x(), q.y(), q.z();
  }
  auto f = [this](double t, const State& s, State& sd) { rhs(t, s, sd); };
  auto project = [this](State& s) {
    if (opt_.dof == BaseDof::Full) s.segment<4>(3).normalize();
  };
  const std::vector<double>& bp = traj_.breakpoints();
  stats_ = Dopri5Stats{};
  std::vector<DriftSample> out;
  out.reserve(times.size());
  double t = t_begin;
  for (double t_out : times) {
    if (t_out < t) throw std::invalid_argument("DriftPropagator: output times must ascend");
    // Integrate piecewise between breakpoints so that every step sees a smooth input.
    auto it = std::upper_bound(bp.begin(), bp.end(), t);
    while (t < t_out) {
      const double t_next = (it != bp.end() && *it < t_out) ? *it++ : t_out;
      if (opt_.dof == BaseDof::Full)
        dopri5(f, t, t_next, y, opt_.ode, stats_, project);
      else
        dopri5(f, t, t_next, y, opt_.ode, stats_, NoProjection{});
      t = t_next;
    }
    DriftSample s;
    s.t = t_out;
    s.pose = poseOf(y);
    s.yaw = opt_.dof == BaseDof::Planar ? y[2] : std::atan2(s.pose.R_IB(1, 0), s.pose.R_IB(0, 0));
    s.t0 = twistAt(t_out, y);
    out.push_back(s);
  }
  return out;
}

}  // namespace fssim::dyn
