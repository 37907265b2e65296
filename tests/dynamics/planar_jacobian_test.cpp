// The planar generalized Jacobian (fssim/dynamics/mass_matrix.hpp), used by the end-effector
// loop: J*_p qmdot is the point's planar velocity with the base moving by momentum conservation.
#include <gtest/gtest.h>

#include <limits>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim::dyn {
namespace {

// The planar generalized Jacobian maps joint rates to the end-effector twist with the base
// moving by momentum conservation: J* qmdot equals the point's velocity computed from the
// base rate bdot = -(S^T H0 S)^-1 S^T H0m qmdot and the ordinary Jacobians.
TEST(PlanarGeneralizedJacobian, MatchesTheBaseRateFromZeroMomentum) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  const Model m(tb, gravityFor(tb, BearingModel::Ideal));
  Workspace ws(m);
  Eigen::VectorXd q(m.n), qd(m.n);
  q << 0.3, 0.7, -0.4, 0.5;
  qd << 0.1, -0.2, 0.15, 0.05;
  forwardKinematics(m, planarPose(0.1, -0.2, 0.4, tb.base.com_height), q, ws);
  massMatrix(m, ws);
  const int body = m.n;  // the last link
  const Eigen::Vector3d p_L(m.links.back().length, 0, 0);
  Eigen::MatrixXd Js(3, m.n);
  planarGeneralizedJacobian(m, ws, body, p_L, Js);
  const Eigen::Vector3d bdot = planarBaseRateFromMomentum(ws, qd, Vec6::Zero());
  Eigen::MatrixXd J(6, 6 + m.n);
  pointJacobian(m, ws, body, p_L, J);
  Eigen::VectorXd u(6 + m.n);
  u.head<6>() = planarSelection() * bdot;
  u.tail(m.n) = qd;
  const Vec6 tw = J * u;  // [omega; v]
  const Eigen::Vector3d expect(tw[3], tw[4], tw[2]);
  EXPECT_LT((Js * qd - expect).norm(),
            1e3 * std::numeric_limits<double>::epsilon() * expect.norm());
}

}  // namespace
}  // namespace fssim::dyn
