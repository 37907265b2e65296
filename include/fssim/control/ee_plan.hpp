#pragma once
/// @file ee_plan.hpp
/// @brief The end-effector line and its feasibility before the run: the line is checked
/// against what the free-floating system can reach from its start state, and the joint path is
/// planned offline through the loop's own law (resolved_rate.hpp) in the analytic model; a line
/// that cannot be tracked is refused at load (InputError at control.end_effector.line, exit 2)
/// instead of running into the loop's abort (docs/CONTROL.md "Feasibility").
///
/// Line: x_d(t) = x_0 + s(t) delta, s = (1 - cos(pi tau)) / 2, tau = (t - start) / duration
/// clamped to [0, 1]; x_0 the end effector at the scenario's initial state.
///
/// Checks, in order, each naming the line's progress s where it first fails:
///  1. reach (path-independent): with zero momentum on ideal bearings the system's centre of
///     mass r_c stays where it starts, and the end effector can only be where the virtual
///     manipulator (Vafa & Dubowsky) reaches: R_min <= |x - r_c| <= R_max, with R_max the sum
///     of the virtual links' lengths |V_i| and R_min = max(0, 2 max|V_i| - R_max),
///     V_0 = (m_0 / M) (base CoM -> joint 1), V_i = (M_<i / M) R_i + (M_<=i / M) L_i (R_i joint
///     i -> CoM_i, L_i CoM_i -> distal point, planar parts; M_<i the mass up to link i's
///     parent). Points closer than `joint_margin` x the outer link's length to either bound
///     are refused: "the line leaves the reachable workspace at s = ...". Exact for one chain
///     without joint limits; the limits are the plan's concern.
///  2. the plan: the loop's law run in the analytic model from the start state at the ground
///     station's period h with a perfect measurement, joints held over each tick and the base
///     integrated from momentum conservation (midpoint, `kSubsteps` per tick) over the line and
///     its settling. Refused where a joint passes its firmware limit less joint_margin, where
///     the law's own rate exceeds speed_margin x max_speed (the timing could not be kept), or
///     where the generalized Jacobian's smallest singular value falls below singular_min (a
///     dynamic singularity, path-dependent: Papadopoulos & Dubowsky). singular_min (0.02 m/rad)
///     sits well below the damping's onset damping.threshold (0.05 m/rad): between the two the
///     damped law still runs and check 3 judges what the damping costs.
///  3. the predicted tracking error: the plan's own error (the damping's, the law's) plus what
///     the loop leaves of the drivers' lag. With dq = q_set - q the arm's lag behind its
///     drivers' integrated velocity setpoints, their PI velocity loops (B = Kt Kp, K = Kt Ki per
///     joint: devices/servo_drive.hpp) on the arm's planar free-floating inertia
///     H*_p = Hm + H0m^T S J_b obey  H*_p dq'' + B dq' + K dq = 0  between ticks, and each
///     tick's step of the commanded rates steps dq' by it (backward Euler, 5 steps a tick);
///     its end-effector image d = J*_e dq is what the loop sees, and the loop, closing at gain
///     g every h, leaves e_{k+1} = (1 - g h) e_k + (d_{k+1} - d_k) (none with `devices: {servo:
///     ideal}`). Refused where
///     |plan error| + |e| exceeds `tolerance` (1 mm, so that with the motion capture's 0.5 mm
///     noise on top the tracked error stays within 2 mm true and 3 mm measured; the property
///     test tests/control/ee_property_test.cpp holds it to that): "the end effector is
///     predicted to fall ... mm off the line at s = ...".

#include <Eigen/Core>
#include <string>

#include "fssim/control/control_spec.hpp"

namespace fssim::control {

/// The reference line of spec, starting at x0 [m, in I].
struct EeLine {
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero(), delta = Eigen::Vector2d::Zero();
  double start = 0.0, duration = 1.0;
  /// Progress s in [0, 1] at time t.
  double progress(double t) const;
  Eigen::Vector2d reference(double t) const { return x0 + progress(t) * delta; }
};

/// The line of `spec` from the end effector's position at the initial state of `s`.
EeLine lineOf(const EeTrackingSpec& spec, const Scenario& s);

/// What the plan found (figures for the report; `reason` empty when feasible).
struct EePlan {
  std::string reason;      ///< why not ("" = feasible); names s
  double s_fail = -1.0;    ///< progress where it failed
  double reach_min = 0.0, reach_max = 0.0;  ///< R_min, R_max [m]
  double error_max = 0.0;  ///< planned end effector off the line [m]
  double servo_error_max = 0.0;      ///< largest |e|: the drivers' lag left [m]
  double predicted_error_max = 0.0;  ///< largest |plan error| + |e| (check 3) [m]
  double sigma_min = 0.0;  ///< smallest singular value along the plan
  double speed_peak = 0.0; ///< largest |qdot_t| along the plan [rad/s]
  double joint_peak = 0.0; ///< largest |q| of the arm's links along the plan [rad]
  double yaw_max = 0.0;    ///< largest base yaw change along the plan [rad]
  bool feasible() const { return reason.empty(); }
};

/// Plans `spec`'s line for scenario `s` (its testbed, initial state and ground-station rate).
EePlan planEeLine(const EeTrackingSpec& spec, const Scenario& s);

}  // namespace fssim::control
