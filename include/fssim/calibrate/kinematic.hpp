#pragma once
/// @file kinematic.hpp
/// @brief Kinematic calibration (thesis Ch. V.D, done here with Levenberg-Marquardt and
/// automatic derivatives): from captures of base pose, end-effector pose and joint readings,
/// estimate the DH lengths, the joint offsets and the base-to-joint-1 placement of one arm
/// chain. Joint 1's offset is not estimated (the base-to-joint-1 angle carries it). By default
/// each capture's base pose is estimated too, as a nuisance parameter observed by the captured
/// base pose (errors in variables: the VICON base pose is as noisy as the end effector's).
/// Model: planar_fk.hpp; method and formats: docs/CALIBRATION.md.

#include <string>
#include <vector>

#include "fssim/calibrate/captures.hpp"
#include "fssim/calibrate/least_squares.hpp"
#include "fssim/calibrate/planar_fk.hpp"
#include "fssim/calibrate/report.hpp"
#include "fssim/calibrate/testbed_edit.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim::calib {

struct KinematicOptions {
  std::string arm;  ///< arm to calibrate (default: the testbed's only arm)
  std::string ee;   ///< leaf link carrying the end effector (default: the arm's only leaf)
  Group group = Group::Thesis;
  SolveSettings solve;
  BasePoseModel base;  ///< estimated base poses (default) or the measured ones as exact
};

/// The root-to-leaf chain of the arm and end effector `opt` names, checked to be what the
/// planar model describes (revolute joints about z, each joint at its parent's distal point).
/// Throws InputError naming the testbed file otherwise.
std::vector<int> calibrationChain(const Testbed& tb, const std::string& arm, const std::string& ee);

struct KinematicResult {
  CalibrationReport report;
  PlanarChain chain;
  Eigen::VectorXd x;     ///< estimated parameter vector (report.params order)
  Eigen::MatrixXd base;  ///< estimated base marker poses, a row per capture (empty: measured)
  TestbedEdits edits;    ///< what to write into the testbed file
};

/// Runs the kinematic calibration from the testbed's current values. `truth` (optional) fills
/// the report's truth column. Throws UndeterminedError when the captures are too few or too
/// alike to determine every parameter.
KinematicResult calibrateKinematic(const Testbed& tb, const CaptureSet& captures,
                                   const KinematicOptions& opt, const Testbed* truth = nullptr);

/// Same from a captures table (docs/CALIBRATION.md; a scenario's captures.csv reads as it
/// stands): the chain `opt` names (calibrationChain), its captures (readCaptures), then the
/// calibration above. What `fssim calibrate kinematic` and the Python module run.
KinematicResult calibrateKinematic(const Testbed& tb, const CsvTable& captures,
                                   const KinematicOptions& opt, const Testbed* truth = nullptr);

/// The chain and parameter vector describing `tb` itself for the arm/ee/grouping of `opt`
/// (the starting point of a calibration; for tests, the truth).
PlanarChain kinematicChain(const Testbed& tb, const KinematicOptions& opt, Eigen::VectorXd& x,
                           std::vector<Parameter>& params);

/// The truth column of `params` (kinematicChain's layout for `opt`): each parameter's value in
/// the `truth` testbed, when every link it groups has the same value there (else left NaN).
void kinematicTruth(const Testbed& truth, const KinematicOptions& opt,
                    std::vector<Parameter>& params);

}  // namespace fssim::calib
