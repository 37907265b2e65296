#pragma once
/// @file forward_dynamics.hpp
/// @brief Forward dynamics of the free-floating tree: udot = H^-1 (tau + J^T w_ext - c).

#include <Eigen/Core>

#include "fssim/dynamics/model.hpp"

namespace fssim::dyn {

/// Accelerations `udot` = [t0dot; qmddot] (nv) under generalized forces `tau` (nv; base part
/// zero for a free-floating base), gravity and external wrenches `w_ext` (nullptr: none).
/// Computes ws.H (massMatrix) and factors it in ws.llt. Needs twists.
void forwardDynamics(const Model& m, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& tau,
                     const Wrenches* w_ext, Eigen::Ref<Eigen::VectorXd> udot);

}  // namespace fssim::dyn
