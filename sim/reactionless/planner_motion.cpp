// The planar base-motion model of the reactionless planner: G(b, q), the momentum map, the
// end-effector pose and Jacobian, and the base motion along a straight joint segment (the
// analytic drift propagator, fssim/dynamics/drift.hpp).
#include <Eigen/Cholesky>
#include <cmath>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "fssim/reactionless/planner.hpp"

namespace fssim::reactionless {

const char* toString(Refusal r) {
  switch (r) {
    case Refusal::None:
      return "none";
    case Refusal::OrientationNotAllowed:
      return "orientation_not_allowed";
    case Refusal::OffCurve:
      return "off_reactionless_curve";
    case Refusal::JointLimit:
      return "joint_limit";
    case Refusal::Stalled:
      return "stalled";
    case Refusal::TooShort:
      return "duration_too_short";
    case Refusal::BadInput:
      return "bad_input";
  }
  return "?";
}

dyn::DriftOptions PlanarMotion::segmentOptions() {
  dyn::DriftOptions o;
  o.dof = dyn::BaseDof::Planar;
  o.attitude = dyn::AttitudeMode::Propagated;
  o.ode.h_init = kSegmentFirstStep;
  return o;
}

PlanarMotion::PlanarMotion(const dyn::Model& m)
    : m_(m),
      ws_(m),
      A_(3, m.n),
      G_(3, m.n),
      Jfull_(6, m.nv),
      segment_(m.n),
      drift_(m, segment_, segmentOptions()) {}

void PlanarMotion::at(const Planar& b, const Eigen::Ref<const Eigen::VectorXd>& q) {
  dyn::forwardKinematics(m_, dyn::planarPose(b[0], b[1], b[2], m_.base_com_height), q, ws_);
  dyn::massMatrix(m_, ws_);
  // Planar momentum rows (L_z, P_x, P_y) and G = -(S^T H0 S)^-1 S^T H0m.
  const dyn::Mat63 S = dyn::planarSelection();
  A_ = S.transpose() * dyn::H0m(ws_);
  const Eigen::Matrix3d H0p = S.transpose() * dyn::H0(ws_) * S;
  G_ = -Eigen::LLT<Eigen::Matrix3d>(H0p).solve(A_);
}

Eigen::Vector3d PlanarMotion::eePose(int link) const {
  const auto& lm = m_.links[static_cast<std::size_t>(link)];
  const Eigen::Vector3d p = dyn::pointPosition(ws_, link + 1, Eigen::Vector3d(lm.length, 0, 0));
  const Eigen::Matrix3d& R = ws_.body[static_cast<std::size_t>(link + 1)].R_IL;
  return {p.x(), p.y(), std::atan2(R(1, 0), R(0, 0))};
}

Eigen::MatrixXd PlanarMotion::eeJacobian(int link) {
  const auto& lm = m_.links[static_cast<std::size_t>(link)];
  dyn::pointJacobian(m_, ws_, link + 1, Eigen::Vector3d(lm.length, 0, 0), Jfull_);
  // Rows [omega; v]: task [vx; vy; omega_z], joint columns only (base held).
  Eigen::MatrixXd J(3, m_.n);
  J.row(0) = Jfull_.block(3, 6, 1, m_.n);
  J.row(1) = Jfull_.block(4, 6, 1, m_.n);
  J.row(2) = Jfull_.block(2, 6, 1, m_.n);
  return J;
}

Planar PlanarMotion::baseAfterSegment(const Planar& b_a, const Eigen::VectorXd& q_a,
                                      const Eigen::VectorXd& q_b) {
  // Zero momentum, joints linear in t over [0, 1]: the drift of the path, whatever its timing.
  segment_.set(q_a, q_b);
  drift_.start(0.0, dyn::planarPose(b_a[0], b_a[1], b_a[2], m_.base_com_height), b_a[2],
               dyn::Vec6::Zero());
  const dyn::DriftSample s = drift_.advance(1.0);
  return {s.pose.p_I_B.x(), s.pose.p_I_B.y(), s.yaw};
}

int defaultEeLink(const dyn::Model& m) {
  std::vector<bool> has_child(static_cast<std::size_t>(m.n), false);
  for (const auto& l : m.links)
    if (l.parent >= 0) has_child[static_cast<std::size_t>(l.parent)] = true;
  for (int i = m.n - 1; i >= 0; --i)
    if (!has_child[static_cast<std::size_t>(i)]) return i;
  return -1;
}

Eigen::MatrixXd predictBase(PlanarMotion& pm, const Planar& b0, const Eigen::MatrixXd& q) {
  Eigen::MatrixXd b(3, q.cols());
  b.col(0) = b0;
  for (int k = 1; k < q.cols(); ++k)
    b.col(k) = pm.baseAfterSegment(b.col(k - 1), q.col(k - 1), q.col(k));
  return b;
}

}  // namespace fssim::reactionless
