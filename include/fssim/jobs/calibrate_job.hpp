#pragma once
/// @file calibrate_job.hpp
/// @brief The calibration jobs (`fssim calibrate kinematic|dynamic`, fssim.calibrate_kinematic
/// and fssim.calibrate_dynamic): a captures or maneuvers table and a testbed in, the report and
/// the edits of the calibrated testbed out (docs/CALIBRATION.md); calibratedTestbedYaml writes
/// the edits over the testbed file. The CLI and Python choose what to write; neither repeats
/// the calibration or the testbed file's layout.

#include <optional>
#include <string>

#include "fssim/calibrate/dynamic.hpp"
#include "fssim/calibrate/kinematic.hpp"
#include "fssim/util/csv.hpp"

namespace fssim::jobs {

enum class CalibrationKind { Kinematic, Dynamic };

struct CalibrationJob {
  CalibrationKind kind = CalibrationKind::Kinematic;
  Testbed testbed;               ///< the values to start from
  std::optional<Testbed> truth;  ///< fills the report's truth column
  std::string truth_file;        ///< named in the report ("" without truth)
  CsvTable table;                ///< captures (kinematic); maneuvers or captures (dynamic)
  calib::KinematicOptions kinematic;
  calib::DynamicOptions dynamic;
};

struct CalibrationResult {
  calib::CalibrationReport report;  ///< truth_file set from the job
  calib::TestbedEdits edits;        ///< without the header comment (calibratedTestbedYaml)
};

/// Runs the calibration the job describes (calib::calibrateKinematic / calibrateDynamic).
CalibrationResult runCalibration(const CalibrationJob& job);

/// The calibrated testbed: `r`'s edits written over `testbed_file` (the YAML `tb` was loaded
/// from), headed "<Kinematic|Dynamic> calibration by MADE_BY from INPUT (N captures|maneuvers),
/// starting from TESTBED_FILE. Calibrated keys are per-link overrides."
std::string calibratedTestbedYaml(const CalibrationResult& r, const Testbed& tb,
                                  const std::string& testbed_file, const std::string& made_by);

}  // namespace fssim::jobs
