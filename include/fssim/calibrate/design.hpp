#pragma once
/// @file design.hpp
/// @brief Experiment design for the kinematic calibration: choose the N capture poses, within
/// the joints' reach (mechanical travel and firmware limit, less a margin), that determine the
/// calibration parameters best, before the hardware is floated.
///
/// Each candidate pose q contributes the information M(q) = R(q)^T R(q), R the noise-normalized
/// Jacobian of its end-effector and base-pose residuals with the capture's base pose
/// marginalized (eliminateNuisance(), the same measurement model and weights as
/// solveKinematic()). A design's information is the sum over its poses; its predicted
/// covariance M^-1 (sigma0 = 1). Poses are chosen from seeded random candidates plus the
/// corners of the reach box by greedy selection followed by Fedorov exchange, maximizing
/// log det of the scaled information (D-optimal) or minimizing the summed joint-offset
/// variances (A-optimal on the offsets). Method and figures: docs/CALIBRATION.md.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/calibrate/kinematic.hpp"

namespace fssim::calib {

/// Random campaigns averaged for the "random poses" column (DesignResult::random_sigma).
inline constexpr int kRandomDraws = 20;

enum class DesignCriterion { D, AOffsets };

/// Parses "d" or "a-offsets"; anything else is an InputError on `key`.
DesignCriterion parseCriterion(const std::string& s, const std::string& key);

struct DesignOptions {
  KinematicOptions kin;   ///< arm, end effector, grouping, noise sigmas, base-pose model
  int captures = 30;      ///< N, poses to choose
  unsigned seed = 1;      ///< candidate draw
  int candidates = 3000;  ///< random candidates (the reach box's corners are added)
  double margin = 2.0 * M_PI / 180.0;      ///< kept from each end of the reach [rad]
  double resolution = 0.1 * M_PI / 180.0;  ///< poses rounded to this (the scenario's 0.1 deg)
  DesignCriterion criterion = DesignCriterion::D;
  int max_exchange_passes = 20;
};

struct DesignResult {
  PlanarChain chain;
  std::vector<Parameter> params;       ///< the calibration's parameters (initial: the testbed's)
  std::vector<Eigen::VectorXd> poses;  ///< chosen joint angles, chain order [rad]
  Eigen::VectorXd lower, upper;        ///< the candidate box per chain joint [rad]
  Eigen::MatrixXd covariance;          ///< predicted covariance of the parameters
  Eigen::VectorXd sigma;               ///< its standard deviations (params order)
  Eigen::VectorXd random_sigma;        ///< mean predicted sigmas of random campaigns of N poses
  double log_det = 0.0;                ///< log det of the scaled information
  int exchanges = 0;                   ///< exchange swaps made after the greedy pass
  int candidate_count = 0;
};

/// Information on the chain's parameters `x` from one capture at joint angles `q` (chain
/// order), base pose marginalized when `base.estimate`. Invariant under the base pose (the
/// residual weights are isotropic in the plane), so it is evaluated at the origin.
Eigen::MatrixXd poseInformation(const PlanarChain& chain, const Eigen::VectorXd& x,
                                const Eigen::VectorXd& q, const SolveSettings& settings,
                                const BasePoseModel& base);

/// Predicted covariance (sigma0 = 1) of the parameters from captures at `poses`; empty when
/// the information is singular.
Eigen::MatrixXd predictedCovariance(const PlanarChain& chain, const Eigen::VectorXd& x,
                                    const std::vector<Eigen::VectorXd>& poses,
                                    const SolveSettings& settings, const BasePoseModel& base);

/// The designed campaign for testbed `tb`. Throws InputError (key "--captures") when N
/// captures cannot determine the parameters.
DesignResult designKinematic(const Testbed& tb, const DesignOptions& opt);

/// `count` uniform random poses in the box of `d` (rounded like the design), for comparison.
std::vector<Eigen::VectorXd> randomPoses(const DesignResult& d, int count, unsigned seed,
                                         double resolution);

struct DesignScenarioOptions {
  std::string name;                     ///< scenario name
  std::string testbed;                  ///< testbed path the scenario simulates (its ground truth)
  std::string design_testbed;           ///< testbed the design was made for (comment)
  std::string command;                  ///< command line that made it (comment)
  std::string criterion = "D-optimal";  ///< named in the comment
  double speed_deg_s = 40.0;
  double position_sigma = 0.5e-3;  ///< simulated VICON noise [m]
  double angle_sigma_deg = 0.05;   ///< simulated VICON noise [deg]
  unsigned scenario_seed = 8;
};

/// A runnable scenario (docs/SCENARIOS.md) visiting the designed poses, ordered to shorten the
/// travel from the zero pose: per pose the chain joints move in turn (cosine profile), the
/// last move carrying a capture at rest, as in scenarios/calibration_campaign_kinematic.yaml.
/// `tb` is the testbed of the design (link names).
std::string designScenarioYaml(const Testbed& tb, const DesignResult& d,
                               const DesignScenarioOptions& opt, double* duration = nullptr);

/// The design as JSON: parameters with predicted sigmas, and the poses in degrees.
std::string designJson(const DesignResult& d, const DesignOptions& opt);

/// Human-readable summary: predicted sigmas per parameter and the criterion.
std::string formatDesign(const DesignResult& d);

/// The poses of `d` in visiting order (nearest next pose from zero, by the longest joint move).
std::vector<Eigen::VectorXd> visitingOrder(const std::vector<Eigen::VectorXd>& poses);

}  // namespace fssim::calib
