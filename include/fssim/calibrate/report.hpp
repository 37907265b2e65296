#pragma once
/// @file report.hpp
/// @brief What a calibration reports (docs/CALIBRATION.md, "Report"): the estimated parameters
/// with their standard deviations, the truth and the thesis's published values beside them,
/// the residuals, and the identifiability analysis (singular values of the column-normalized
/// Jacobian, rank, condition, the parameter combinations the data cannot tell apart). Printed
/// as text and written as JSON.

#include <Eigen/Core>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "fssim/util/error.hpp"

namespace fssim::calib {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// How link parameters are shared.
enum class Group {
  Thesis,   ///< as the thesis did: links before the last share one value, the last its own
  PerLink,  ///< one value per link
};
Group parseGroup(const std::string& s);  ///< "thesis" | "per-link"

/// Optional robust loss on the noise-normalized residuals.
struct RobustLoss {
  std::string kind;    ///< "" (plain least squares), "huber" or "cauchy"
  double scale = 0.0;  ///< in noise sigmas: residuals beyond it are down-weighted
};
/// Parses "huber:SCALE" / "cauchy:SCALE" / "" (InputError naming `--robust` on failure).
RobustLoss parseRobust(const std::string& s);

/// One estimated parameter. Values are SI (angles in radians); `display` converts to the unit
/// shown (e.g. 180/pi for "deg").
struct Parameter {
  std::string name;  ///< e.g. "length[A,B,C]", "offset[B]", "base_to_joint1.theta", "Izz[A,B,C,D]"
  std::string unit;  ///< shown unit: "m", "deg", "kg m^2", "kg"
  double display = 1.0;
  std::vector<int> links;  ///< testbed links it applies to (none for base_to_joint1)
  double initial = kNaN, estimate = kNaN, sigma = kNaN;
  double truth = kNaN;   ///< from --truth, when it has one value for the parameter
  double thesis = kNaN;  ///< the thesis's published value (Figures 64, 65), when it applies
  double scale = 1.0;    ///< typical magnitude [SI]: determined when sigma < 0.1 scale
  bool determined = false;
};

/// Identifiability of the parameters from the Jacobian of the weighted residuals.
struct Identifiability {
  Eigen::VectorXd singular_values;  ///< of the column-normalized Jacobian, descending
  int rank = 0;                     ///< singular values above the tolerance * the largest
  double condition = kNaN;          ///< largest / smallest singular value
  /// For each direction of the null space (and each parameter the residuals ignore): the
  /// parameters that move along it.
  std::vector<std::vector<int>> null_directions;
  Eigen::MatrixXd correlation;  ///< from the covariance (empty when rank deficient)
};

/// Relative singular-value threshold of the rank (column-normalized Jacobian) for exact
/// (automatic) derivatives, and for central differences, whose relative error (~1e-6 at a
/// relative step of 1e-6 and integrator rtol 1e-12) hides an exact null space below it.
constexpr double kRankTolerance = 1e-8;
constexpr double kRankToleranceNumeric = 1e-4;

/// Rank, condition and null space of `J` (rows: weighted residuals, columns: parameters);
/// singular values below `tolerance` times the largest count as zero.
Identifiability analyzeJacobian(const Eigen::MatrixXd& J, double tolerance = kRankTolerance);

/// Mean, standard deviation and largest magnitude of a list of residuals.
struct ResidualStats {
  double mean = kNaN, std = kNaN, max_abs = kNaN;
};
ResidualStats residualStats(const std::vector<double>& r);

/// One observation's residual at the estimate (kinematic: a capture).
struct ObservationResidual {
  int line = 0;              ///< CSV line
  double position = kNaN;    ///< |measured - predicted| end-effector position [m]
  double angle = kNaN;       ///< measured - predicted end-effector angle [rad]
  double normalized = kNaN;  ///< RMS of its 3 noise-normalized residuals (~1 at the stated noise)
  bool outlier = false;      ///< see flagOutliers()
};

/// An observation is an outlier when its normalized residual exceeds both kOutlierSigmas and
/// kOutlierFactor times the median one (robust to the fit being dragged by the outliers: with
/// Gaussian noise as stated, 5 sigmas RMS over 3 components is a 1e-15 event).
constexpr double kOutlierSigmas = 5.0;
constexpr double kOutlierFactor = 5.0;
/// Sets `outlier` on each entry; returns how many are.
int flagOutliers(std::vector<ObservationResidual>& r);

struct CalibrationReport {
  std::string kind;         ///< "kinematic" | "dynamic"
  std::string input;        ///< captures / maneuvers file
  std::string testbed;      ///< starting testbed
  std::string truth_file;   ///< --truth, if given
  std::string prediction;   ///< what predicts the observations
  std::string derivatives;  ///< how the Jacobian is obtained
  int observations = 0;     ///< captures / maneuvers used
  int residuals = 0;
  std::vector<Parameter> params;
  Identifiability ident;
  ResidualStats position;  ///< distance between measured and predicted positions [m]
  ResidualStats angle;     ///< signed angle residuals, measured - predicted [rad]
  /// Kinematic: "estimated" (each capture's base pose is a nuisance parameter) or "measured"
  /// (taken as exact). The residuals above predict from the measured base pose either way.
  std::string base_pose;
  int nuisance = 0;             ///< nuisance parameters estimated beside `params`
  ResidualStats base_position;  ///< |estimated - measured base marker position| [m]
  ResidualStats base_angle;     ///< estimated - measured base angle [rad]
  int iterations = 0;
  std::string termination;
  bool converged = false;
  double sigma0 = kNaN;  ///< sqrt of the residual variance (weighted, in noise sigmas)
  std::vector<ObservationResidual> per_observation;  ///< kinematic: per capture, file order
  std::vector<std::string> notes;

  /// Names of the parameters in any null direction.
  std::vector<std::string> undeterminedNames() const;
};

/// The report as text (a table of estimates, sigmas, truth and thesis values, residuals and
/// identifiability).
std::string formatReport(const CalibrationReport& r);
/// The report as JSON (SI values; 2-space indent).
std::string reportJson(const CalibrationReport& r);

/// The data cannot determine some parameters: what() names them and says why.
class UndeterminedError : public Error {
 public:
  UndeterminedError(const std::string& message, std::vector<std::string> params)
      : Error(ErrorKind::Undetermined, "", 0, "", message), params_(std::move(params)) {}
  const std::vector<std::string>& params() const { return params_; }

 private:
  std::vector<std::string> params_;
};

}  // namespace fssim::calib
