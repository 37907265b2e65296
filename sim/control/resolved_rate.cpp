#include "fssim/control/resolved_rate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::control {

namespace {
constexpr double kLambda0 = 1e-3;     // floor of the damping
constexpr double kPad = 1e6;          // diagonal of the unused third task row (k = 2)
constexpr double kGradStep = 1e-6;    // [rad] forward-difference step of ln m
constexpr double kLimitFloor = 1e-3;  // (L^2 - q^2) floor of the barrier [rad^2]

// Smallest singular value of the rows of a symmetric positive semi-definite J J^T.
double sigmaMin(const Eigen::Matrix3d& A) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues()[0]));
}
}  // namespace

ResolvedRate::ResolvedRate(const dyn::Model& m, const Testbed& tb, const EeTrackingSpec& spec,
                           const Eigen::VectorXd& q_start)
    : m_(m), spec_(spec), k_(spec.hold_base_yaw ? 3 : 2) {
  const auto na = static_cast<Eigen::Index>(spec_.links.size());
  p_L_ = Eigen::Vector3d(m_.links[static_cast<std::size_t>(spec_.link)].length, 0, 0);
  posture_.resize(na);
  limit_.resize(na);
  for (Eigen::Index j = 0; j < na; ++j) {
    const int l = spec_.links[static_cast<std::size_t>(j)];
    posture_[j] = spec_.posture.empty() ? q_start[l] : spec_.posture[static_cast<std::size_t>(j)];
    limit_[j] = tb.links[static_cast<std::size_t>(l)].servo.joint_limit;
  }
  aux_ = std::make_unique<dyn::Workspace>(m_);
  q_aux_.setZero(m_.n);
  Jstar_.setZero(3, m_.n);
  Jb_.setZero(3, m_.n);
  Jaux_.setZero(3, m_.n);
  J_.setZero(3, na);
  qt_.setZero(na);
  qn_.setZero(na);
  z_.setZero(na);
  qd_.setZero(na);
  grad_.setZero(na);
}

ResolvedRate::~ResolvedRate() = default;

double ResolvedRate::manipulability(dyn::Workspace& ws) {
  dyn::planarGeneralizedJacobian(m_, ws, spec_.link + 1, p_L_, Jaux_);
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  for (int l : spec_.links) A.noalias() += Jaux_.block<2, 1>(0, l) * Jaux_.block<2, 1>(0, l).transpose();
  return std::sqrt(std::max(0.0, A.determinant()));
}

void ResolvedRate::costGradient(const Eigen::VectorXd& q, double m0) {
  // m is independent of the base pose (J* rotates with it): evaluated at the identity pose.
  const dyn::BasePose id = dyn::planarPose(0, 0, 0, m_.base_com_height);
  for (Eigen::Index j = 0; j < grad_.size(); ++j) {
    const int l = spec_.links[static_cast<std::size_t>(j)];
    const double qj = q[l];
    const double L2 = limit_[j] * limit_[j];
    const double d = std::max(L2 - qj * qj, kLimitFloor);
    grad_[j] = spec_.posture_weight * (qj - posture_[j]) +
               spec_.limit_weight * 2.0 * qj * L2 / (d * d);
    if (spec_.manipulability_weight > 0.0 && m0 > 0.0) {
      q_aux_ = q;
      q_aux_[l] += kGradStep;
      dyn::forwardKinematics(m_, id, q_aux_, *aux_);
      dyn::massMatrix(m_, *aux_);
      const double mj = manipulability(*aux_);
      grad_[j] -= spec_.manipulability_weight * (std::log(std::max(mj, 1e-300)) - std::log(m0)) /
                  kGradStep;
    }
  }
}

void ResolvedRate::scale(const Eigen::VectorXd& qn) {
  const double vmax = spec_.max_speed;
  last_.task_peak = qt_.cwiseAbs().maxCoeff();
  if (last_.task_peak > vmax) {
    qd_ = qt_ * (vmax / last_.task_peak);
    last_.task_scaled = true;
    last_.null_scale = 0.0;
    return;
  }
  double alpha = 1.0;
  for (Eigen::Index j = 0; j < qt_.size(); ++j) {
    if (std::abs(qt_[j] + qn[j]) <= vmax || qn[j] == 0.0) continue;
    const double bound = std::copysign(vmax, qn[j]);
    alpha = std::min(alpha, std::clamp((bound - qt_[j]) / qn[j], 0.0, 1.0));
  }
  qd_ = qt_ + alpha * qn;
  last_.null_scale = alpha;
  last_.task_scaled = false;
}

const RateStep& ResolvedRate::step(dyn::Workspace& ws, const Eigen::VectorXd& q,
                                   const Eigen::Vector3d& v) {
  dyn::planarGeneralizedJacobian(m_, ws, spec_.link + 1, p_L_, Jstar_);
  if (k_ == 3) dyn::planarBaseJacobian(ws, Jb_);
  for (std::size_t j = 0; j < spec_.links.size(); ++j) {
    const auto c = static_cast<Eigen::Index>(j);
    J_.block<2, 1>(0, c) = Jstar_.block<2, 1>(0, spec_.links[j]);
    J_(2, c) = k_ == 3 ? Jb_(2, spec_.links[j]) : 0.0;
  }
  Eigen::Matrix3d A = J_ * J_.transpose();
  const Eigen::Matrix2d Ae = A.topLeftCorner<2, 2>();
  last_.manipulability = std::sqrt(std::max(0.0, Ae.determinant()));
  Eigen::Matrix3d Ae3 = Eigen::Matrix3d::Zero();
  Ae3.topLeftCorner<2, 2>() = Ae;
  Ae3(2, 2) = kPad;
  last_.sigma_ee = sigmaMin(Ae3);
  if (k_ == 2) A(2, 2) = kPad;
  last_.sigma_min = std::min(sigmaMin(A), last_.sigma_ee);
  const double r = last_.sigma_min / spec_.damping_threshold;
  const double l2 = kLambda0 * kLambda0 +
                    (r < 1.0 ? spec_.damping_max * spec_.damping_max * (1.0 - r * r) : 0.0);
  last_.lambda = std::sqrt(l2);
  A.diagonal().head(k_).array() += l2;
  const Eigen::LLT<Eigen::Matrix3d> llt(A);
  Eigen::Vector3d vt = v;
  if (k_ == 2) vt[2] = 0.0;
  qt_.noalias() = J_.transpose() * llt.solve(vt);
  // Null space: z projected by 1 - J^T A^-1 J.
  costGradient(q, last_.manipulability);
  z_ = -spec_.null_gain * grad_;
  const Eigen::Vector3d Jz = J_ * z_;
  qn_ = z_;
  qn_.noalias() -= J_.transpose() * llt.solve(Jz);
  scale(qn_);
  return last_;
}

}  // namespace fssim::control
