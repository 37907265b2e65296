#pragma once
/// @file inverse_dynamics.hpp
/// @brief Recursive Newton-Euler inverse dynamics of the floating-base tree, bias forces, and
/// the convective (Coriolis) matrix C with dH/dt = C + C^T.
///
/// Equation of motion, u = [t0; qmdot]: H udot + c(q, u) = tau + sum_b J_b^T w_b, with
/// c = C u - sum_b J_b^T [0; m_b g] and tau = [base wrench at r_0 (n; f), in I; joint forces].

#include <Eigen/Core>

#include "fssim/dynamics/model.hpp"

namespace fssim::dyn {

/// Generalized forces `tau` (nv) that produce accelerations udot = [t0dot; qmddot] under the
/// model's gravity and the external wrenches `w_ext` (nullptr: none). Needs twists.
/// tau's base part is the wrench about r_0 that the base would need (zero for free floating).
void inverseDynamics(const Model& m, Workspace& ws, const Vec6& t0dot,
                     const Eigen::Ref<const Eigen::VectorXd>& qmddot, const Wrenches* w_ext,
                     Eigen::Ref<Eigen::VectorXd> tau);

/// Bias forces c(q, u) (nv): Coriolis, centrifugal and gravity, minus the generalized external
/// wrenches when `w_ext` is given. Equals inverseDynamics at udot = 0. Needs twists.
void biasForces(const Model& m, Workspace& ws, const Wrenches* w_ext,
                Eigen::Ref<Eigen::VectorXd> c);

/// Convective matrix into ws.C: C = sum_b J_b^T (M_b Jdot_b + Omega_b M_b J_b) with
/// Omega_b = diag([omega_b]x, 0), so that C u is the velocity part of the bias forces and
/// dH/dt = C + C^T. Needs twists.
void coriolisMatrix(const Model& m, Workspace& ws);

}  // namespace fssim::dyn
