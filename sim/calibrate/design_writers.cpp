// The design's writers: the campaign scenario (YAML), the JSON report and the text summary.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "fssim/calibrate/design.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim::calib {

namespace {

constexpr double kDeg = M_PI / 180.0;

std::string fmtDeg1(long tenths) {
  return fmt::format("{}{}.{}", tenths < 0 ? "-" : "", std::labs(tenths) / 10,
                     std::labs(tenths) % 10);
}

}  // namespace

std::string designScenarioYaml(const Testbed& tb, const DesignResult& d,
                               const DesignScenarioOptions& opt, double* duration) {
  const std::vector<Eigen::VectorXd> order = visitingOrder(d.poses);
  const int n = d.chain.size();
  std::vector<long> at(static_cast<std::size_t>(n), 0);  // planned joint angles [0.1 deg]
  std::string cmds;
  double t = 0.0;  // end of the last move [s]
  for (std::size_t i = 0; i < order.size(); ++i) {
    std::vector<int> moving;
    std::vector<long> to(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      to[static_cast<std::size_t>(k)] = std::lround(order[i][k] / kDeg * 10.0);
      if (to[static_cast<std::size_t>(k)] != at[static_cast<std::size_t>(k)]) moving.push_back(k);
    }
    for (std::size_t m = 0; m < moving.size(); ++m) {
      const int k = moving[m];
      const std::string& name =
          tb.links[static_cast<std::size_t>(d.chain.links[static_cast<std::size_t>(k)])].name;
      const long dist =
          std::labs(to[static_cast<std::size_t>(k)] - at[static_cast<std::size_t>(k)]);
      std::string when;
      if (i == 0 && m == 0) {
        when = "start: 1.0";
        t = 1.0;
      } else {
        const double delay = m == 0 ? 3.0 : 0.3;
        when = fmt::format("delay: {:.1f}", delay);
        t += delay;
      }
      // Cosine profile at peak speed v: T = 2 distance / v.
      t += 2.0 * (static_cast<double>(dist) / 10.0) / opt.speed_deg_s;
      cmds += fmt::format(
          "  - {{type: move, link: {}, {}, to_deg: {}, speed_deg_s: {}, profile: cosine{}}}\n",
          name, when, fmtDeg1(to[static_cast<std::size_t>(k)]), opt.speed_deg_s,
          m + 1 == moving.size() ? ", capture: true" : "");
      at[static_cast<std::size_t>(k)] = to[static_cast<std::size_t>(k)];
    }
  }
  // Room for the last capture at rest (timeout 2.5 s).
  const double dur = std::ceil(t + 3.0);
  if (duration) *duration = dur;

  std::string y;
  y += fmt::format(
      "# Designed kinematic calibration campaign (docs/CALIBRATION.md, \"Experiment design\"):\n"
      "# {} poses chosen for information on the calibration parameters ({}, base poses\n"
      "# marginalized) of {},\n"
      "# within the joints' reach less the margin; each visited by moving the joints in turn,\n"
      "# then a capture at rest (VICON noise as below, plus the telemetry's joint readings).\n"
      "# Poses ordered to shorten the travel.\n",
      order.size(), opt.criterion, opt.design_testbed);
  if (!opt.command.empty()) y += fmt::format("# Written by\n#   {}\n", opt.command);
  y += fmt::format(
      "# Calibrate with\n#   fssim calibrate kinematic out/{}/captures.csv --testbed {}\n",
      opt.name, opt.design_testbed);
  y += fmt::format("name: {}\n", opt.name);
  y += fmt::format("description: {} designed poses of the arm captured at rest with VICON noise\n",
                   order.size());
  y += fmt::format("testbed: {}\n", opt.testbed);
  y += "bearing: ideal\nintegrator: RK4\ntimestep: 0.001\n";
  y += fmt::format("duration: {}\n", dur);
  y += fmt::format("seed: {}\n\n", opt.scenario_seed);
  y += "devices:\n";
  y += fmt::format("  mocap: {{position_sigma: {}, angle_sigma_deg: {}}}\n\n", opt.position_sigma,
                   opt.angle_sigma_deg);
  y += "commands:\n" + cmds + "\n";
  y += "captures:\n  rest: {qvel_tol: 0.001, hold: 0.2, timeout: 2.5}\n\n";
  y += "outputs:\n  telemetry: false\n  state_every: 100      # 10 Hz rows\n";
  return y;
}

std::string designJson(const DesignResult& d, const DesignOptions& opt) {
  nlohmann::json j;
  j["kind"] = "kinematic_design";
  j["criterion"] = opt.criterion == DesignCriterion::D ? "d" : "a-offsets";
  j["captures"] = d.poses.size();
  j["seed"] = opt.seed;
  j["candidates"] = d.candidate_count;
  j["exchanges"] = d.exchanges;
  j["margin_deg"] = opt.margin / kDeg;
  j["base_pose"] = opt.kin.base.estimate ? "estimated" : "measured";
  j["log_det_scaled_information"] = d.log_det;
  nlohmann::json ps = nlohmann::json::array();
  for (std::size_t i = 0; i < d.params.size(); ++i) {
    const Parameter& q = d.params[i];
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    ps.push_back({{"name", q.name},
                  {"unit", q.unit},
                  {"initial", q.initial * q.display},
                  {"predicted_sigma", d.sigma[k] * q.display},
                  {"random_sigma", d.random_sigma[k] * q.display}});
  }
  j["parameters"] = ps;
  nlohmann::json poses = nlohmann::json::array();
  for (const Eigen::VectorXd& q : visitingOrder(d.poses)) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < q.size(); ++k)
      row.push_back(static_cast<double>(std::lround(q[k] / kDeg * 10.0)) / 10.0);
    poses.push_back(row);
  }
  j["poses_deg"] = poses;
  j["provenance"] = provenanceJson();
  return j.dump(2) + "\n";
}

std::string formatDesign(const DesignResult& d) {
  std::string s =
      fmt::format("kinematic calibration design: {} poses from {} candidates ({} exchanges)\n",
                  d.poses.size(), d.candidate_count, d.exchanges);
  s += fmt::format("  reach used (deg):");
  for (Eigen::Index k = 0; k < d.lower.size(); ++k)
    s += fmt::format(" [{:.1f}, {:.1f}]", d.lower[k] / kDeg, d.upper[k] / kDeg);
  s += "\n";
  s += fmt::format("  {:<24} {:>6} {:>14} {:>16} {:>16}\n", "parameter", "unit", "initial",
                   "predicted sigma", "random sigma");
  for (std::size_t i = 0; i < d.params.size(); ++i) {
    const Parameter& q = d.params[i];
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    s += fmt::format("  {:<24} {:>6} {:>14.6f} {:>16.6f} {:>16.6f}\n", q.name, q.unit,
                     q.initial * q.display, d.sigma[k] * q.display, d.random_sigma[k] * q.display);
  }
  s += fmt::format(
      "  (sigma0 = 1; random: mean over {} campaigns of as many uniform poses in the same "
      "reach)\n",
      kRandomDraws);
  return s;
}

}  // namespace fssim::calib
