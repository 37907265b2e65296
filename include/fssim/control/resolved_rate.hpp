#pragma once
/// @file resolved_rate.hpp
/// @brief The end-effector loop's law, one place for the loop (ee_tracking.hpp) and its
/// offline feasibility plan (ee_plan.hpp): resolved rate through the planar generalized
/// Jacobian of the analytic model (zero momentum, base free: Umetani & Yoshida), with
/// singularity-robust damping, a null-space task and speed scaling (docs/CONTROL.md).
///
/// Task (k = 2, or k = 3 with the base-attitude task): rows v_x, v_y of the end effector's
/// planar generalized Jacobian J*_p (dyn::planarGeneralizedJacobian) and, with base_yaw, the
/// base yaw rate row of the planar base Jacobian J_b (dyn::planarBaseJacobian), over the arm's
/// joints: J (k x n_a), task rate v (k) [m/s, m/s, rad/s]. With sigma the smallest singular
/// value of J (the smallest of the end-effector rows' and the whole task's) and eps the
/// damping threshold,
///
///     lambda^2 = lambda_0^2 + (sigma < eps ? lambda_max^2 (1 - (sigma / eps)^2) : 0)
///     A = J J^T + lambda^2 1,   qdot_t = J^T A^-1 v
///     qdot_n = (1 - J^T A^-1 J) z,   z = -g_n grad c(q)
///     c(q) = w_p / 2 |q - q_p|^2 + w_l sum_i q_i^2 / (L_i^2 - q_i^2) - w_m ln m(q)
///
/// (Nakamura & Hanafusa's adaptive damping; lambda_0 = 1e-3). c is the null-space cost:
/// posture toward q_p, a barrier at each link's firmware joint limit L_i (85 deg), and the
/// dynamic manipulability m = sqrt(det(J*_e J*_e^T)) of the end effector's generalized Jacobian
/// rows (Papadopoulos & Dubowsky: dynamic singularities are its zeros; its gradient by forward
/// differences of the analytic model, 1e-6 rad). Speed scaling keeps the line's timing when it
/// can: the null-space part is scaled down first (largest alpha in [0, 1] with
/// |qdot_t + alpha qdot_n|_inf <= v_max); only when qdot_t alone exceeds v_max is the whole
/// command scaled down (the line's timing is then lost; counted).

#include <Eigen/Core>
#include <memory>

#include "fssim/control/control_spec.hpp"
#include "fssim/dynamics/model.hpp"

namespace fssim::control {

/// What one evaluation found.
struct RateStep {
  double sigma_min = 0.0;        ///< smallest singular value of J (see above)
  double sigma_ee = 0.0;         ///< smallest singular value of the end-effector rows [m/rad]
  double manipulability = 0.0;   ///< m = sqrt(det(J*_e J*_e^T)) [m^2/rad^2]
  double lambda = 0.0;           ///< damping used [same units as sigma]
  double task_peak = 0.0;        ///< max |qdot_t| [rad/s] before scaling
  double null_scale = 1.0;       ///< alpha
  bool task_scaled = false;      ///< qdot_t itself exceeded v_max
};

class ResolvedRate {
 public:
  /// `q_start` is the scenario's initial joint vector (the posture's default).
  ResolvedRate(const dyn::Model& m, const Testbed& tb, const EeTrackingSpec& spec,
               const Eigen::VectorXd& q_start);
  ~ResolvedRate();
  /// One evaluation at joint vector `q` (all joints), `ws` holding forwardKinematics and
  /// massMatrix at q and the base pose; `v` = [v_x, v_y, yaw rate] (the third entry used with
  /// the base-attitude task). The arm's joint rates are in qdot(). No allocation.
  const RateStep& step(dyn::Workspace& ws, const Eigen::VectorXd& q, const Eigen::Vector3d& v);
  /// Joint rates of the arm's links (spec.links order) [rad/s].
  const Eigen::VectorXd& qdot() const { return qd_; }
  /// Null-space cost gradient at q (arm's links), for tests.
  const Eigen::VectorXd& gradient() const { return grad_; }

 private:
  double manipulability(dyn::Workspace& ws);
  void costGradient(const Eigen::VectorXd& q, double m0);
  void scale(const Eigen::VectorXd& qn);

  const dyn::Model& m_;
  EeTrackingSpec spec_;
  Eigen::Vector3d p_L_ = Eigen::Vector3d::Zero();
  int k_ = 2;
  Eigen::VectorXd posture_, limit_;  // per arm link [rad]
  std::unique_ptr<dyn::Workspace> aux_;
  Eigen::VectorXd q_aux_;
  Eigen::MatrixXd Jstar_, Jb_, Jaux_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_;
  Eigen::VectorXd qt_, qn_, z_, qd_, grad_;
  RateStep last_;
};

}  // namespace fssim::control
