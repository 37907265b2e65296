// Experiment design of the kinematic calibration: the designed poses stay in the reach and are
// reproducible; their predicted sigmas beat random poses of the same count; the prediction is
// the estimator's own covariance; and in closed loop (simulated noisy captures of the designed
// poses -> the estimator) every joint offset lands within the 0.1 deg target and within a few
// predicted sigmas; the scenario written for the design loads and visits the poses.
#include "fssim/calibrate/design.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/LU>
#include <set>

#include "calibrate/campaign.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/scenario/scenario_section.hpp"
#include "support/paths.hpp"

namespace fssim::calib {
namespace {

using test::kDeg;

constexpr int kCaptures = 30;
constexpr double kOffsetTarget = 0.1 * kDeg;  // the lab's offset accuracy target
// Errors within this many predicted sigmas: 4 seeds x 8 parameters = 32 draws, so a bound
// whose two-sided tail is ~5e-4 per draw (~1.5% over all).
constexpr double kSigmaBound = 3.5;
// The estimator's covariance is taken at its estimate, the design's at the nominal values:
// the sigmas agree to the change of the Jacobian between the two (and sigma0).
constexpr double kSigmaAgreement = 0.15;

const Testbed& nominal() {
  static const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  return tb;
}

DesignOptions options(DesignCriterion c, unsigned seed = 1) {
  DesignOptions o;
  o.captures = kCaptures;
  o.seed = seed;
  o.criterion = c;
  return o;
}

std::vector<int> offsetIndices(const DesignResult& d) {
  std::vector<int> out;
  for (int idx : d.chain.offset_param)
    if (idx >= 0) out.push_back(idx);
  return out;
}

TEST(KinematicDesign, PosesStayInTheReachAndAreReproducible) {
  const DesignOptions o = options(DesignCriterion::D);
  const DesignResult a = designKinematic(nominal(), o);
  const DesignResult b = designKinematic(nominal(), o);
  ASSERT_EQ(a.poses.size(), static_cast<std::size_t>(kCaptures));
  std::set<std::vector<long>> distinct;
  for (std::size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_EQ(a.poses[i], b.poses[i]) << "pose " << i;
    std::vector<long> tenths;
    for (Eigen::Index k = 0; k < a.poses[i].size(); ++k) {
      const double q = a.poses[i][k];
      // Within the firmware's 85 deg less the 2 deg margin, on the 0.1 deg grid.
      EXPECT_LE(std::abs(q), 83.0 * kDeg + 1e-12) << "pose " << i << " joint " << k;
      tenths.push_back(std::lround(q / kDeg * 10.0));
      EXPECT_NEAR(q / kDeg * 10.0, static_cast<double>(tenths.back()), 1e-9);
    }
    distinct.insert(tenths);
  }
  EXPECT_EQ(distinct.size(), a.poses.size()) << "a pose chosen twice";
  // Another seed draws other candidates.
  const DesignResult c = designKinematic(nominal(), options(DesignCriterion::D, 2));
  EXPECT_NE(c.poses, a.poses);
}

TEST(KinematicDesign, PredictedSigmasBeatRandomPosesOfTheSameCount) {
  for (DesignCriterion crit : {DesignCriterion::D, DesignCriterion::AOffsets}) {
    const DesignOptions o = options(crit);
    const DesignResult d = designKinematic(nominal(), o);
    Eigen::VectorXd x;
    std::vector<Parameter> params;
    kinematicChain(nominal(), o.kin, x, params);
    const std::vector<int> offs = offsetIndices(d);
    ASSERT_EQ(offs.size(), 3u);
    for (unsigned seed : {11u, 12u, 13u, 14u, 15u}) {
      const Eigen::MatrixXd C = predictedCovariance(
          d.chain, x, randomPoses(d, kCaptures, seed, o.resolution), o.kin.solve, o.kin.base);
      ASSERT_GT(C.size(), 0);
      for (int j : offs)
        EXPECT_LT(d.sigma[j], std::sqrt(C(j, j)))
            << params[static_cast<std::size_t>(j)].name << " random seed " << seed;
      // The whole parameter set better determined: smaller generalized variance.
      EXPECT_LT(d.covariance.determinant(), C.determinant()) << "random seed " << seed;
    }
    // The A-optimal design meets the offset target at 3 sigma.
    if (crit == DesignCriterion::AOffsets) {
      for (int j : offs) EXPECT_LT(3.0 * d.sigma[j], kOffsetTarget);
    }
  }
}

TEST(KinematicDesign, PredictionIsTheEstimatorsCovariance) {
  const Testbed truth = loadTestbed(test::modelPath("fss_marsman_calibrated.yaml"));
  const DesignOptions o = options(DesignCriterion::AOffsets);
  const DesignResult d = designKinematic(nominal(), o);
  CaptureSet cs;
  cs.file = "designed";
  cs.captures = test::kinematicCampaignAt(truth, 3, d.chain.links, d.poses, test::labNoise(), 5);
  const KinematicResult r = calibrateKinematic(nominal(), cs, o.kin, &truth);
  for (std::size_t j = 0; j < d.params.size(); ++j) {
    const double reported = r.report.params[j].sigma / r.report.sigma0;
    EXPECT_NEAR(d.sigma[static_cast<Eigen::Index>(j)] / reported, 1.0, kSigmaAgreement)
        << d.params[j].name;
  }
}

TEST(KinematicDesign, ClosedLoopOffsetsWithinTargetAndPredictedSigmas) {
  const Testbed truth = loadTestbed(test::modelPath("fss_marsman_calibrated.yaml"));
  const DesignOptions o = options(DesignCriterion::AOffsets);
  const DesignResult d = designKinematic(nominal(), o);
  const std::vector<int> offs = offsetIndices(d);
  for (unsigned seed : {21u, 22u, 23u, 24u}) {
    CaptureSet cs;
    cs.file = "designed";
    cs.captures =
        test::kinematicCampaignAt(truth, 3, d.chain.links, d.poses, test::labNoise(), seed);
    const KinematicResult r = calibrateKinematic(nominal(), cs, o.kin, &truth);
    ASSERT_TRUE(r.report.converged) << "seed " << seed;
    for (std::size_t j = 0; j < r.report.params.size(); ++j) {
      const Parameter& q = r.report.params[j];
      ASSERT_TRUE(std::isfinite(q.truth)) << q.name;
      const double err = q.estimate - q.truth;
      EXPECT_LT(std::abs(err), kSigmaBound * d.sigma[static_cast<Eigen::Index>(j)])
          << q.name << " seed " << seed;
    }
    for (int j : offs) {
      const Parameter& q = r.report.params[static_cast<std::size_t>(j)];
      EXPECT_LT(std::abs(q.estimate - q.truth), kOffsetTarget) << q.name << " seed " << seed;
    }
  }
}

TEST(KinematicDesign, ScenarioLoadsAndCapturesEveryPose) {
  const DesignOptions o = options(DesignCriterion::D);
  const DesignResult d = designKinematic(nominal(), o);
  DesignScenarioOptions so;
  so.name = "designed_test";
  so.testbed = "models/fss_marsman_calibrated.yaml";
  so.design_testbed = "models/fss_marsman_nominal.yaml";
  double duration = 0.0;
  const std::string text = designScenarioYaml(nominal(), d, so, &duration);
  const Scenario s =
      parseScenario(YAML::Load(text), test::sourceDir() / "scenarios" / "designed_test.yaml", {});
  EXPECT_EQ(s.name, "designed_test");
  EXPECT_DOUBLE_EQ(s.duration, duration);
  ASSERT_EQ(s.captures.size(), d.poses.size());
  // Each capture follows the moves to one designed pose: the planned joint angles at the
  // capture times are the poses in visiting order.
  const std::vector<Eigen::VectorXd> order = visitingOrder(d.poses);
  std::set<std::vector<long>> designed, visited;
  for (const Eigen::VectorXd& q : d.poses) {
    std::vector<long> t;
    for (Eigen::Index k = 0; k < q.size(); ++k) t.push_back(std::lround(q[k] / kDeg * 10.0));
    designed.insert(t);
  }
  std::vector<double> at(static_cast<std::size_t>(nominal().numJoints()), 0.0);
  std::size_t capture = 0;
  for (const ScenarioCommand& c : s.commands) {
    ASSERT_EQ(c.links.size(), 1u);
    at[static_cast<std::size_t>(c.links[0])] = c.q_to;
    if (!c.capture) continue;
    std::vector<long> t;
    for (double q : at) t.push_back(std::lround(q / kDeg * 10.0));
    for (Eigen::Index k = 0; k < order[capture].size(); ++k)
      EXPECT_NEAR(at[static_cast<std::size_t>(d.chain.links[static_cast<std::size_t>(k)])],
                  order[capture][k], 1e-9)
          << "capture " << capture;
    visited.insert(t);
    ++capture;
  }
  EXPECT_EQ(capture, d.poses.size());
  EXPECT_EQ(visited, designed);
  // The visiting order shortens the travel against the design's own order.
  auto travel = [](const std::vector<Eigen::VectorXd>& ps) {
    double sum = 0.0;
    Eigen::VectorXd at0 = Eigen::VectorXd::Zero(ps[0].size());
    for (const Eigen::VectorXd& q : ps) {
      sum += (q - at0).lpNorm<1>();
      at0 = q;
    }
    return sum;
  };
  EXPECT_LT(travel(order), travel(d.poses));
}

TEST(KinematicDesign, RefusesTooFewCapturesNamingTheKey) {
  DesignOptions o = options(DesignCriterion::D);
  o.captures = 2;  // 6 residuals for 8 parameters
  try {
    designKinematic(nominal(), o);
    FAIL() << "2 captures accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "--captures");
  }
  EXPECT_THROW(parseCriterion("e", "--criterion"), InputError);
}

}  // namespace
}  // namespace fssim::calib
