// Kinematic calibration in closed loop: campaigns simulated on the thesis's calibrated testbed
// (MuJoCo + the VICON model), calibrated from the nominal testbed. Noise-free captures give
// back the truth; lab-noise captures give it within the tolerances, with standard
// deviations that cover the actual errors; degenerate campaigns are refused by name.
#include "fssim/calibrate/kinematic.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "calibrate/campaign.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;
using test::kDeg;

constexpr double kExactTol = 1e-8;         // noise-free recovery [m, rad] (issue 8)
constexpr double kLengthTol = 1e-3;        // lab noise: lengths, base-to-joint-1 x, y [m]
constexpr double kAngleTol = 0.1 * kDeg;   // lab noise: offsets, base-to-joint-1 theta [rad]
constexpr double kCoverage = 4.0;          // |estimate - truth| < 4 reported sigmas
constexpr int kCampaign = 30;              // captures (issue 8: at least 30)
// With 0.5 mm / 0.05 deg VICON noise, 30 captures give offset sigmas near 0.09 deg (the base
// angle noise acts over the arm's 1.5 m): the 0.1 deg tolerance needs about 4x the captures.
constexpr int kLabCampaign = 120;

Testbed load(const std::string& f) { return loadTestbed(test::modelPath(f)); }

calib::CaptureSet campaign(const Testbed& truth, int count, const test::CampaignNoise& noise,
                           unsigned seed) {
  calib::CaptureSet s;
  s.file = "simulated";
  s.ee_name = "D";
  s.captures = test::kinematicCampaign(truth, 3, count, noise, seed);
  return s;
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
  for (calib::Group g : {calib::Group::Thesis, calib::Group::PerLink}) {
    calib::KinematicOptions opt;
    opt.group = g;
    const calib::KinematicResult r =
        calib::calibrateKinematic(nominal, campaign(truth, kCampaign, {}, 11), opt, &truth);
    EXPECT_TRUE(r.report.converged) << r.report.termination;
    expectTruthRecovered(r.report, true);
    EXPECT_LT(r.report.position.max_abs, kExactTol);
    EXPECT_LT(r.report.angle.max_abs, kExactTol);
    EXPECT_EQ(r.report.ident.rank, static_cast<int>(r.report.params.size()));
  }
}

TEST(KinematicCalibration, LabNoiseCampaignRecoversTheTruthWithinItsSigmas) {
  test::MujocoWarningGuard guard;
  const Testbed nominal = load("fss_marsman_nominal.yaml");
  const Testbed truth = load("fss_marsman_calibrated.yaml");
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    const calib::KinematicResult r = calib::calibrateKinematic(
        nominal, campaign(truth, kLabCampaign, test::labNoise(), seed), {}, &truth);
    expectTruthRecovered(r.report, false);
    // Residuals as the noise makes them: VICON position noise plus the base angle noise
    // carried over the arm; the residual variance near 1 noise sigma^2.
    EXPECT_GT(r.report.sigma0, 0.5);
    EXPECT_LT(r.report.sigma0, 5.0);
    EXPECT_LT(r.report.position.mean, 5e-3);
    EXPECT_LT(std::abs(r.report.angle.mean), 0.05 * kDeg);
  }
}

TEST(KinematicCalibration, RobustLossIgnoresAnOutlier) {
  test::MujocoWarningGuard guard;
  const Testbed nominal = load("fss_marsman_nominal.yaml");
  const Testbed truth = load("fss_marsman_calibrated.yaml");
  calib::CaptureSet s = campaign(truth, kLabCampaign, test::labNoise(), 5);
  s.captures[4].ee[0] += 0.05;  // a marker swap: 5 cm off
  calib::KinematicOptions opt;
  opt.solve.robust = calib::parseRobust("huber:2");
  const calib::KinematicResult r = calib::calibrateKinematic(nominal, s, opt, &truth);
  expectTruthRecovered(r.report, false);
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
    devices::Mocap mocap(truth, rig.m.get(), {}, 1);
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
    EXPECT_THAT(e.params(),
                ::testing::UnorderedElementsAre("length[A]", "length[B]", "offset[B]",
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
          calib::calibrationChain(branching, a.name, branching.links[static_cast<std::size_t>(i)].name);
        } catch (const InputError& e) {
          refused_attach = std::string(e.what()).find("attach") != std::string::npos;
        }
      }
  EXPECT_TRUE(refused_attach);
}

}  // namespace
}  // namespace fssim
