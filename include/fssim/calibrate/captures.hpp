#pragma once
/// @file captures.hpp
/// @brief The calibration inputs a lab fills from its logs (format: docs/CALIBRATION.md):
/// - captures (kinematic calibration): one row per capture at rest, base pose, end-effector
///   pose and joint readings;
/// - maneuvers (dynamic calibration): one row per single-joint maneuver, base pose and joint
///   readings before and after.
/// Columns are found by name (extra columns are ignored, so a scenario's captures.csv reads as
/// it stands); every problem is an fssim::InputError naming the file, the CSV line and the
/// column.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/model/testbed.hpp"
#include "fssim/util/csv.hpp"

namespace fssim::calib {

/// Captures and maneuver tables are read by fssim's one CSV reader (fssim/util/csv.hpp).
using fssim::CsvTable;
using fssim::parseCsv;
using fssim::readCsv;

/// Bounds on the values read (SI): beyond them a value is refused on its line and column. Far
/// outside any table (4 m) and any joint's travel, and small enough that the noise-normalized
/// residuals and their squares stay finite.
constexpr double kMaxCapturePosition = 1000.0;  ///< [m]
constexpr double kMaxCaptureAngle = 1000.0;     ///< [rad] (base yaw may wind up over many turns)

/// A planar pose [x, y, theta] in I [m, m, rad].
using Pose2d = Eigen::Vector3d;

/// One capture of the kinematic campaign.
struct Capture {
  int line = 0;          ///< CSV line
  Pose2d base;           ///< base marker pose
  Pose2d ee;             ///< end-effector pose
  Eigen::VectorXd q;     ///< joint readings of every testbed link [rad] (NaN: not in the file)
};

/// The captures of one end effector (leaf link `ee_link`).
struct CaptureSet {
  std::string file;
  std::string ee_name;
  std::vector<Capture> captures;
  int skipped_not_at_rest = 0;  ///< rows with at_rest = 0, left out
};

/// Reads captures for the end effector of leaf link `ee_link`, needing the readings of the
/// links in `needed_links` (testbed indices). End-effector columns: `ee_*` or `<leaf>_*`.
CaptureSet readCaptures(const CsvTable& t, const Testbed& tb, int ee_link,
                        const std::vector<int>& needed_links);

/// One single-joint maneuver of the dynamic campaign.
struct Maneuver {
  int line = 0;
  Pose2d base_before, base_after;      ///< base marker poses
  Eigen::VectorXd q_before, q_after;   ///< joint readings of every testbed link [rad]
  int moved_link = -1;                 ///< the one link whose joint moved
};

struct ManeuverSet {
  std::string file;
  std::vector<Maneuver> maneuvers;
};

/// A joint counts as moved in a maneuver when its reading changes by more than this [rad].
constexpr double kMovedThreshold = 0.5 * 3.14159265358979323846 / 180.0;

/// Reads maneuvers (`before_`/`after_` columns) needing the readings of `needed_links`
/// (testbed indices; the joints of other links are taken as held). A row where no joint or
/// more than one joint moved is an InputError on its line.
ManeuverSet readManeuvers(const CsvTable& t, const Testbed& tb,
                          const std::vector<int>& needed_links);

/// Maneuvers from consecutive captures (a scenario's captures.csv: base pose and joint readings
/// at rest after each move): each pair of consecutive rows is one maneuver. Rows with
/// at_rest = 0 are an error (the pose would not be the end of a maneuver), and so is a pair in
/// which more than one joint moved; a pair in which no joint moved is skipped.
ManeuverSet maneuversFromCaptures(const CsvTable& t, const Testbed& tb,
                                  const std::vector<int>& needed_links);

/// True when `t` has the `before_`/`after_` columns of the maneuver format.
bool isManeuverTable(const CsvTable& t);

/// Writes captures in the documented format (angles in degrees), e.g. from a simulated
/// campaign: `base_x,base_y,base_theta_deg,ee_x,ee_y,ee_theta_deg,q_<link>_deg...`.
std::string capturesCsv(const Testbed& tb, const std::vector<int>& links,
                        const std::vector<Capture>& captures);
/// Writes maneuvers in the documented format (angles in degrees).
std::string maneuversCsv(const Testbed& tb, const std::vector<int>& links,
                         const std::vector<Maneuver>& maneuvers);

}  // namespace fssim::calib
