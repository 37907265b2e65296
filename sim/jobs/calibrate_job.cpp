#include "fssim/jobs/calibrate_job.hpp"

#include <fmt/format.h>

#include "fssim/calibrate/testbed_edit.hpp"

namespace fssim::jobs {

CalibrationResult runCalibration(const CalibrationJob& job) {
  const Testbed* truth = job.truth ? &*job.truth : nullptr;
  CalibrationResult res;
  if (job.kind == CalibrationKind::Kinematic) {
    calib::KinematicResult k =
        calib::calibrateKinematic(job.testbed, job.table, job.kinematic, truth);
    res.report = std::move(k.report);
    res.edits = std::move(k.edits);
  } else {
    calib::DynamicResult d = calib::calibrateDynamic(job.testbed, job.table, job.dynamic, truth);
    res.report = std::move(d.report);
    res.edits = std::move(d.edits);
  }
  res.report.truth_file = job.truth_file;
  return res;
}

std::string calibratedTestbedYaml(const CalibrationResult& r, const Testbed& tb,
                                  const std::string& testbed_file, const std::string& made_by) {
  const calib::CalibrationReport& rep = r.report;
  const bool kinematic = rep.kind == "kinematic";
  calib::TestbedEdits edits = r.edits;
  edits.comment = {
      fmt::format("{} calibration by {} from {} ({} {}),", kinematic ? "Kinematic" : "Dynamic",
                  made_by, rep.input, rep.observations, kinematic ? "captures" : "maneuvers"),
      fmt::format("starting from {}. Calibrated keys are per-link overrides.", testbed_file)};
  return calib::editTestbedYaml(testbed_file, tb, edits);
}

}  // namespace fssim::jobs
