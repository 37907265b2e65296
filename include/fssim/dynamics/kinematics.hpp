#pragma once
/// @file kinematics.hpp
/// @brief Kinematics of the floating-base tree (thesis Eq. 14-18, generalized to trees and to
/// revolute/prismatic joints with any axis): frames, positions and axes in I, twist
/// propagation B_ij, B_i0, P0, p_i, body twists and accelerations, point Jacobians, system CoM,
/// momentum and kinetic energy. Conventions: fssim/dynamics/model.hpp and docs/NOTATION.md.

#include <Eigen/Core>

#include "fssim/dynamics/model.hpp"

namespace fssim::dyn {

/// Frames, CoMs, joint points and axes, inertias in I (R I R^T, Eq. 22) and the joint motion
/// axes s0 at the base CoM, for base pose `pose` and joint positions `qm` (n).
void forwardKinematics(const Model& m, const BasePose& pose,
                       const Eigen::Ref<const Eigen::VectorXd>& qm, Workspace& ws);

/// Body twists t_b = B_bp t_p + p_b qdot_b (Eq. 15) for base twist `t0` = [omega_0; rdot_0]
/// (at the base CoM, in I) and joint rates `qmdot`. Needs forwardKinematics.
void twists(const Model& m, const Vec6& t0, const Eigen::Ref<const Eigen::VectorXd>& qmdot,
            Workspace& ws);

/// Body accelerations (alpha, CoM acceleration) for base acceleration `t0dot` =
/// [omegadot_0; rddot_0] and joint accelerations `qmddot`. Needs twists.
void accelerations(const Model& m, const Vec6& t0dot,
                   const Eigen::Ref<const Eigen::VectorXd>& qmddot, Workspace& ws);

/// Twist propagation B_ij (Eq. 16): rigid-body map of a twist at point r_j to point r_i,
/// [[1, 0], [(r_j - r_i)x, 1]].
Mat6 twistPropagation(const Eigen::Vector3d& r_i, const Eigen::Vector3d& r_j);

/// B_b0 for body b (0 = base, i + 1 = link i): base twist to a twist at the body's CoM.
Mat6 baseTwistPropagation(const Workspace& ws, int body);

/// P0 (Eq. 17): [omega_B; rdot_0] (angular velocity in B) to t0 = [omega_0; rdot_0] in I.
Mat6 velocityTransformation(const Workspace& ws);

/// p_i (Eq. 18) for link i: twist of link i's CoM per unit joint rate; revolute
/// [e; e x (r_i - l_i)], prismatic [0; e].
Vec6 jointTwistVector(const Model& m, const Workspace& ws, int link);

/// Twist of body b: [omega; CoM velocity], in I. Needs twists.
Vec6 bodyTwist(const Workspace& ws, int body);

/// Position in I of the point `p_L` fixed in body b's frame (B or L_i). Needs forwardKinematics.
Eigen::Vector3d pointPosition(const Workspace& ws, int body, const Eigen::Vector3d& p_L);

/// Jacobian (6 x N) of the twist [omega_b; v_point] of the point `p_L` fixed on body b, with
/// respect to u = [t0; qmdot]. Needs forwardKinematics. `J` must be 6 x nv.
void pointJacobian(const Model& m, const Workspace& ws, int body, const Eigen::Vector3d& p_L,
                   Eigen::Ref<Eigen::MatrixXd> J);

/// System centre of mass in I. Needs forwardKinematics.
Eigen::Vector3d systemCom(const Model& m, const Workspace& ws);

/// Total momentum [angular momentum about `point`; linear momentum], in I. Needs twists.
Vec6 momentumAbout(const Model& m, const Workspace& ws, const Eigen::Vector3d& point);

/// Kinetic energy of the bodies plus the joints' armature, 1/2 u^T H u. Needs twists.
double kineticEnergy(const Model& m, const Workspace& ws);

/// Gravity potential energy -sum m g . r. Needs forwardKinematics.
double potentialEnergy(const Model& m, const Workspace& ws);

}  // namespace fssim::dyn
