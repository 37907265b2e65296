#include "fssim/dynamics/mass_matrix.hpp"

#include <Eigen/Cholesky>

#include "dynamics/spatial.hpp"
#include "fssim/dynamics/kinematics.hpp"

namespace fssim::dyn {

void massMatrix(const Model& m, Workspace& ws) {
  const Eigen::Vector3d r0 = ws.body[0].r_I;
  // Each body's own mass matrix (Eq. 23) moved to r_0: mass, first moment, inertia about r_0.
  {
    BodyState& B = ws.body[0];
    B.cm = m.base_mass;
    B.ch.setZero();
    B.cI = B.I_I;
  }
  for (int i = 0; i < m.n; ++i) {
    const LinkModel& lm = m.links[static_cast<std::size_t>(i)];
    BodyState& B = ws.body[static_cast<std::size_t>(i + 1)];
    const Eigen::Vector3d d = B.r_I - r0;
    B.cm = lm.mass;
    B.ch = lm.mass * d;
    B.cI = B.I_I + detail::pointInertia(lm.mass, d);
  }
  // Backward recursion (Eq. 24): children follow their parents, so a reverse sweep completes
  // each subtree before it is added to its parent.
  for (int i = m.n - 1; i >= 0; --i) {
    const BodyState& B = ws.body[static_cast<std::size_t>(i + 1)];
    BodyState& P = ws.body[static_cast<std::size_t>(m.links[static_cast<std::size_t>(i)].parent + 1)];
    P.cm += B.cm;
    P.ch += B.ch;
    P.cI += B.cI;
  }
  // H0 = M~_0 (Eq. 25-26; P0 = 1 because omega_0 is taken in I):
  // [[I~, [h]x], [[h]x^T, m 1]].
  Eigen::MatrixXd& H = ws.H;

  const BodyState& b0 = ws.body[0];
  const Eigen::Matrix3d Sh = detail::skew(b0.ch);
  H.block<3, 3>(0, 0) = b0.cI;
  H.block<3, 3>(0, 3) = Sh;
  H.block<3, 3>(3, 0) = -Sh;
  H.block<3, 3>(3, 3) = b0.cm * Eigen::Matrix3d::Identity();
  // Joint columns: F_k = M~_k s_k (Eq. 27), then s_j . F_k up the chain of ancestors; joints
  // on different branches do not couple (their entries stay zero).
  Hm(ws).setZero();
  for (int k = 0; k < m.n; ++k) {
    const BodyState& K = ws.body[static_cast<std::size_t>(k + 1)];
    const Eigen::Vector3d sw = K.s0.head<3>();
    const Eigen::Vector3d sv = K.s0.tail<3>();
    Vec6 F;
    F.head<3>() = K.cI * sw + K.ch.cross(sv);
    F.tail<3>() = K.cm * sv + sw.cross(K.ch);
    H.block<6, 1>(0, 6 + k) = F;
    H.block<1, 6>(6 + k, 0) = F.transpose();
    const int row = 6 + k;
    H(row, row) = K.s0.dot(F) + m.links[static_cast<std::size_t>(k)].armature;
    for (int j = m.links[static_cast<std::size_t>(k)].parent; j >= 0;
         j = m.links[static_cast<std::size_t>(j)].parent) {
      const double hjk = ws.body[static_cast<std::size_t>(j + 1)].s0.dot(F);
      H(6 + j, row) = hjk;
      H(row, 6 + j) = hjk;
    }
  }
}

Vec6 baseTwistFromMomentum(const Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& qmdot,
                           const Vec6& h0) {
  const Mat6 A = H0(ws);
  const Vec6 b = h0 - H0m(ws) * qmdot;
  return Eigen::LLT<Mat6>(A).solve(b);
}

Eigen::Vector3d planarBaseRateFromMomentum(const Workspace& ws,
                                           const Eigen::Ref<const Eigen::VectorXd>& qmdot,
                                           const Vec6& h0) {
  const Mat63 S = planarSelection();
  const Eigen::Matrix3d A = S.transpose() * H0(ws) * S;
  const Eigen::Vector3d b = S.transpose() * (h0 - H0m(ws) * qmdot);
  return Eigen::LLT<Eigen::Matrix3d>(A).solve(b);
}

void planarBaseJacobian(const Workspace& ws, Eigen::Ref<Eigen::MatrixXd> Jb) {
  const Mat63 S = planarSelection();
  const Eigen::Matrix3d A = S.transpose() * H0(ws) * S;
  Jb.noalias() = -S.transpose() * H0m(ws);
  Eigen::LLT<Eigen::Matrix3d>(A).solveInPlace(Jb);
}

void generalizedJacobian(const Model& m, Workspace& ws, int body, const Eigen::Vector3d& p_L,
                         Eigen::Ref<Eigen::MatrixXd> Jstar) {
  pointJacobian(m, ws, body, p_L, ws.J);
  // X = H0^-1 H0m (6 x n), then J* = J_m - J_0 X.
  const Eigen::LLT<Mat6> llt(H0(ws).eval());
  auto X = ws.X.leftCols(m.n);
  X = H0m(ws);
  llt.solveInPlace(X);
  Jstar = ws.J.rightCols(m.n);
  Jstar.noalias() -= ws.J.leftCols<6>() * X;
}

void planarGeneralizedJacobian(const Model& m, Workspace& ws, int body, const Eigen::Vector3d& p_L,
                               Eigen::Ref<Eigen::MatrixXd> Jstar) {
  pointJacobian(m, ws, body, p_L, ws.J);
  // X = (S^T H0 S)^-1 S^T H0m (3 x n), then rows of J_m - J_0 S X.
  const Mat63 S = planarSelection();
  const Eigen::Matrix3d A = S.transpose() * H0(ws) * S;
  auto X = ws.X.topLeftCorner(3, m.n);
  X.noalias() = S.transpose() * H0m(ws);
  Eigen::LLT<Eigen::Matrix3d>(A).solveInPlace(X);
  constexpr int kRows[3] = {3, 4, 2};  // v_x, v_y, omega_z of [omega; v]
  for (int r = 0; r < 3; ++r) {
    const Eigen::Matrix<double, 1, 3> J0S = ws.J.block<1, 6>(kRows[r], 0) * S;
    Jstar.row(r) = ws.J.block(kRows[r], 6, 1, m.n);
    Jstar.row(r).noalias() -= J0S * X;
  }
}

}  // namespace fssim::dyn
