// `fssim calibrate`: end to end through the binary. A simulated campaign written in the
// documented CSV formats calibrates the nominal testbed; the written testbed runs (loads, and
// the dynamic calibration starts from it); JSON report; bad input exits 2 naming the line;
// nothing is written on failure.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "calibrate/campaign.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

const std::vector<int> kChain = {0, 1, 2, 3};

TEST(CalibrateCommand, KinematicThenDynamicOnASimulatedCampaign) {
  test::MujocoWarningGuard guard;
  const Testbed truth = loadTestbed(test::modelPath("fss_marsman_calibrated.yaml"));
  test::TempDir dir("calcli");
  test::writeText(dir / "caps.csv",
                  calib::capturesCsv(truth, kChain,
                                     test::kinematicCampaign(truth, 3, 30, test::labNoise(), 41)));
  test::writeText(
      dir / "man.csv",
      calib::maneuversCsv(truth, kChain, test::dynamicCampaign(truth, 12, test::labNoise(), 42)));
  const std::string kin_yaml = (dir / "kin.yaml").string();
  test::CliResult r = test::runFssim("calibrate kinematic '" + (dir / "caps.csv").string() +
                                     "' --testbed models/fss_marsman_nominal.yaml -o '" + kin_yaml +
                                     "' --truth models/fss_marsman_calibrated.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("length[A,B,C]"));
  EXPECT_THAT(r.output, HasSubstr("0.382532"));  // the thesis column
  const Testbed kin = loadTestbed(kin_yaml);
  EXPECT_NEAR(kin.links[0].length, truth.links[0].length, 1e-3);
  const nlohmann::json j = nlohmann::json::parse(test::readText(dir / "kin.report.json"));
  EXPECT_EQ(j["kind"], "kinematic");
  EXPECT_EQ(j["parameters"].size(), 8u);  // 2 lengths, 3 offsets, x, y, theta
  // Each capture's base pose estimated: the noise model fits (sigma0 near 1; 82 degrees of
  // freedom: within 3 / sqrt(164)).
  EXPECT_EQ(j["base_pose"], "estimated");
  EXPECT_EQ(j["nuisance_parameters"], 90);
  EXPECT_NEAR(j["solver"]["sigma0"].get<double>(), 1.0, 0.25);
  EXPECT_LT(j["base_correction_position_m"]["max"].get<double>(), 5 * 0.5e-3);
  EXPECT_THAT(r.output, HasSubstr("base poses estimated (90 nuisance parameters)"));

  // The measured base poses taken as exact: the same columns, no nuisance, and the
  // unmodelled base noise shows in sigma0.
  r = test::runFssim("calibrate kinematic '" + (dir / "caps.csv").string() +
                     "' --testbed models/fss_marsman_nominal.yaml --base-pose measured --json '" +
                     (dir / "kin_measured.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json jm = nlohmann::json::parse(test::readText(dir / "kin_measured.json"));
  EXPECT_EQ(jm["base_pose"], "measured");
  EXPECT_EQ(jm["nuisance_parameters"], 0);
  EXPECT_FALSE(jm.contains("base_correction_position_m"));
  EXPECT_GT(jm["solver"]["sigma0"].get<double>(), 1.5);
  EXPECT_EQ(jm["residuals"], j["residuals"]);

  r = test::runFssim("calibrate dynamic '" + (dir / "man.csv").string() + "' --testbed '" +
                     kin_yaml + "' --json '" + (dir / "dyn.json").string() +
                     "' --truth models/fss_marsman_calibrated.yaml -o '" +
                     (dir / "dyn.yaml").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Izz[A,B,C,D]"));
  // 12 maneuvers determine Izz to about 10%: the written value is the reported estimate, within
  // 4 of its sigmas of the truth.
  const Testbed dyn = loadTestbed((dir / "dyn.yaml").string());
  const nlohmann::json jd = nlohmann::json::parse(test::readText(dir / "dyn.json"));
  const nlohmann::json& izz = jd["parameters"][0];
  ASSERT_EQ(izz["name"], "Izz[A,B,C,D]");
  ASSERT_TRUE(izz["determined"].get<bool>());
  EXPECT_EQ(dyn.links[0].inertia(2, 2), izz["estimate"].get<double>());
  EXPECT_LT(std::abs(izz["estimate"].get<double>() - 0.034634), 4 * izz["sigma"].get<double>());
  EXPECT_EQ(dyn.links[0].length, kin.links[0].length);  // the kinematics are kept
}

TEST(CalibrateCommand, BadInputExitsTwoAndWritesNothing) {
  test::TempDir dir("calbad");
  test::writeText(dir / "caps.csv",
                  "base_x,base_y,base_theta_deg,ee_x,ee_y,ee_theta_deg,q_A_deg,q_B_deg,q_C_deg,"
                  "q_D_deg\n0,0,0,1,0,0,0,0,0,0\n0,0,0,1,0,0,0,0,x,0\n");
  const std::string out = (dir / "out.yaml").string();
  test::CliResult r =
      test::runFssim("calibrate kinematic '" + (dir / "caps.csv").string() +
                     "' --testbed models/fss_marsman_nominal.yaml -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("caps.csv:3: key 'q_C_deg': 'x' is not a number"));
  EXPECT_FALSE(std::filesystem::exists(out));

  // Too few captures: refused naming the parameters.
  test::writeText(dir / "few.csv",
                  "base_x,base_y,base_theta_deg,ee_x,ee_y,ee_theta_deg,q_A_deg,q_B_deg,q_C_deg,"
                  "q_D_deg\n0,0,0,1,0,0,0,0,0,0\n");
  r = test::runFssim("calibrate kinematic '" + (dir / "few.csv").string() +
                     "' --testbed models/fss_marsman_nominal.yaml -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cannot determine"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

// One capture 1 m off among 30: without a robust loss the error names the outlier (not "too
// alike"); with --robust huber:3 the calibration converges (it used to stop "NOT converged" and
// write the testbed anyway) and the report flags that capture; no Ceres log line on stderr.
TEST(CalibrateCommand, OutlierNamedAndRobustLossConverges) {
  test::MujocoWarningGuard guard;
  const Testbed truth = loadTestbed(test::modelPath("fss_marsman_calibrated.yaml"));
  test::TempDir dir("calout");
  std::vector<calib::Capture> caps = test::kinematicCampaign(truth, 3, 30, test::labNoise(), 41);
  caps[7].ee[0] += 1.0;
  test::writeText(dir / "caps.csv", calib::capturesCsv(truth, kChain, caps));
  const std::string out = (dir / "out.yaml").string();
  const std::string base = "calibrate kinematic '" + (dir / "caps.csv").string() +
                           "' --testbed models/fss_marsman_nominal.yaml -o '" + out + "'";
  test::CliResult r = test::runFssim(base);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("caps.csv:9: 1 of 30 captures are outliers (line 9;"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("too alike")));
  EXPECT_FALSE(std::filesystem::exists(out));

  r = test::runFssim(base + " --robust huber:3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("NOT converged")));
  const nlohmann::json j = nlohmann::json::parse(test::readText(dir / "out.report.json"));
  ASSERT_EQ(j["per_capture"].size(), 30u);
  for (std::size_t i = 0; i < 30; ++i) EXPECT_EQ(j["per_capture"][i]["outlier"], i == 7) << i;
  EXPECT_EQ(r.output.find("W1"), std::string::npos) << "Ceres log lines: " << r.output;
}

// `fssim calibrate design`: the shipped designed campaign is what the command writes (same
// input and seed, byte-identical), it loads as a scenario with a capture per pose, and the
// JSON carries the predicted sigmas.
TEST(CalibrateCommand, DesignWritesTheShippedScenario) {
  test::TempDir dir("caldesign");
  const std::string yaml = (dir / "calibration_campaign_designed.yaml").string();
  const std::string json = (dir / "design.json").string();
  const test::CliResult r = test::runFssim(
      "calibrate design --testbed models/fss_marsman_nominal.yaml --truth "
      "models/fss_marsman_calibrated.yaml --captures 30 --seed 1 --criterion a-offsets -o '" +
      yaml + "' --json '" + json + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("predicted sigma"));
  EXPECT_THAT(r.output, HasSubstr("offset[B]"));
  EXPECT_EQ(test::readText(yaml),
            test::readText(test::sourceDir() / "scenarios" / "calibration_campaign_designed.yaml"))
      << "regenerate scenarios/calibration_campaign_designed.yaml with the command in its header";
  const Scenario s = loadScenario(yaml);
  EXPECT_EQ(s.captures.size(), 30u);
  EXPECT_EQ(s.testbed.name, "fss_marsman_calibrated");
  const nlohmann::json j = nlohmann::json::parse(test::readText(json));
  EXPECT_EQ(j["kind"], "kinematic_design");
  EXPECT_EQ(j["poses_deg"].size(), 30u);
  ASSERT_EQ(j["parameters"].size(), 8u);
  for (const auto& p : j["parameters"])
    EXPECT_LT(p["predicted_sigma"].get<double>(), p["random_sigma"].get<double>()) << p["name"];
}

TEST(CalibrateCommand, DesignRefusesBadInputAndWritesNothing) {
  test::TempDir dir("caldesignbad");
  const std::string out = (dir / "x.yaml").string();
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"--testbed models/fss_marsman_nominal.yaml --captures 2", "key '--captures'"},
      {"--testbed models/fss_marsman_nominal.yaml --captures 0", "--captures: need at least 1"},
      {"--testbed models/fss_marsman_nominal.yaml --criterion e", "key '--criterion'"},
      {"--testbed models/no_such_testbed.yaml", "no_such_testbed.yaml"},
      {"--testbed models/fss_marsman_nominal.yaml --margin-deg 90", "margin"},
  };
  for (const Case& c : cases) {
    const test::CliResult r = test::runFssim("calibrate design " + c.args + " -o '" + out + "'");
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message)) << c.args;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
  }
  // Not a scenario file name.
  const test::CliResult r =
      test::runFssim("calibrate design --testbed models/fss_marsman_nominal.yaml -o '" +
                     (dir / "x.txt").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: -o: '"));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.txt"));
}

}  // namespace
}  // namespace fssim
