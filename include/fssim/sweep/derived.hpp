#pragma once
/// @file derived.hpp
/// @brief Quantities a sweep metric can ask for by name (`derived:` in the sweep file), computed
/// from a case's testbed and run. Conventions: docs/NOTATION.md; r_0 is the base CoM, e_z the
/// table normal, P_xy the projection on the table plane.
///
/// Ratios of the testbed (no run needed):
/// - `mass_ratio` = m_B / sum_i m_i: base over manipulator mass;
/// - `inertia_ratio` = I_B,zz / I_m,zz with I_m,zz = sum_i (e_z^T R_i I_i R_i^T e_z +
///   m_i |P_xy (r_i - r_0)|^2), the manipulator's moment of inertia about the vertical axis
///   through the base CoM with every joint at zero (arms fully extended), base at the origin.
///
/// Per maneuver k (the windows [t0, t1] of compare::maneuverWindows: a command, or overlapping
/// commands, to the next one's start), from the state rows at t0 and t1 (one row per physics
/// step, so t0 and t1 are rows):
/// - `base_rotation` = |yaw(t1) - yaw(t0)| [rad];
/// - `base_shift` = |P_xy (r_0(t1) - r_0(t0))| [m];
/// - `ee_travel` = max over end effectors of |p_fix - p(t0)| [m], the displacement a fixed-base
///   model predicts, p_fix = FK(base pose at t0, q(t1));
/// - `ee_error` = max over end effectors of |p_fix - p(t1)| [m], p(t) = FK(base pose(t), q(t))
///   (the simulated end effector: the kinematics are exact);
/// - `fixed_base_error` = ee_error / ee_travel: the end-effector position error of a model
///   that ignores the base's reaction (no coupling), relative to the end-effector travel.
/// End effectors: the distal point (a, 0, 0) of every leaf link. With `maneuver: k` the value of
/// maneuver k, otherwise the largest over the maneuvers.

#include <string>
#include <vector>

#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/runner.hpp"

namespace fssim::sweep {

/// The names above.
const std::vector<std::string>& derivedNames();
/// Does the quantity need a run with one state row per physics step (per-maneuver ones)?
bool derivedPerManeuver(const std::string& name);

/// mass_ratio, inertia_ratio of a testbed.
double massRatio(const Testbed& tb);
double inertiaRatio(const Testbed& tb);

/// One maneuver's figures.
struct ManeuverFigures {
  double t0 = 0.0, t1 = 0.0;
  double base_rotation = 0.0, base_shift = 0.0, ee_travel = 0.0, ee_error = 0.0;
  double fixed_base_error = 0.0;
};

/// The per-maneuver figures of a run recorded at every physics step. Throws
/// std::invalid_argument when the rows are not one per step.
std::vector<ManeuverFigures> maneuverFigures(const Scenario& s, const RunResult& r);

/// The value of derived quantity `name` (maneuver -1: the largest over the maneuvers).
/// `maneuvers` may be empty for the testbed ratios. Throws std::out_of_range for a maneuver
/// index the run does not have.
double derivedValue(const std::string& name, int maneuver, const Scenario& s,
                    const std::vector<ManeuverFigures>& maneuvers);

}  // namespace fssim::sweep
