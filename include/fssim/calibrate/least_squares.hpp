#pragma once
/// @file least_squares.hpp
/// @brief The least-squares engine of both calibrations: Levenberg-Marquardt in Ceres, the
/// covariance of the estimates ((R^T R)^-1 scaled by the residual variance, R the Jacobian of
/// the parameters with the nuisance eliminated: the Schur complement, computed block by block
/// from the sparse Jacobian, so time and memory grow linearly with the captures) and the
/// identifiability analysis of the Jacobian, before and after the solve. Ceres' own log lines
/// are silenced (the outcome is reported by fssim). All Ceres code of
/// fssim lives in least_squares.cpp (one translation unit; Ceres is heavy to compile).
///
/// Residuals are noise-normalized: position errors divided by sigma_position, angle errors
/// (wrapped to (-pi, pi]) by sigma_angle, so the residual variance sigma0^2 is 1 when the
/// noise is as stated.
///
/// The kinematic calibration can estimate nuisance parameters beside the calibration
/// parameters x: each capture's true base pose (errors in variables). The identifiability
/// analysis and the covariance are then those of x with the nuisance parameters marginalized
/// (eliminateNuisance()).

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "fssim/calibrate/planar_fk.hpp"
#include "fssim/calibrate/report.hpp"

namespace fssim::calib {

struct SolveSettings {
  RobustLoss robust;
  double sigma_position = 0.5e-3;            ///< [m]
  double sigma_angle = 0.05 * M_PI / 180.0;  ///< [rad]
  int max_iterations = 200;
  double function_tolerance = 1e-16;  ///< Ceres: stop when the cost changes by less (relative)
  double rank_tolerance = kRankTolerance;  ///< set by solveNumeric to kRankToleranceNumeric
};

struct SolveOutcome {
  bool refused = false;         ///< rank deficient at the starting point: not solved
  Eigen::VectorXd x;            ///< estimate (the start when refused)
  Eigen::MatrixXd covariance;   ///< scaled by sigma0^2 (empty when refused)
  Identifiability ident_start;  ///< at the starting point
  Identifiability ident;        ///< at the estimate
  double sigma0 = kNaN;         ///< sqrt(2 cost / (m - p)); 1 when m == p
  int residuals = 0;            ///< m, net of the nuisance parameters (3 per capture)
  Eigen::MatrixXd base;         ///< estimated base poses, a row per capture (empty: measured)
  int iterations = 0;
  std::string termination;
  bool converged = false;

  /// Copies the solver's figures (residual count, identifiability at the estimate, iterations,
  /// termination, convergence, sigma0) into a report.
  void fillReport(CalibrationReport& rep) const;

  /// Copies the estimates into the report's parameters (same order as x): estimate, sigma
  /// (sqrt of the covariance's diagonal; NaN when refused), determined (sigma < 0.1 scale and
  /// on no null direction of the identifiability analysis at the estimate).
  void fillEstimates(CalibrationReport& rep) const;
};

/// The report's note naming the robust loss, when one is set (the last note of a calibration).
void noteRobustLoss(const SolveSettings& settings, CalibrationReport& rep);

/// One capture as the kinematic residual sees it: base pose, chain joint readings, EE pose.
struct KinematicObservation {
  double base[3] = {0, 0, 0};
  std::vector<double> q;  ///< chain order
  double ee[3] = {0, 0, 0};
};

/// How the kinematic calibration treats the captured base poses.
struct BasePoseModel {
  /// true: each capture's base pose b_i is estimated beside the parameters, with the measured
  /// base pose as a residual (errors in variables); false: the measured pose is taken as exact.
  bool estimate = true;
  double sigma_position = 0.5e-3;            ///< base marker position noise, 1 sigma [m]
  double sigma_angle = 0.05 * M_PI / 180.0;  ///< base marker angle noise, 1 sigma [rad]
};

/// Kinematic calibration, automatic derivatives (Ceres Jets through the templated forward
/// kinematics). Residuals per capture: measured EE - planarEndEffector(chain, x, b_i, q), and,
/// when the base poses are estimated, measured base - b_i (normalized by the base sigmas), in
/// one block of 6 so that a robust loss weighs each capture as a whole; otherwise b_i is the
/// measured base pose.
SolveOutcome solveKinematic(const PlanarChain& chain, const std::vector<KinematicObservation>& obs,
                            const Eigen::VectorXd& x0, const SolveSettings& settings,
                            const BasePoseModel& base = {});

/// The Jacobian of the first `p` columns of `J` with the other columns (nuisance parameters,
/// in blocks of `block` columns, each seen by rows that see no other nuisance block)
/// eliminated: the rows that see a block are projected on the orthogonal complement of its
/// columns. The result R has R^T R = the Schur complement of the nuisance in J^T J, the
/// information on the first p parameters with the nuisance marginalized; rows that see no
/// nuisance are kept as they are. A block seen by k rows leaves k - block rows.
Eigen::MatrixXd eliminateNuisance(const Eigen::MatrixXd& J, int p, int block);

/// Residual block `block` (3 noise-normalized values) at parameters `x`; false when it cannot
/// be evaluated there (e.g. a non-physical inertia).
using BlockResidual = std::function<bool(const double* x, int block, double* r)>;

/// Generic calibration with `blocks` residual blocks of 3, derivatives by central differences
/// with relative step `relative_step` (Ceres NumericDiffOptions::relative_step_size).
SolveOutcome solveNumeric(int blocks, const BlockResidual& f, const Eigen::VectorXd& x0,
                          double relative_step, const SolveSettings& settings);

/// Residuals of run `run` (its `sizes[run]` noise-normalized values) at the parameters `x` and
/// the run's own nuisance parameters `n`; false when they cannot be evaluated there.
using RunResidual = std::function<bool(const double* x, const double* n, int run, double* r)>;

/// Generic calibration over runs, each with its own block of nuisance parameters (e.g. a coasting
/// run's initial state; `nuisance0` row r starts run r's, its columns the block size), eliminated
/// in each LM step (DENSE_SCHUR) and marginalized in the covariance and the identifiability
/// (eliminateNuisance()). `lower` (size of x or empty) bounds x from below (-inf: free).
/// Derivatives by forward differences at `relative_step` (half the evaluations of central
/// ones: each run is a long propagation). SolveOutcome::base holds the
/// estimated nuisance, a row per run.
SolveOutcome solveNumericRuns(const RunResidual& f, const std::vector<int>& sizes,
                              const Eigen::VectorXd& x0, const Eigen::VectorXd& lower,
                              const Eigen::MatrixXd& nuisance0, double relative_step,
                              const SolveSettings& settings);

}  // namespace fssim::calib
