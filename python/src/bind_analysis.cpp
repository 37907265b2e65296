// calibrate (kinematic, dynamic, design) from Python (compare and reactionless: bind_compare.cpp).
// Each runs the library code its `fssim` subcommand runs and returns that command's JSON report
// as a dict (built by the same report builders, converted number for number); files are written
// only when asked for. Long work runs with the GIL released.

#include <fmt/format.h>

#include "fssim/calibrate/design.hpp"
#include "fssim/calibrate/dynamic.hpp"
#include "fssim/calibrate/kinematic.hpp"
#include "fssim/jobs/calibrate_job.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/util/atomic_file.hpp"
#include "py_common.hpp"
#include "py_types.hpp"

namespace fssim::py {

namespace {

namespace fs = std::filesystem;
using OptPath = std::optional<fs::path>;

constexpr double kDeg = M_PI / 180.0;

std::optional<Testbed> optionalTestbed(const pyb::object& o) {
  if (o.is_none()) return std::nullopt;
  return testbedArg(o, "truth");
}

// A captures/maneuvers table: a CSV file, or a RunResult's captures (its captures.csv text).
calib::CsvTable tableArg(const pyb::object& o, const char* arg) {
  if (pyb::isinstance<RunRef>(o)) {
    const RunRef& run = o.cast<const RunRef&>();
    return calib::parseCsv(capturesCsv(*run.scenario, run.r),
                           (run.scenario->outputs.dir / "captures.csv").string());
  }
  return calib::readCsv(
      inputPath(castArg<fs::path>(o, arg, "an fssim.RunResult or a path")).string());
}

calib::SolveSettings solveSettings(const std::string& robust, double sigma_pos,
                                   double sigma_angle_deg) {
  calib::SolveSettings s;
  s.robust = calib::parseRobust(robust);
  s.sigma_position = sigma_pos;
  s.sigma_angle = sigma_angle_deg * kDeg;
  return s;
}

// A calibration job of `kind` on its testbed, truth and table (arguments of the Python call;
// `table_arg` names the table's argument in errors).
jobs::CalibrationJob calibrationJob(jobs::CalibrationKind kind, const pyb::object& testbed,
                                    const pyb::object& truth, const pyb::object& table,
                                    const char* table_arg) {
  jobs::CalibrationJob job;
  job.kind = kind;
  job.testbed = testbedArg(testbed, "testbed");
  job.truth = optionalTestbed(truth);
  job.truth_file = job.truth ? job.truth->source : "";
  job.table = tableArg(table, table_arg);
  return job;
}

// Runs the job (GIL released); the report dict; the report JSON and the calibrated testbed
// written when asked for.
pyb::object finishCalibration(const jobs::CalibrationJob& job, const OptPath& output,
                              const OptPath& json) {
  std::optional<jobs::CalibrationResult> r;
  {
    pyb::gil_scoped_release release;
    r = jobs::runCalibration(job);
  }
  const std::string report = calib::reportJson(r->report);
  if (output) {
    const std::string yaml =
        jobs::calibratedTestbedYaml(*r, job.testbed, job.testbed.source,
                                    fmt::format("fssim.calibrate_{} (Python)", r->report.kind));
    if (json) writeFileAtomic(*json, report);
    writeFileAtomic(*output, yaml);
  } else if (json) {
    writeFileAtomic(*json, report);
  }
  return fromJsonText(report);
}

pyb::object calibrateKinematic(const pyb::object& captures, const pyb::object& testbed,
                               const pyb::object& truth, const std::string& group,
                               const std::string& robust, const std::string& arm,
                               const std::string& ee, double sigma_pos, double sigma_angle_deg,
                               const std::string& base_pose, std::optional<double> sigma_base_pos,
                               std::optional<double> sigma_base_angle_deg, const OptPath& output,
                               const OptPath& json) {
  jobs::CalibrationJob job =
      calibrationJob(jobs::CalibrationKind::Kinematic, testbed, truth, captures, "captures");
  calib::KinematicOptions& opt = job.kinematic;
  opt.arm = arm;
  opt.ee = ee;
  opt.group = calib::parseGroup(group);
  opt.solve = solveSettings(robust, sigma_pos, sigma_angle_deg);
  if (base_pose != "estimated" && base_pose != "measured")
    throw InputError("<python>", 0, "base_pose", "'" + base_pose + "': estimated or measured");
  opt.base.estimate = base_pose == "estimated";
  opt.base.sigma_position = sigma_base_pos.value_or(sigma_pos);
  opt.base.sigma_angle = sigma_base_angle_deg.value_or(sigma_angle_deg) * kDeg;
  return finishCalibration(job, output, json);
}

pyb::object calibrateDynamic(const pyb::object& maneuvers, const pyb::object& testbed,
                             const pyb::object& truth, const std::string& group,
                             const std::string& robust, const std::string& arm, bool masses,
                             double step, double sigma_pos, double sigma_angle_deg,
                             const OptPath& output, const OptPath& json) {
  jobs::CalibrationJob job =
      calibrationJob(jobs::CalibrationKind::Dynamic, testbed, truth, maneuvers, "maneuvers");
  calib::DynamicOptions& opt = job.dynamic;
  opt.arm = arm;
  opt.group = calib::parseGroup(group);
  opt.masses = masses;
  opt.solve = solveSettings(robust, sigma_pos, sigma_angle_deg);
  opt.relative_step = step;
  return finishCalibration(job, output, json);
}

pyb::object calibrateDesign(const pyb::object& testbed, int captures, unsigned seed, int candidates,
                            double margin_deg, const std::string& criterion,
                            const std::string& group, const std::string& base_pose,
                            const std::string& arm, const std::string& ee, double sigma_pos,
                            double sigma_angle_deg, double speed_deg_s, const OptPath& output,
                            const std::optional<std::string>& name, const OptPath& json) {
  if (captures < 1)
    throw InputError("<python>", 0, "captures",
                     fmt::format("need at least 1 capture, not {}", captures));
  if (base_pose != "estimated" && base_pose != "measured")
    throw InputError("<python>", 0, "base_pose", "'" + base_pose + "': estimated or measured");
  const Testbed tb = testbedArg(testbed, "testbed");
  calib::DesignOptions opt;
  opt.kin.arm = arm;
  opt.kin.ee = ee;
  opt.kin.group = calib::parseGroup(group);
  opt.kin.solve.sigma_position = sigma_pos;
  opt.kin.solve.sigma_angle = sigma_angle_deg * kDeg;
  opt.kin.base.estimate = base_pose == "estimated";
  opt.kin.base.sigma_position = sigma_pos;
  opt.kin.base.sigma_angle = opt.kin.solve.sigma_angle;
  opt.captures = captures;
  opt.seed = seed;
  opt.candidates = candidates;
  opt.margin = margin_deg * kDeg;
  opt.criterion = calib::parseCriterion(criterion, "criterion");
  std::optional<calib::DesignResult> d;
  {
    pyb::gil_scoped_release release;
    d = calib::designKinematic(tb, opt);
  }
  const std::string report = calib::designJson(*d, opt);
  if (output) {
    calib::DesignScenarioOptions so;
    so.name = name.value_or(output->stem().string());
    so.testbed = fs::absolute(tb.source).lexically_normal().string();
    so.design_testbed = tb.source;
    so.criterion =
        opt.criterion == calib::DesignCriterion::D ? "D-optimal" : "A-optimal on the offsets";
    so.command = fmt::format("fssim.calibrate_design({}, captures={}, seed={}, criterion='{}')",
                             tb.source, captures, seed, criterion);
    so.speed_deg_s = speed_deg_s;
    so.position_sigma = sigma_pos;
    so.angle_sigma_deg = sigma_angle_deg;
    writeFileAtomic(*output, calib::designScenarioYaml(tb, *d, so));
  }
  if (json) writeFileAtomic(*json, report);
  return fromJsonText(report);
}

}  // namespace

void bindCompare(pyb::module_& m);
void bindReactionless(pyb::module_& m);

void bindAnalysis(pyb::module_& m) {
  bindCompare(m);
  bindReactionless(m);
  m.def("calibrate_kinematic", &calibrateKinematic, pyb::arg("captures"), pyb::arg("testbed"),
        pyb::kw_only(), pyb::arg("truth") = pyb::none(), pyb::arg("group") = "thesis",
        pyb::arg("robust") = "", pyb::arg("arm") = "", pyb::arg("ee") = "",
        pyb::arg("sigma_pos") = 0.5e-3, pyb::arg("sigma_angle_deg") = 0.05,
        pyb::arg("base_pose") = "estimated", pyb::arg("sigma_base_pos") = pyb::none(),
        pyb::arg("sigma_base_angle_deg") = pyb::none(), pyb::arg("output") = pyb::none(),
        pyb::arg("json") = pyb::none(),
        "Kinematic calibration (`fssim calibrate kinematic`, docs/CALIBRATION.md) from a\n"
        "captures CSV or a RunResult's captures; testbed/truth: paths or fssim.Testbed.\n"
        "Returns the report as a dict (the JSON report's keys and numbers); output: write\n"
        "the calibrated testbed YAML; json: write the report. fssim.UndeterminedError when\n"
        "the captures cannot determine every parameter.");
  m.def("calibrate_dynamic", &calibrateDynamic, pyb::arg("maneuvers"), pyb::arg("testbed"),
        pyb::kw_only(), pyb::arg("truth") = pyb::none(), pyb::arg("group") = "thesis",
        pyb::arg("robust") = "", pyb::arg("arm") = "", pyb::arg("masses") = false,
        pyb::arg("step") = 1e-6, pyb::arg("sigma_pos") = 0.5e-3, pyb::arg("sigma_angle_deg") = 0.05,
        pyb::arg("output") = pyb::none(), pyb::arg("json") = pyb::none(),
        "Dynamic calibration (`fssim calibrate dynamic`): link Izz and CoM b (masses too with\n"
        "masses=True) from a maneuvers CSV, consecutive captures at rest, or a RunResult.\n"
        "Returns the report dict; output/json as calibrate_kinematic.");
  m.def("calibrate_design", &calibrateDesign, pyb::arg("testbed"), pyb::kw_only(),
        pyb::arg("captures") = 30, pyb::arg("seed") = 1, pyb::arg("candidates") = 3000,
        pyb::arg("margin_deg") = 2.0, pyb::arg("criterion") = "d", pyb::arg("group") = "thesis",
        pyb::arg("base_pose") = "estimated", pyb::arg("arm") = "", pyb::arg("ee") = "",
        pyb::arg("sigma_pos") = 0.5e-3, pyb::arg("sigma_angle_deg") = 0.05,
        pyb::arg("speed_deg_s") = 40.0, pyb::arg("output") = pyb::none(),
        pyb::arg("name") = pyb::none(), pyb::arg("json") = pyb::none(),
        "Kinematic campaign design (`fssim calibrate design`): the most informative capture\n"
        "poses. Returns the design JSON as a dict (parameters with predicted sigmas, poses in\n"
        "degrees); output: write it as a runnable scenario YAML.");
}

}  // namespace fssim::py
