#pragma once
/// @file table_ident.hpp
/// @brief Identification of the table and the bearings from coasting floats (issue 30 item 3):
/// the table's height field (its degree-1 terms are the tilt), the pads' drag (base, links), the
/// air tube's stiffness, damping and anchor, and the base's Izz, from motion-capture poses of the
/// base marker while the joints are held.
///
/// Model of one coasting run r (joints held at q_r): the base-drift propagator
/// (fssim/dynamics/drift.hpp, planar) under the disturbance model (devices::DisturbanceModel
/// through compare::DisturbanceWrenches: the same forces the simulation applies) of parameters x,
/// from the run's initial state s_r = [x, y, yaw, vx, vy, wz] of the base CoM (nuisance: estimated
/// beside x and marginalized). Residuals: measured minus predicted base marker pose at each
/// sample, divided by the VICON sigmas (0.5 mm, 0.05 deg by default: the thesis's figures used by
/// the simulated campaigns, docs/CALIBRATION.md). Levenberg-Marquardt (calib::solveNumericRuns),
/// covariance (J^T J)^-1 sigma0^2 at the estimate, rank and condition of the column-normalized
/// Jacobian.
///
/// Parameters x, in order: the field's coefficients c_ij [um] of u^i v^j for 1 <= i + j <= degree
/// (u = (x - x0) / L, v = (y - y0) / L), the drag of each base pad and of each link pad [N s/m]
/// (`bearings.pads: {base: {drag}, <link>: {drag}}`), the tube's k [N/m], c [N s/m] (and its
/// anchor x, y [m] with `estimate_anchor`), the base Izz [kg m^2]. The degree is chosen by held-out error: each degree from 1 to
/// `max_degree` is fitted on the training runs and predicts the held-out runs (their initial state
/// fitted on their first `held_out_fit_s` seconds, the parameters fixed); the degree of the least
/// held-out RMS position error is refitted on all runs.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/calibrate/report.hpp"
#include "fssim/devices/device_config.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim::calib {

/// One coasting run: joints held, the base marker's poses over time.
struct CoastingRun {
  std::string label;
  Eigen::VectorXd q;              ///< joint angles held [rad], link order
  std::vector<double> t;          ///< sample times [s] from the run's start (ascending)
  std::vector<Eigen::Vector3d> marker;  ///< measured base marker x, y [m], theta [rad] in I
};

struct TableIdentOptions {
  int max_degree = 3;                            ///< field degrees tried: 1 .. max_degree
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< field origin (x0, y0) [m]
  double scale = 2.0;                            ///< field scale L [m] (half the 4 m granite)
  double sigma_position = 0.5e-3;                ///< VICON [m]
  double sigma_angle = 0.05 * M_PI / 180.0;      ///< VICON [rad]
  std::vector<int> held_out;                     ///< run indices held out to choose the degree
  double held_out_fit_s = 5.0;                   ///< held-out runs' initial-state window [s]
  double relative_step = 1e-6;                   ///< numeric derivatives
  int max_iterations = 50;
  /// Estimate the tube's anchor too. Off by default: the anchor (where the tube hangs from) is
  /// measured in the lab, and with it free the tube's constant pull k (anchor - p) trades with
  /// the tilt (both a uniform force; only their moments differ).
  bool estimate_anchor = false;
};

/// The identified parameters, as the disturbance model takes them.
struct TableIdentParams {
  devices::TableField field;
  double drag_base = 0.0;   ///< per base pad [N s/m]
  double drag_link = 0.0;   ///< per link pad [N s/m]
  devices::TubeConfig tube;
  double base_izz = 0.0;    ///< [kg m^2]
};

struct TableIdentResult {
  int degree = 0;                       ///< chosen
  std::vector<double> held_out_rms;     ///< held-out RMS position error [m] per degree 1..max
  TableIdentParams estimate;
  std::vector<std::string> names;       ///< parameter names, the order of x
  Eigen::VectorXd x, sigma;             ///< estimate and standard deviation (NaN: undetermined)
  Identifiability ident;                ///< at the estimate, initial states marginalized
  double sigma0 = 0.0;
  bool converged = false;
  std::string termination;
  std::vector<int> iterations;          ///< LM iterations of each fit (degrees tried, then final)
  double tilt_angle = 0.0;              ///< [rad]: asin |grad z| of the degree-1 terms at x0
  double tilt_direction = 0.0;          ///< downhill, about I z from I x [rad]
  Eigen::Matrix2d tilt_cov = Eigen::Matrix2d::Zero();  ///< of (angle, direction)
  std::vector<std::string> undetermined;  ///< plain statements of what the runs could not fix
};

/// Identifies the parameters from `runs` on testbed `tb` (the arm's masses, lengths and
/// inertias taken as known; the base Izz, drags, field and tube start at `start`).
TableIdentResult identifyTable(const Testbed& tb, const std::vector<CoastingRun>& runs,
                               const TableIdentParams& start, const TableIdentOptions& opt);

/// The predicted base marker poses of a run under `p` from the base CoM state
/// s = [x, y, yaw, vx, vy, wz] at t = 0, at the run's sample times.
std::vector<Eigen::Vector3d> predictCoasting(const Testbed& tb, const TableIdentParams& p,
                                             const CoastingRun& run, const double* s);

/// The devices: settings of `p` (table_map: named `map_file`, bearings.pads drags, tube) as a
/// YAML snippet to paste under a scenario's `devices:`.
std::string devicesSnippet(const Testbed& tb, const TableIdentParams& p,
                           const std::string& map_file);
/// The device config of `p` (the table field, pad drags, tube) for `tb`.
devices::DeviceConfig deviceConfigOf(const Testbed& tb, const TableIdentParams& p);

}  // namespace fssim::calib
