#pragma once
/// @file wrench_projection.hpp
/// @brief External body wrenches as generalized forces, tau = sum_b J_b^T w_b, in one backward
/// pass over MuJoCo's kinematic tree (the force half of recursive Newton-Euler), and the bodies'
/// velocities read from MuJoCo's com-based twists.
///
/// MuJoCo's com-based frame of a tree has the axes of I and its origin at c = subtree_com of the
/// tree's root body; spatial vectors are [angular; linear] there (cdof, cvel), forces
/// [moment about c; force]. With each body's wrench moved to c and summed over its subtree,
///
///     F_c(b) = sum_{k in subtree(b)} [n_k + (r_k - c) x f_k; f_k],   tau_i = cdof_i . F_c(body(i))
///
/// which is J^T w for every joint type, at O(nbody + nv) cost instead of one Jacobian per body.

#include <mujoco/mujoco.h>

#include <span>

#include "fssim/devices/disturbances.hpp"

namespace fssim::devices {

/// Adds J^T w to `qfrc` (nv entries). `body_id[k]` is the MuJoCo body that wrench `w[k]` acts on
/// ([n; f], moment about the body CoM d->xipos, in I). `cfrc` is scratch of 6 * nbody entries.
/// Needs d's position stage and com positions (xipos, subtree_com, cdof: mj_fwdPosition).
/// No allocation.
void addBodyWrenches(const mjModel* m, const mjData* d, std::span<const int> body_id,
                     std::span<const Wrench> w, std::span<mjtNum> cfrc, mjtNum* qfrc);

/// Pose and velocity of MuJoCo body `id` from d (xmat, xpos, xipos, and cvel: needs the velocity
/// stage, mj_comVel). The CoM velocity is v_c + omega x (r_com - c).
BodyKinematics bodyKinematics(const mjModel* m, const mjData* d, int id);

}  // namespace fssim::devices
