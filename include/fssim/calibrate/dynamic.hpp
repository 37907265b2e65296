#pragma once
/// @file dynamic.hpp
/// @brief Dynamic calibration (thesis Ch. V.E): from single-joint maneuvers (base pose and
/// joint readings before and after, the system at rest at both ends), estimate the links'
/// inertias about z and CoM positions b (distance from the CoM to the distal joint, com_x =
/// a - b), optionally their masses. The prediction is the analytic base-drift propagator
/// (fssim/dynamics/drift.hpp) with the attitude propagated and zero momentum: for a single
/// joint the base's end pose depends on the joint's start and end only, not on the timing, so
/// the joint path is taken linear in time. Derivatives: central differences through the
/// propagator (docs/CALIBRATION.md, "Dynamic calibration").

#include <string>

#include "fssim/calibrate/captures.hpp"
#include "fssim/calibrate/least_squares.hpp"
#include "fssim/calibrate/report.hpp"
#include "fssim/calibrate/testbed_edit.hpp"
#include "fssim/dynamics/dopri5.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim::calib {

struct DynamicOptions {
  std::string arm;           ///< arm whose links are calibrated (default: the only arm)
  Group group = Group::Thesis;
  bool masses = false;       ///< also estimate the link masses
  SolveSettings solve;
  /// Central-difference step relative to each parameter's value (Ceres relative_step_size).
  double relative_step = 1e-6;
  dyn::Dopri5Options ode;    ///< drift integration (rtol 1e-12 by default)
};

/// Base marker pose after maneuver `m` predicted for testbed `tb` (planar drift from the
/// measured pose before, zero momentum, joints linear from before to after).
Pose2d predictManeuver(const Testbed& tb, const Maneuver& m, const dyn::Dopri5Options& ode = {});

struct DynamicResult {
  CalibrationReport report;
  Eigen::VectorXd x;   ///< estimated parameter vector (report.params order)
  TestbedEdits edits;  ///< the determined parameters, to write into the testbed file
};

/// Runs the dynamic calibration from the testbed's current values (the kinematically
/// calibrated testbed). Throws UndeterminedError when the maneuvers leave a parameter
/// combination without any effect (rank deficient); poorly determined parameters are reported
/// (Parameter::determined) and not written back.
DynamicResult calibrateDynamic(const Testbed& tb, const ManeuverSet& maneuvers,
                               const DynamicOptions& opt, const Testbed* truth = nullptr);

/// Same from a table of maneuvers (the maneuver format, isManeuverTable) or of consecutive
/// captures at rest (a scenario's captures.csv, maneuversFromCaptures), with every link's
/// readings. What `fssim calibrate dynamic` and the Python module run.
DynamicResult calibrateDynamic(const Testbed& tb, const CsvTable& table, const DynamicOptions& opt,
                               const Testbed* truth = nullptr);

}  // namespace fssim::calib
