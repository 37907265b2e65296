// `fssim calibrate kinematic CAPTURES.csv --testbed X.yaml` and
// `fssim calibrate dynamic MANEUVERS.csv --testbed X.yaml`: calibration from motion-capture
// campaigns (docs/CALIBRATION.md); `fssim calibrate design --testbed X.yaml --captures N -o
// S.yaml`: a designed kinematic campaign written as a runnable scenario.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "cli/calibrate_table.hpp"
#include "cli/command.hpp"
#include "fssim/calibrate/design.hpp"
#include "fssim/jobs/calibrate_job.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/data_paths.hpp"

namespace fssim::cli {
namespace {

struct CalibrateArgs {
  std::string input;
  std::string testbed;
  std::string output;
  std::string json;
  std::string truth;
  std::string group = "thesis";
  std::string robust;
  std::string arm;
  std::string ee;
  double sigma_position = 0.5e-3;
  double sigma_angle_deg = 0.05;
  std::string base_pose = "estimated";
  double sigma_base_position = -1.0;   // < 0: --sigma-pos
  double sigma_base_angle_deg = -1.0;  // < 0: --sigma-angle-deg
  bool masses = false;
  double step = 1e-6;
};

void addCommon(CLI::App& sub, CalibrateArgs& a, const std::string& what) {
  sub.add_option("input", a.input, what + " CSV (format: docs/CALIBRATION.md)")->required();
  sub.add_option("--testbed", a.testbed, "testbed to start from (models/*.yaml)")->required();
  sub.add_option("-o,--output", a.output, "calibrated testbed YAML to write");
  sub.add_option("--json", a.json, "report as JSON (default: beside --output, .report.json)");
  sub.add_option("--truth", a.truth, "testbed with the true values, shown beside the estimates");
  sub.add_option("--group", a.group, "parameter grouping")
      ->check(CLI::IsMember({"thesis", "per-link"}));
  sub.add_option("--robust", a.robust, "robust loss huber:SCALE or cauchy:SCALE (noise sigmas)");
  sub.add_option("--arm", a.arm, "arm to calibrate (default: the only arm)");
  sub.add_option("--sigma-pos", a.sigma_position, "motion-capture position noise, 1 sigma [m]")
      ->check(positiveNumber());
  sub.add_option("--sigma-angle-deg", a.sigma_angle_deg,
                 "motion-capture angle noise, 1 sigma [deg]")
      ->check(positiveNumber());
}

calib::SolveSettings settingsOf(const CalibrateArgs& a) {
  calib::SolveSettings s;
  s.robust = calib::parseRobust(a.robust);
  s.sigma_position = a.sigma_position;
  s.sigma_angle = a.sigma_angle_deg * M_PI / 180.0;
  return s;
}

// Report on stdout; JSON and calibrated testbed written atomically, only after success (an
// unconverged solve exits 1 with only an explicitly requested --json report written).
int finish(const CalibrateArgs& a, const jobs::CalibrationResult& r, const Testbed& tb) {
  const calib::CalibrationReport& rep = r.report;
  std::fputs(calib::formatReport(rep).c_str(), stdout);
  // An unconverged estimate is not a result: nothing is written but an explicit --json report.
  if (!rep.converged) {
    if (!a.json.empty()) writeFileAtomic(a.json, calib::reportJson(rep));
    std::fprintf(stderr,
                 "fssim calibrate: error: the solver did not converge (%s after %d "
                 "iterations); no calibrated testbed written\n",
                 rep.termination.c_str(), rep.iterations);
    return kFailure;
  }
  std::string text;
  if (!a.output.empty())
    text = jobs::calibratedTestbedYaml(r, tb, a.testbed,
                                       fmt::format("`fssim calibrate {}`", rep.kind));
  std::string json = a.json;
  if (json.empty() && !a.output.empty())
    json = std::filesystem::path(a.output).replace_extension(".report.json").string();
  if (!json.empty()) {
    writeFileAtomic(json, calib::reportJson(rep));
    std::fprintf(stderr, "wrote %s\n", json.c_str());
  }
  if (!a.output.empty()) {
    writeFileAtomic(a.output, text);
    std::fprintf(stderr, "wrote %s\n", a.output.c_str());
  }
  return kOk;
}

// The job's testbed, truth and table from the arguments.
jobs::CalibrationJob jobOf(const CalibrateArgs& a, jobs::CalibrationKind kind) {
  jobs::CalibrationJob job;
  job.kind = kind;
  job.testbed = loadTestbed(a.testbed);
  if (!a.truth.empty()) job.truth = loadTestbed(a.truth);
  job.truth_file = a.truth;
  return job;
}

int runKinematic(const CalibrateArgs& a) {
  jobs::CalibrationJob job = jobOf(a, jobs::CalibrationKind::Kinematic);
  calib::KinematicOptions& opt = job.kinematic;
  opt.arm = a.arm;
  opt.ee = a.ee;
  opt.group = calib::parseGroup(a.group);
  opt.solve = settingsOf(a);
  opt.base.estimate = a.base_pose == "estimated";
  opt.base.sigma_position = a.sigma_base_position > 0 ? a.sigma_base_position : a.sigma_position;
  opt.base.sigma_angle =
      (a.sigma_base_angle_deg > 0 ? a.sigma_base_angle_deg : a.sigma_angle_deg) * M_PI / 180.0;
  job.table = readCsv(a.input);
  return finish(a, jobs::runCalibration(job), job.testbed);
}

int runDynamic(const CalibrateArgs& a) {
  jobs::CalibrationJob job = jobOf(a, jobs::CalibrationKind::Dynamic);
  calib::DynamicOptions& opt = job.dynamic;
  opt.arm = a.arm;
  opt.group = calib::parseGroup(a.group);
  opt.masses = a.masses;
  opt.solve = settingsOf(a);
  opt.relative_step = a.step;
  // The maneuver format, or consecutive captures (a scenario's captures.csv).
  job.table = readCsv(a.input);
  return finish(a, jobs::runCalibration(job), job.testbed);
}

struct DesignArgs {
  std::string testbed;
  std::string truth;  // testbed the scenario simulates (default: --testbed)
  std::string output;
  std::string json;
  std::string name;
  std::string arm;
  std::string ee;
  std::string group = "thesis";
  std::string criterion = "d";
  std::string base_pose = "estimated";
  int captures = 30;
  unsigned seed = 1;
  int candidates = 3000;
  double margin_deg = 2.0;
  double sigma_position = 0.5e-3;
  double sigma_angle_deg = 0.05;
  double speed_deg_s = 40.0;
};

// The testbed path as the scenario should name it: as given when the scenario loader finds it
// in a data folder (models/...), otherwise absolute.
std::string scenarioTestbedPath(const std::string& p) {
  const std::filesystem::path path(p);
  if (path.is_relative())
    for (const auto& d : dataDirs())
      if (std::filesystem::is_regular_file(d / path)) return p;
  return std::filesystem::absolute(path).lexically_normal().string();
}

int runDesign(const DesignArgs& a) {
  if (a.captures < 1)
    flagError("--captures", fmt::format("need at least 1 capture, not {}", a.captures));
  if (!a.output.empty() && std::filesystem::path(a.output).extension() != ".yaml")
    flagError("-o", fmt::format("'{}': the scenario must be a .yaml file", a.output));
  const Testbed tb = loadTestbed(a.testbed);
  const std::string truth = a.truth.empty() ? a.testbed : a.truth;
  if (!a.truth.empty()) loadTestbed(a.truth);  // the scenario's testbed must load too
  calib::DesignOptions opt;
  opt.kin.arm = a.arm;
  opt.kin.ee = a.ee;
  opt.kin.group = calib::parseGroup(a.group);
  opt.kin.solve.sigma_position = a.sigma_position;
  opt.kin.solve.sigma_angle = a.sigma_angle_deg * M_PI / 180.0;
  opt.kin.base.estimate = a.base_pose == "estimated";
  opt.kin.base.sigma_position = a.sigma_position;
  opt.kin.base.sigma_angle = opt.kin.solve.sigma_angle;
  opt.captures = a.captures;
  opt.seed = a.seed;
  opt.candidates = a.candidates;
  opt.margin = a.margin_deg * M_PI / 180.0;
  opt.criterion = calib::parseCriterion(a.criterion, "--criterion");
  const calib::DesignResult d = calib::designKinematic(tb, opt);
  std::fputs(calib::formatDesign(d).c_str(), stdout);

  std::string yaml;
  if (!a.output.empty()) {
    calib::DesignScenarioOptions so;
    so.name = a.name.empty() ? std::filesystem::path(a.output).stem().string() : a.name;
    so.testbed = scenarioTestbedPath(truth);
    so.design_testbed = a.testbed;
    so.criterion =
        opt.criterion == calib::DesignCriterion::D ? "D-optimal" : "A-optimal on the offsets";
    so.command = fmt::format("fssim calibrate design --testbed {}{} --captures {} --seed {}{}",
                             a.testbed, a.truth.empty() ? "" : " --truth " + a.truth, a.captures,
                             a.seed, a.criterion == "d" ? "" : " --criterion " + a.criterion);
    so.speed_deg_s = a.speed_deg_s;
    so.position_sigma = a.sigma_position;
    so.angle_sigma_deg = a.sigma_angle_deg;
    double duration = 0.0;
    yaml = calib::designScenarioYaml(tb, d, so, &duration);
    std::printf("  scenario: %zu captures, %.0f s simulated\n", d.poses.size(), duration);
  }
  if (!a.json.empty()) {
    writeFileAtomic(a.json, calib::designJson(d, opt));
    std::fprintf(stderr, "wrote %s\n", a.json.c_str());
  }
  if (!a.output.empty()) {
    writeFileAtomic(a.output, yaml);
    std::fprintf(stderr, "wrote %s\n", a.output.c_str());
  }
  return kOk;
}

std::function<int()> setupCalibrate(CLI::App& app) {
  auto k = std::make_shared<CalibrateArgs>();
  auto d = std::make_shared<CalibrateArgs>();
  app.require_subcommand(1);
  CLI::App* kin = app.add_subcommand(
      "kinematic", "DH lengths, joint offsets and base-to-joint-1 from motion-capture captures");
  addCommon(*kin, *k, "captures");
  kin->add_option("--ee", k->ee, "end-effector link (default: the arm's only leaf)");
  kin->add_option("--base-pose", k->base_pose,
                  "estimated: each capture's base pose is estimated with the parameters, the "
                  "captured one as its measurement (default); measured: taken as exact")
      ->check(CLI::IsMember({"estimated", "measured"}));
  kin->add_option("--sigma-base-pos", k->sigma_base_position,
                  "base marker position noise, 1 sigma [m] (default: --sigma-pos)")
      ->check(positiveNumber());
  kin->add_option("--sigma-base-angle-deg", k->sigma_base_angle_deg,
                  "base marker angle noise, 1 sigma [deg] (default: --sigma-angle-deg)")
      ->check(positiveNumber());
  CLI::App* dyn = app.add_subcommand(
      "dynamic", "link Izz and CoM b (optionally masses) from single-joint maneuvers");
  addCommon(*dyn, *d, "maneuvers");
  dyn->add_flag("--masses", d->masses, "also estimate the link masses");
  dyn->add_option("--step", d->step, "central-difference step, relative to each parameter")
      ->check(positiveNumber());
  auto g = std::make_shared<DesignArgs>();
  CLI::App* des = app.add_subcommand(
      "design", "choose the poses of a kinematic campaign; write it as a runnable scenario");
  des->add_option("--testbed", g->testbed, "testbed to design for (models/*.yaml)")->required();
  des->add_option("-o,--output", g->output, "scenario YAML to write (scenarios/*.yaml)");
  des->add_option("--json", g->json, "design (poses, predicted sigmas) as JSON");
  des->add_option("--truth", g->truth, "testbed the scenario simulates (default: --testbed)");
  des->add_option("--name", g->name, "scenario name (default: the output's file stem)");
  des->add_option("--captures", g->captures, "number of capture poses");
  des->add_option("--seed", g->seed, "seed of the candidate poses");
  des->add_option("--candidates", g->candidates, "random candidate poses (corners added)");
  des->add_option("--criterion", g->criterion,
                  "d: D-optimal (log det of the information); a-offsets: smallest summed "
                  "joint-offset variances");
  des->add_option("--margin-deg", g->margin_deg, "kept from each end of the joints' reach [deg]")
      ->check(nonNegativeNumber());
  des->add_option("--speed-deg-s", g->speed_deg_s, "peak joint speed of the moves [deg/s]")
      ->check(positiveNumber());
  des->add_option("--arm", g->arm, "arm to calibrate (default: the only arm)");
  des->add_option("--ee", g->ee, "end-effector link (default: the arm's only leaf)");
  des->add_option("--group", g->group, "parameter grouping")
      ->check(CLI::IsMember({"thesis", "per-link"}));
  des->add_option("--base-pose", g->base_pose, "estimated (default) or measured, as calibrated")
      ->check(CLI::IsMember({"estimated", "measured"}));
  des->add_option("--sigma-pos", g->sigma_position, "motion-capture position noise, 1 sigma [m]")
      ->check(positiveNumber());
  des->add_option("--sigma-angle-deg", g->sigma_angle_deg,
                  "motion-capture angle noise, 1 sigma [deg]")
      ->check(positiveNumber());
  auto t = std::make_shared<TableArgs>();
  CLI::App* tab = addTableCommand(app, *t);
  return [k, d, g, t, kin, des, tab]() -> int {
    try {
      const auto check = [](const std::string& output, const std::string& json) {
        if (!output.empty()) checkOutputFile(output, "-o");
        if (!json.empty()) checkOutputFile(json, "--json");
      };
      check(k->output, k->json);
      check(d->output, d->json);
      check(g->output, g->json);
      if (des->parsed()) return runDesign(*g);
      if (tab->parsed()) return runTable(*t);
      return kin->parsed() ? runKinematic(*k) : runDynamic(*d);
    } catch (const calib::UndeterminedError& e) {
      std::fprintf(stderr, "fssim calibrate: error: %s\n", e.what());
      return kBadInput;
    }
  };
}

const Registrar reg({"calibrate", "kinematic and dynamic calibration from motion-capture campaigns",
                     60, setupCalibrate});

}  // namespace
}  // namespace fssim::cli
