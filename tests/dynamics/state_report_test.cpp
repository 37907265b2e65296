// The analytic model at one state (`fssim dynamics`, the Python module): the blocks of H, C
// at the twist used, zero momentum at the zero-momentum twists, the momentum about the CoM
// from H u, the JSON numbers, and bad input naming its key.
#include "fssim/dynamics/state_report.hpp"

#include <gtest/gtest.h>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/dynamics/inverse_dynamics.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"

namespace fssim::dyn {
namespace {

constexpr double kAlgebraTol = 1e-12;  // relative, O(100) flops on O(1)-O(10) numbers

Eigen::VectorXd uniformVector(std::mt19937& g, int n, double a) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = test::uniform(g, -a, a);
  return v;
}

TEST(StateReport, BlocksAreTheMassMatrixAndCAtTheTwistUsed) {
  const Testbed tb = test::randomTestbed(5, 7);
  std::mt19937 g(11);
  StateQuery q;
  q.q = uniformVector(g, 7, 1.0);
  q.qdot = uniformVector(g, 7, 0.5);
  q.base = Eigen::VectorXd(7);
  q.base << 0.1, -0.2, 0.3, 0.9, 0.1, -0.3, 0.2;
  q.bearing = BearingModel::Free;
  q.base_twist = Vec6(uniformVector(g, 6, 0.2));
  const StateReport r = evaluateState(tb, q);
  EXPECT_FALSE(r.planar_input);
  const Model m(tb, gravityFor(tb, BearingModel::Free));
  Workspace ws(m);
  forwardKinematics(m, r.pose, r.q, ws);
  massMatrix(m, ws);
  twists(m, *q.base_twist, r.qdot, ws);
  coriolisMatrix(m, ws);
  EXPECT_EQ(r.H0, Eigen::MatrixXd(H0(ws)));
  EXPECT_EQ(r.H0m, Eigen::MatrixXd(H0m(ws)));
  EXPECT_EQ(r.Hm, Eigen::MatrixXd(Hm(ws)));
  EXPECT_EQ(r.C, ws.C);
  EXPECT_EQ(r.t0_used, *q.base_twist);
  // H u = [L about the base CoM r_0; P]; about the system CoM c: L_c = L_0 - (c - r_0) x P.
  Eigen::VectorXd u(13);
  u << *q.base_twist, r.qdot;
  const Vec6 h0 = r.H0 * u.head<6>() + r.H0m * r.qdot;
  const Eigen::Vector3d P = h0.tail<3>();
  const Eigen::Vector3d L_c = h0.head<3>() - (r.com_I - r.pose.p_I_B).cross(P);
  const double scale = r.momentum_com.norm() + 1.0;
  EXPECT_LT((r.momentum_com.tail<3>() - P).norm() / scale, kAlgebraTol);
  EXPECT_LT((r.momentum_com.head<3>() - L_c).norm() / scale, kAlgebraTol);
}

TEST(StateReport, ZeroMomentumTwists) {
  for (const auto& path : test::shippedTestbeds()) {
    const Testbed tb = loadTestbed(test::testbedPath(path));
    std::mt19937 g(4);
    StateQuery q;
    q.q = uniformVector(g, tb.numJoints(), 1.0);
    q.qdot = uniformVector(g, tb.numJoints(), 0.5);
    q.bearing = BearingModel::Free;
    const StateReport free = evaluateState(tb, q);
    EXPECT_EQ(free.t0_used, free.t0) << path;
    EXPECT_LT(free.momentum_com.norm() / free.H0.norm(), kAlgebraTol) << path;
    // Ideal bearings: the planar rates, t0 = S rate; P_x, P_y and L_z vanish.
    q.bearing = BearingModel::Ideal;
    const StateReport ideal = evaluateState(tb, q);
    EXPECT_EQ(ideal.t0_used, Vec6(planarSelection() * ideal.planar_rate)) << path;
    const Vec6& h = ideal.momentum_com;
    EXPECT_LT(Eigen::Vector3d(h[3], h[4], h[2]).norm() / ideal.H0.norm(), kAlgebraTol) << path;
  }
}

TEST(StateReport, JsonHoldsTheNumbers) {
  const Testbed tb = loadTestbed(test::testbedPath("fss_marsman_nominal"));
  StateQuery q;
  q.q = Eigen::Vector4d(0.1, 0.2, 0.3, 0.4);
  q.qdot = Eigen::Vector4d(0.0, 0.1, 0.0, 0.0);
  const StateReport r = evaluateState(tb, q);
  const auto j = nlohmann::ordered_json::parse(stateReportJson(r).dump(2));
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 4; ++b) EXPECT_EQ(j["H0m"][a][b].get<double>(), r.H0m(a, b));
  EXPECT_EQ(j["joints"].size(), 4u);
  EXPECT_EQ(j["bearing"], "ideal");
  EXPECT_TRUE(j["base_pose"]["planar_input"].get<bool>());
}

TEST(StateReport, BadInputNamesTheKey) {
  const Testbed tb = loadTestbed(test::testbedPath("fss_marsman_nominal"));
  StateQuery q;
  q.source = "<here>";
  q.q_key = "q";
  q.q = Eigen::Vector2d(0.1, 0.2);
  try {
    evaluateState(tb, q);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "<here>");
    EXPECT_EQ(e.key(), "q");
    EXPECT_NE(std::string(e.what()).find("expected 4 joint values, got 2"), std::string::npos);
  }
  q.q.resize(0);
  q.base = Eigen::VectorXd::Zero(7);
  EXPECT_THROW(evaluateState(tb, q), InputError);  // zero quaternion
  q.base = Eigen::VectorXd::Zero(4);
  EXPECT_THROW(evaluateState(tb, q), InputError);  // neither 3 nor 7 values
}

}  // namespace
}  // namespace fssim::dyn
