// The least-squares engine's nuisance elimination: the reduced Jacobian carries exactly the
// information on the calibration parameters left once the nuisance parameters are
// marginalized (the Schur complement), and the errors-in-variables kinematic calibration
// becomes the measured-base one as the base pose noise goes to zero.
#include "fssim/calibrate/least_squares.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "calibrate/campaign.hpp"
#include "fssim/calibrate/kinematic.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

constexpr double kAlgebraTol = 1e-10;  // dense linear algebra on O(1) matrices (relative)

TEST(NuisanceElimination, ReducedJacobianCarriesTheSchurComplement) {
  // 4 parameters; 3 nuisance blocks of 3, each seen by 6 rows of its own; 2 rows see none.
  constexpr int p = 4, block = 3, blocks = 3, seen = 6, free_rows = 2;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  const int m = blocks * seen + free_rows;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, p + blocks * block);
  for (int r = 0; r < m; ++r) {
    for (int c = 0; c < p; ++c) J(r, c) = g(rng);
    if (r < blocks * seen)
      for (int c = 0; c < block; ++c) J(r, p + (r / seen) * block + c) = g(rng);
  }
  const Eigen::MatrixXd R = calib::eliminateNuisance(J, p, block);
  EXPECT_EQ(R.rows(), blocks * (seen - block) + free_rows);
  ASSERT_EQ(R.cols(), p);
  // Information on the parameters with the nuisance marginalized: Hpp - Hpb Hbb^-1 Hbp.
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::MatrixXd Hbb = H.bottomRightCorner(blocks * block, blocks * block);
  const Eigen::MatrixXd S =
      H.topLeftCorner(p, p) -
      H.topRightCorner(p, blocks * block) * Hbb.llt().solve(H.bottomLeftCorner(blocks * block, p));
  EXPECT_LT((R.transpose() * R - S).norm(), kAlgebraTol * S.norm());
  // Without nuisance columns nothing changes.
  const Eigen::MatrixXd Jx = J.leftCols(p);
  EXPECT_EQ(calib::eliminateNuisance(Jx, p, block), Jx);
}

TEST(NuisanceElimination, AnExactBasePoseGivesTheMeasuredBaseCalibration) {
  test::MujocoWarningGuard guard;
  const Testbed nominal = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  const Testbed truth = loadTestbed(test::modelPath("fss_marsman_calibrated.yaml"));
  calib::CaptureSet caps;
  caps.file = "simulated";
  caps.ee_name = "D";
  caps.captures = test::kinematicCampaign(truth, 3, 30, test::labNoise(), 21);
  calib::KinematicOptions measured, exact;
  measured.base.estimate = false;
  // A base pose known to 1 nm / 1 nrad: its estimate cannot move, the fit is the measured one.
  exact.base.sigma_position = 1e-9;
  exact.base.sigma_angle = 1e-9;
  const calib::KinematicResult a = calib::calibrateKinematic(nominal, caps, measured);
  const calib::KinematicResult b = calib::calibrateKinematic(nominal, caps, exact);
  ASSERT_EQ(a.x.size(), b.x.size());
  constexpr double kSame = 1e-6;  // relative: base noise (1e-9)^2 against the EE's (5e-4)^2
  for (std::size_t j = 0; j < a.report.params.size(); ++j) {
    const calib::Parameter& pa = a.report.params[j];
    const calib::Parameter& pb = b.report.params[j];
    SCOPED_TRACE(pa.name);
    EXPECT_NEAR(pb.estimate, pa.estimate, kSame * pa.sigma);
    EXPECT_NEAR(pb.sigma, pa.sigma, kSame * pa.sigma);
  }
  EXPECT_NEAR(b.report.sigma0, a.report.sigma0, kSame * a.report.sigma0);
  EXPECT_EQ(b.report.ident.rank, a.report.ident.rank);
  EXPECT_EQ(b.report.nuisance, 90);
  EXPECT_EQ(a.report.nuisance, 0);
}

}  // namespace
}  // namespace fssim
