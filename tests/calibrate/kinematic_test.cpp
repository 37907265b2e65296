// Kinematic calibration in closed loop: campaigns simulated on the thesis's calibrated testbed
// (MuJoCo + the VICON model), calibrated from the nominal testbed. Noise-free captures give
// back the truth; 30 lab-noise captures give it within the tolerances, with standard
// deviations that cover the actual errors, because each capture's base pose is estimated
// (the VICON base pose is as noisy as the end effector's); degenerate campaigns are refused
// by name.
#include "fssim/calibrate/kinematic.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "calibrate/campaign.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using test::kDeg;
using ::testing::HasSubstr;

constexpr double kExactTol = 1e-8;        // noise-free recovery [m, rad] (issue 8)
constexpr double kLengthTol = 1e-3;       // lab noise: lengths, base-to-joint-1 x, y [m]
constexpr double kAngleTol = 0.1 * kDeg;  // lab noise: offsets, base-to-joint-1 theta [rad]
constexpr double kCoverage = 3.0;         // |estimate - truth| < 3 reported sigmas
constexpr int kCampaign = 30;             // captures (issue 8: at least 30)
// 30 captures leave 90 - 8 = 82 degrees of freedom: sigma0 of a right noise model is 1 within
// 3 / sqrt(2 * 82) = 0.23 (3 standard deviations).
constexpr double kSigma0Band = 0.25;

Testbed load(const std::string& f) { return loadTestbed(test::modelPath(f)); }

calib::CaptureSet campaign(const Testbed& truth, int count, const test::CampaignNoise& noise,
                           unsigned seed, std::vector<calib::Pose2d>* true_base = nullptr) {
  calib::CaptureSet s;
  s.file = "simulated";
  s.ee_name = "D";
  s.captures = test::kinematicCampaign(truth, 3, count, noise, seed, true_base);
  return s;
}

calib::KinematicOptions measuredBase() {
  calib::KinematicOptions opt;
  opt.base.estimate = false;
  return opt;
}

void expectTruthRecovered(const calib::CalibrationReport& r, bool exact) {
  SCOPED_TRACE(calib::formatReport(r));
  for (const calib::Parameter& p : r.params) {
    SCOPED_TRACE(p.name);
    ASSERT_TRUE(std::isfinite(p.truth));
    const double err = std::abs(p.estimate - p.truth);
    if (exact) {
      EXPECT_LT(err, kExactTol);
      continue;
    }
    EXPECT_LT(err, p.unit == "m" ? kLengthTol : kAngleTol);
    EXPECT_LT(err, kCoverage * p.sigma) << "sigma " << p.sigma;
    EXPECT_TRUE(p.determined);
  }
}

TEST(KinematicCalibration, NoiseFreeCapturesRecoverTheTruth) {
  test::MujocoWarningGuard guard;
  const Testbed nominal = load("fss_marsman_nominal.yaml");
  const Testbed truth = load("fss_marsman_calibrated.yaml");
  const calib::CaptureSet caps = campaign(truth, kCampaign, {}, 11);
  for (bool estimate : {true, false})
    for (calib::Group g : {calib::Group::Thesis, calib::Group::PerLink}) {
      SCOPED_TRACE(estimate ? "estimated base poses" : "measured base poses");
      calib::KinematicOptions opt;
      opt.group = g;
      opt.base.estimate = estimate;
      const calib::KinematicResult r = calib::calibrateKinematic(nominal, caps, opt, &truth);
      EXPECT_TRUE(r.report.converged) << r.report.termination;
      expectTruthRecovered(r.report, true);
      EXPECT_LT(r.report.position.max_abs, kExactTol);
      EXPECT_LT(r.report.angle.max_abs, kExactTol);
      EXPECT_EQ(r.report.ident.rank, static_cast<int>(r.report.params.size()));
      // Exact base poses stay where they were measured.
      EXPECT_EQ(r.report.nuisance, estimate ? 3 * kCampaign : 0);
      if (estimate) {
        EXPECT_LT(r.report.base_position.max_abs, kExactTol);
        EXPECT_LT(r.report.base_angle.max_abs, kExactTol);
      }
    }
}

TEST(KinematicCalibration, ThirtyLabNoiseCapturesRecoverTheTruthWithinItsSigmas) {
  test::MujocoWarningGuard guard;
  const Testbed nominal = load("fss_marsman_nominal.yaml");
  const Testbed truth = load("fss_marsman_calibrated.yaml");
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    const calib::KinematicResult r = calib::calibrateKinematic(
        nominal, campaign(truth, kCampaign, test::labNoise(), seed), {}, &truth);
    expectTruthRecovered(r.report, false);
    // The noise is as the estimator models it: residual variance 1 noise sigma^2.
    EXPECT_NEAR(r.report.sigma0, 1.0, kSigma0Band);
    // Predicted from the measured base pose, the end effector is off by the VICON noise of
    // both markers (0.5 mm each, and 0.05 deg of base angle over the ~1.5 m arm: ~1.5 mm).
    EXPECT_LT(r.report.position.mean, 3e-3);
    EXPECT_LT(std::abs(r.report.angle.mean), 0.05 * kDeg);
  }
}

// Over many campaigns: the estimates scatter about the truth as their reported covariance
// says, and estimating the base poses beats taking the noisy measured ones as exact (it is the
// maximum-likelihood estimate; the other one weights the captures as if the base pose had no
// noise).
TEST(KinematicCalibration, EstimatingTheBasePosesIsEfficientAndItsSigmasAreHonest) {
  test::MujocoWarningGuard guard;
  const Testbed nominal = load("fss_marsman_nominal.yaml");
  const Testbed truth = load("fss_marsman_calibrated.yaml");
  constexpr int kRuns = 40;
  // Per mode (0: measured base poses, 1: estimated): squared errors in units of the estimated
  // mode's reported sigmas, mean sigma0, squared base angle errors.
  double z2[2] = {0, 0}, sigma0[2] = {0, 0}, base_err2[2] = {0, 0};
  int nz = 0, nbase = 0;
  for (int run = 0; run < kRuns; ++run) {
    std::vector<calib::Pose2d> true_base;
    const calib::CaptureSet caps =
        campaign(truth, kCampaign, test::labNoise(), 100 + static_cast<unsigned>(run), &true_base);
    const calib::KinematicResult meas =
        calib::calibrateKinematic(nominal, caps, measuredBase(), &truth);
    const calib::KinematicResult est = calib::calibrateKinematic(nominal, caps, {}, &truth);
    ASSERT_EQ(est.base.rows(), static_cast<Eigen::Index>(caps.captures.size()));
    sigma0[0] += meas.report.sigma0 / kRuns;
    sigma0[1] += est.report.sigma0 / kRuns;
    for (std::size_t j = 0; j < est.report.params.size(); ++j) {
      const calib::Parameter& pe = est.report.params[j];
      const calib::Parameter& pm = meas.report.params[j];
      z2[0] += std::pow((pm.estimate - pm.truth) / pe.sigma, 2);
      z2[1] += std::pow((pe.estimate - pe.truth) / pe.sigma, 2);
      ++nz;
    }
    for (std::size_t i = 0; i < caps.captures.size(); ++i) {
      const double truth_i = true_base[i][2];
      base_err2[0] += std::pow(std::remainder(caps.captures[i].base[2] - truth_i, 2 * M_PI), 2);
      base_err2[1] += std::pow(
          std::remainder(est.base(static_cast<Eigen::Index>(i), 2) - truth_i, 2 * M_PI), 2);
      ++nbase;
    }
  }
  // Honest sigmas: the mean squared normalized error is 1 (320 values from 40 independent
  // campaigns of 8 correlated parameters: 1 within about 3 sqrt(2 / 40) = 0.67 at worst), and
  // so is sigma0 (40 campaigns of 82 degrees of freedom: 1 within 3 * 0.078 / sqrt(40)).
  EXPECT_NEAR(z2[1] / nz, 1.0, 0.5);
  EXPECT_NEAR(sigma0[1], 1.0, 0.05);
  // The measured-base model leaves the base noise unmodelled: about twice the stated noise
  // (base angle noise over the ~1.5 m arm beside the end effector's own).
  EXPECT_GT(sigma0[0], 1.5);
  // Efficiency: its errors are larger than the maximum-likelihood estimate's (mean squared
  // error about 1.45 times, from 200 campaigns).
  EXPECT_GT(z2[0] / z2[1], 1.2) << "mean squared normalized errors " << z2[0] / nz << " and "
                                << z2[1] / nz;
  // The estimated base angles are closer to the truth than VICON's: the end-effector angle
  // observes the base angle too (about 1/sqrt(2) of the noise, and less with the positions).
  EXPECT_LT(std::sqrt(base_err2[1] / nbase), 0.75 * std::sqrt(base_err2[0] / nbase))
      << std::sqrt(base_err2[0] / nbase) / kDeg << " deg -> "
      << std::sqrt(base_err2[1] / nbase) / kDeg << " deg";
}

TEST(KinematicCalibration, RobustLossIgnoresAnOutlier) {
  test::MujocoWarningGuard guard;
  const Testbed nominal = load("fss_marsman_nominal.yaml");
  const Testbed truth = load("fss_marsman_calibrated.yaml");
  calib::CaptureSet s = campaign(truth, kCampaign, test::labNoise(), 5);
  s.captures[4].ee[0] += 0.05;  // a marker swap: 5 cm off
  calib::KinematicOptions opt;
  opt.solve.robust = calib::parseRobust("huber:2");
  const calib::KinematicResult r = calib::calibrateKinematic(nominal, s, opt, &truth);
  expectTruthRecovered(r.report, false);
}

// One capture 1 m off (a marker swap) among 30: without a robust loss the outlier inflates
// sigma0 and every standard deviation; the error names the outlier and the way out instead of
// calling the captures "too alike". With a robust loss the calibration converges, recovers the
// truth and flags exactly that capture in the per-capture residuals.
TEST(KinematicCalibration, OneMetreOutlierIsNamedAndFlagged) {
  test::MujocoWarningGuard guard;
  const Testbed nominal = load("fss_marsman_nominal.yaml");
  const Testbed truth = load("fss_marsman_calibrated.yaml");
  calib::CaptureSet s = campaign(truth, kCampaign, test::labNoise(), 5);
  for (std::size_t i = 0; i < s.captures.size(); ++i) s.captures[i].line = static_cast<int>(i) + 2;
  s.captures[7].ee[0] += 1.0;
  try {
    calib::calibrateKinematic(nominal, s, calib::KinematicOptions{}, &truth);
    FAIL() << "a 1-m outlier went unnoticed";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 9);
    EXPECT_THAT(e.what(), HasSubstr("1 of 30 captures are outliers (line 9; the worst misses by"));
    EXPECT_THAT(e.what(), HasSubstr("--robust huber:3"));
  }
  calib::KinematicOptions opt;
  opt.solve.robust = calib::parseRobust("huber:3");
  const calib::KinematicResult r = calib::calibrateKinematic(nominal, s, opt, &truth);
  EXPECT_TRUE(r.report.converged) << r.report.termination;
  expectTruthRecovered(r.report, false);
  ASSERT_EQ(r.report.per_observation.size(), 30u);
  for (std::size_t i = 0; i < 30; ++i) {
    EXPECT_EQ(r.report.per_observation[i].line, static_cast<int>(i) + 2);
    EXPECT_EQ(r.report.per_observation[i].outlier, i == 7) << i;
  }
  EXPECT_NEAR(r.report.per_observation[7].position, 1.0, 0.01);
  EXPECT_THAT(calib::reportJson(r.report), HasSubstr("\"per_capture\""));
}

TEST(KinematicCalibration, DegenerateCampaignsAreRefusedNamingTheParameters) {
  test::MujocoWarningGuard guard;
  const Testbed nominal = load("fss_marsman_nominal.yaml");
  const Testbed truth = load("fss_marsman_calibrated.yaml");
  // Joint B never moves: with per-link lengths, only the joint-1-to-joint-3 vector and link
  // C's direction are seen, so A's and B's lengths, B's and C's offsets and the base-to-joint-1
  // angle trade off against each other (5 parameters, 3 observables).
  calib::CaptureSet s = campaign(truth, kCampaign, {}, 3);
  {
    test::MujocoRig rig(truth);
    devices::Mocap mocap(*rig.m, {}, 1);
    for (calib::Capture& c : s.captures) {
      c.q[1] = 20 * kDeg;
      rig.setBase(c.base[0], c.base[1], c.base[2]);
      for (int i = 0; i < 4; ++i) rig.d->qpos[rig.qadr[static_cast<std::size_t>(i)]] = c.q[i];
      mj_forward(rig.m.get(), rig.d.get());
      const devices::MocapSample m = mocap.capture(rig.m.get(), rig.d.get());
      c.ee = calib::Pose2d(m.ee[0].x, m.ee[0].y, m.ee[0].theta);
    }
  }
  calib::KinematicOptions per_link;
  per_link.group = calib::Group::PerLink;
  try {
    calib::calibrateKinematic(nominal, s, per_link);
    FAIL() << "a campaign that never moves joint B was accepted";
  } catch (const calib::UndeterminedError& e) {
    EXPECT_THAT(e.params(), ::testing::UnorderedElementsAre("length[A]", "length[B]", "offset[B]",
                                                            "offset[C]", "base_to_joint1.theta"));
    EXPECT_THAT(e.what(), HasSubstr("joint B never moved"));
    EXPECT_THAT(e.what(), HasSubstr("rank 8 of 10"));
  }
  // Grouped like the thesis, the shared length ties them down: the same captures calibrate.
  EXPECT_NO_THROW(calib::calibrateKinematic(nominal, s, {}));

  // Too few captures: 2 captures, 6 residuals for 8 parameters.
  try {
    calib::calibrateKinematic(nominal, campaign(truth, 2, {}, 4), {});
    FAIL() << "2 captures were accepted";
  } catch (const calib::UndeterminedError& e) {
    EXPECT_FALSE(e.params().empty());
    EXPECT_THAT(e.what(), HasSubstr("2 captures give 6 residuals for 8 parameters"));
  }
}

TEST(KinematicCalibration, RefusesChainsTheModelDoesNotDescribe) {
  const Testbed branching = load("fss_marsman_branching.yaml");
  // Several arms, and a branch placed by an explicit 'attach'.
  EXPECT_THROW(calib::calibrationChain(branching, "", ""), InputError);
  bool refused_attach = false;
  for (const Arm& a : branching.arms)
    for (int i : a.links)
      if (branching.links[static_cast<std::size_t>(i)].isLeaf()) {
        try {
          calib::calibrationChain(branching, a.name,
                                  branching.links[static_cast<std::size_t>(i)].name);
        } catch (const InputError& e) {
          refused_attach = std::string(e.what()).find("attach") != std::string::npos;
        }
      }
  EXPECT_TRUE(refused_attach);
}

}  // namespace
}  // namespace fssim
