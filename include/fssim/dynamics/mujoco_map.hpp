#pragma once
/// @file mujoco_map.hpp
/// @brief The one place where the analytic model's coordinates meet MuJoCo's.
///
/// Ours: u = [t0; qmdot], t0 = [omega_0; rdot_0] at the base CoM, in I (docs/NOTATION.md).
/// MuJoCo, ideal bearings: qpos = [base_x, base_y, base_yaw, joints], qvel their rates.
/// MuJoCo, free joint: qpos = [p (3), quat wxyz (4), joints], qvel = [v_I of the body origin (3),
/// omega in the BODY frame (3), joints]. The generated base body's origin is the base CoM.
///
/// Velocity map: u = A u_mj, with A = [[0, R_IB], [1, 0]] (free) or the planar selection
/// (ideal) on the base block and 1 on the joints. In both cases dA/dt u_mj = 0 (R_IB omega_B
/// differentiates to R_IB omegadot_B), so M_mj = A^T H A, qfrc_bias = A^T c and
/// qfrc = A^T tau exactly.

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <vector>

#include "fssim/dynamics/model.hpp"
#include "fssim/model/compiled_model.hpp"

namespace fssim::dyn {

/// The index these maps read: ModelIndex (fssim/model/compiled_model.hpp), the compiled
/// model's index() or, for a MuJoCo model fssim did not generate, jointIndex(). They use its
/// joint part only (free_base, base_body, base_qpos, base_dof, base_pos0, link_qpos, link_dof,
/// link_body, nv); the wheel's hinge, when fitted, has a zero column in the velocity map.

/// Reads MuJoCo's qpos/qvel as our base pose, joint positions, base twist and joint rates.
void stateFromMujoco(const ModelIndex& ix, const mjData* d, BasePose& pose,
                     Eigen::Ref<Eigen::VectorXd> qm, Vec6& t0,
                     Eigen::Ref<Eigen::VectorXd> qmdot);

/// Writes our state into MuJoCo's qpos/qvel. For ideal bearings the pose must be planar
/// (R_IB a rotation about z, p_z at the base's height) and t0 planar (only omega_z, rdot_x,
/// rdot_y); the yaw written is atan2 of R_IB, `yaw_hint` selects the branch (nearest).
void stateToMujoco(const ModelIndex& ix, const BasePose& pose,
                   const Eigen::Ref<const Eigen::VectorXd>& qm, const Vec6& t0,
                   const Eigen::Ref<const Eigen::VectorXd>& qmdot, mjData* d,
                   double yaw_hint = 0.0);

/// A (nv x mj nv) with u = A u_mj at base attitude R_IB.
void velocityMap(const ModelIndex& ix, const Model& model, const Eigen::Matrix3d& R_IB,
                 Eigen::Ref<Eigen::MatrixXd> A);

/// MuJoCo's mass matrix from ours: M_mj = A^T H A (mj nv x mj nv).
Eigen::MatrixXd massMatrixToMujoco(const ModelIndex& ix, const Model& model,
                                   const Eigen::Matrix3d& R_IB, const Eigen::MatrixXd& H);

/// MuJoCo's generalized force (qfrc_bias, qfrc_applied, ...) from ours: A^T tau.
Eigen::VectorXd forceToMujoco(const ModelIndex& ix, const Model& model,
                              const Eigen::Matrix3d& R_IB, const Eigen::VectorXd& tau);

/// MuJoCo's qacc from our udot (u = A u_mj, dA/dt u_mj = 0, so udot = A qacc); for ideal
/// bearings udot must be planar in its base part.
Eigen::VectorXd accelerationToMujoco(const ModelIndex& ix, const Model& model,
                                     const Eigen::Matrix3d& R_IB, const Eigen::VectorXd& udot);

/// Copies our external wrenches (columns [n; f] per body, moment about the body CoM, in I) into
/// MuJoCo's xfrc_applied ([f; n] at the body CoM, in world).
void wrenchesToMujoco(const ModelIndex& ix, const Wrenches& w, mjData* d);

}  // namespace fssim::dyn
