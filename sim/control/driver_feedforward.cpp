#include "control/driver_feedforward.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "fssim/devices/servo_drive.hpp"
#include "fssim/dynamics/inverse_dynamics.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::control {

namespace {
constexpr double kDiffStep = 0.01;  // [s] central differences of the trajectory
}  // namespace

DriverGains driverGains(const Testbed& tb, int link) {
  const devices::ServoSI si = devices::servoSI(tb.links[static_cast<std::size_t>(link)].servo);
  return {si.Kt * si.Kp, si.Kt * si.Ki};
}

DriverFeedforward::DriverFeedforward(const Scenario& s, Trajectory q_d)
    : m_(std::make_unique<dyn::Model>(s.testbed, dyn::gravityFor(s.testbed, BearingModel::Ideal))),
      qd_(std::move(q_d)),
      active_(s.devices.servo != devices::ServoMode::Ideal) {
  ws_ = std::make_unique<dyn::Workspace>(*m_);
  const int n = m_->n;
  B_.setZero(n);
  K_.setZero(n);
  for (int i = 0; i < n; ++i) {
    const DriverGains g = driverGains(s.testbed, i);
    B_[i] = g.B;
    K_[i] = g.K;
  }
  delta_.setZero(n);
  q_.setZero(n);
  qp_.setZero(n);
  qm_.setZero(n);
  qdot_.setZero(n);
  qddot_.setZero(n);
  c_.setZero(6 + n);
  tau_.setZero(n);
}

DriverFeedforward::~DriverFeedforward() = default;

const Eigen::VectorXd& DriverFeedforward::torques(double t, const Eigen::Vector3d* w_B) {
  qd_(t, q_);
  qd_(t + kDiffStep, qp_);
  qd_(t - kDiffStep, qm_);
  qdot_ = (qp_ - qm_) / (2.0 * kDiffStep);
  qddot_ = (qp_ - 2.0 * q_ + qm_) / (kDiffStep * kDiffStep);
  dyn::forwardKinematics(*m_, dyn::planarPose(0, 0, 0, m_->base_com_height), q_, *ws_);
  dyn::massMatrix(*m_, *ws_);
  // The base rate b of the velocity terms: free floating, that of zero momentum,
  // b = -(S^T H0 S)^-1 S^T H0m qdot (dyn::planarBaseJacobian); held by the wrench, at rest.
  const dyn::Mat63 S = dyn::planarSelection();
  const Eigen::LLT<Eigen::Matrix3d> A(S.transpose() * dyn::H0(*ws_) * S);
  dyn::Vec6 h;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  if (w_B == nullptr) {
    h.noalias() = dyn::H0m(*ws_) * qdot_;
    b = -A.solve(S.transpose() * h);
  }
  dyn::twists(*m_, S * b, qdot_, *ws_);
  dyn::biasForces(*m_, *ws_, nullptr, c_);
  h.noalias() = dyn::H0m(*ws_) * qddot_;
  h += c_.head<6>();
  Eigen::Vector3d r = -(S.transpose() * h);
  if (w_B != nullptr) r += *w_B;  // the base's wrench (pose (0, 0, 0): I is B)
  a_b_ = A.solve(r);
  const dyn::Vec6 t0dot = S * a_b_;
  tau_.noalias() = dyn::Hm(*ws_) * qddot_;
  tau_ += c_.tail(m_->n);
  tau_.noalias() += dyn::H0m(*ws_).transpose() * t0dot;
  return tau_;
}

void DriverFeedforward::advance(double t, double h, const Eigen::Vector3d* w_B) {
  if (!active_) return;
  const Eigen::VectorXd& tau = torques(t + 0.5 * h, w_B);
  // B delta' + K delta = tau over h, tau held: the exact step for K > 0, its K -> 0 limit
  // (delta += tau h / B) for a drive without integral gain, no lead without a loop (B = 0).
  for (int i = 0; i < m_->n; ++i) {
    if (!(B_[i] > 0.0)) {
      delta_[i] = 0.0;
    } else if (K_[i] > 0.0) {
      const double ss = tau[i] / K_[i];
      delta_[i] = ss + (delta_[i] - ss) * std::exp(-K_[i] * h / B_[i]);
    } else {
      delta_[i] += tau[i] * h / B_[i];
    }
  }
}

}  // namespace fssim::control
