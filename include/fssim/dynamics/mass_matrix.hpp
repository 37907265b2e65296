#pragma once
/// @file mass_matrix.hpp
/// @brief Generalized inertia by composite bodies (thesis Eq. 23-27 generalized to trees):
/// H = [[H0, H0m], [H0m^T, Hm]] for u = [t0; qmdot], base-twist solve from momentum
/// conservation (Eq. 29 with non-zero momentum), and the generalized Jacobian.

#include <Eigen/Core>

#include "fssim/dynamics/model.hpp"

namespace fssim::dyn {

/// Composite-body mass matrices by backward recursion over the tree, then H into ws.H.
///
/// Each composite M~_i (Eq. 24) is held about the base CoM r_0, i.e. B_i0^T M~_i B_i0, so the
/// recursion over children is a sum and Eq. 25-27 become H0 = M~_0, H0m(:, k) = M~_k s_k,
/// Hm(j, k) = s_j^T M~_k s_k for j an ancestor of k (or k itself), 0 for unrelated joints,
/// where s_k = B_k0^-1 p_k is joint k's motion axis at r_0. Armature is added to diag(Hm).
/// Needs forwardKinematics.
void massMatrix(const Model& m, Workspace& ws);

/// Views into ws.H.
inline auto H0(const Workspace& ws) { return ws.H.topLeftCorner<6, 6>(); }
inline auto H0m(const Workspace& ws) { return ws.H.topRightCorner(6, ws.H.cols() - 6); }
inline auto Hm(const Workspace& ws) {
  return ws.H.bottomRightCorner(ws.H.rows() - 6, ws.H.cols() - 6);
}
inline auto Hm(Workspace& ws) { return ws.H.bottomRightCorner(ws.H.rows() - 6, ws.H.cols() - 6); }

/// Base twist t0 that gives momentum `h0` = [angular momentum about r_0; linear momentum]
/// with joint rates `qmdot`: t0 = H0^-1 (h0 - H0m qmdot) (Eq. 29 for h0 = 0). Needs massMatrix.
Vec6 baseTwistFromMomentum(const Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& qmdot,
                           const Vec6& h0);

/// Planar restriction (ideal bearings): [xdot, ydot, yawdot] that gives the planar momentum
/// S^T h0 with joint rates `qmdot`: (S^T H0 S)^-1 S^T (h0 - H0m qmdot). Needs massMatrix.
Eigen::Vector3d planarBaseRateFromMomentum(const Workspace& ws,
                                           const Eigen::Ref<const Eigen::VectorXd>& qmdot,
                                           const Vec6& h0);

/// Planar base Jacobian (3 x n) under zero momentum (ideal bearings): [xdot, ydot, yawdot] of
/// the base CoM = J_b qmdot, J_b = -(S^T H0 S)^-1 S^T H0m (planarBaseRateFromMomentum for
/// h0 = 0, column by column). Needs massMatrix. `Jb` must be 3 x n; no allocation.
void planarBaseJacobian(const Workspace& ws, Eigen::Ref<Eigen::MatrixXd> Jb);

/// Generalized Jacobian (6 x n) of the point `p_L` on body b under zero momentum:
/// J* = J_m - J_0 H0^-1 H0m, so that [omega_b; v_point] = J* qmdot. Needs massMatrix.
/// `Jstar` must be 6 x n; uses ws.J and ws.X as scratch.
void generalizedJacobian(const Model& m, Workspace& ws, int body, const Eigen::Vector3d& p_L,
                         Eigen::Ref<Eigen::MatrixXd> Jstar);

/// Planar generalized Jacobian (3 x n) of the point `p_L` on body b for the planar base
/// (ideal bearings) under zero momentum: [v_x; v_y; omega_z] = J*_p qmdot, with the base rate
/// bdot = -(S^T H0 S)^-1 S^T H0m qmdot (planarBaseRateFromMomentum for h0 = 0), so
/// J*_p = R (J_m - J_0 S (S^T H0 S)^-1 S^T H0m), R picking the rows v_x, v_y, omega_z of the
/// point twist. Needs massMatrix. `Jstar` must be 3 x n; uses ws.J and ws.X as scratch; no
/// allocation.
void planarGeneralizedJacobian(const Model& m, Workspace& ws, int body, const Eigen::Vector3d& p_L,
                               Eigen::Ref<Eigen::MatrixXd> Jstar);

}  // namespace fssim::dyn
