#pragma once
/// @file least_squares.hpp
/// @brief The least-squares engine of both calibrations: Levenberg-Marquardt in Ceres, the
/// covariance of the estimates (ceres::Covariance, scaled by the residual variance) and the
/// identifiability analysis of the Jacobian, before and after the solve. All Ceres code of
/// fssim lives in least_squares.cpp (one translation unit; Ceres is heavy to compile).
///
/// Residuals are noise-normalized: position errors divided by sigma_position, angle errors
/// (wrapped to (-pi, pi]) by sigma_angle, so the residual variance sigma0^2 is 1 when the
/// noise is as stated.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "fssim/calibrate/planar_fk.hpp"
#include "fssim/calibrate/report.hpp"

namespace fssim::calib {

struct SolveSettings {
  RobustLoss robust;
  double sigma_position = 0.5e-3;                ///< [m]
  double sigma_angle = 0.05 * M_PI / 180.0;      ///< [rad]
  int max_iterations = 200;
  double rank_tolerance = kRankTolerance;  ///< set by solveNumeric to kRankToleranceNumeric
};

struct SolveOutcome {
  bool refused = false;           ///< rank deficient at the starting point: not solved
  Eigen::VectorXd x;              ///< estimate (the start when refused)
  Eigen::MatrixXd covariance;     ///< scaled by sigma0^2 (empty when refused)
  Identifiability ident_start;    ///< at the starting point
  Identifiability ident;          ///< at the estimate
  double sigma0 = kNaN;           ///< sqrt(2 cost / (m - p)); 1 when m == p
  int residuals = 0;
  int iterations = 0;
  std::string termination;
  bool converged = false;
};

/// One capture as the kinematic residual sees it: base pose, chain joint readings, EE pose.
struct KinematicObservation {
  double base[3] = {0, 0, 0};
  std::vector<double> q;  ///< chain order
  double ee[3] = {0, 0, 0};
};

/// Kinematic calibration: residual = measured EE - planarEndEffector(chain, x, base, q),
/// automatic derivatives (Ceres Jets through the templated forward kinematics).
SolveOutcome solveKinematic(const PlanarChain& chain,
                            const std::vector<KinematicObservation>& obs,
                            const Eigen::VectorXd& x0, const SolveSettings& settings);

/// Residual block `block` (3 noise-normalized values) at parameters `x`; false when it cannot
/// be evaluated there (e.g. a non-physical inertia).
using BlockResidual = std::function<bool(const double* x, int block, double* r)>;

/// Generic calibration with `blocks` residual blocks of 3, derivatives by central differences
/// with relative step `relative_step` (Ceres NumericDiffOptions::relative_step_size).
SolveOutcome solveNumeric(int blocks, const BlockResidual& f, const Eigen::VectorXd& x0,
                          double relative_step, const SolveSettings& settings);

}  // namespace fssim::calib
