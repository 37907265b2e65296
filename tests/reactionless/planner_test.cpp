// Reactionless planner on the analytic model: the planned joint path keeps the base where it is
// (as the model predicts it, integrated along the ticked path), limits hold, the naive move of
// the same end configuration does move the base, and unreachable goals are refused with reasons.

#include "fssim/reactionless/planner.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim::reactionless {
namespace {

constexpr double kDeg = M_PI / 180.0;
// Base motion the model predicts for the ticked path: the per-tick correction closes each
// segment to the Newton tolerance; RK4 round-off over ~100 segments stays far below this.
constexpr double kPredictedBaseTol = 1e-10;  // [m, rad]
// Null-space identity: S^T H0m N = 0 to round-off of the SVD on entries of order 1.
constexpr double kNullTol = 1e-12;

class PlannerTest : public ::testing::Test {
 protected:
  PlannerTest()
      : tb_(loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string())),
        model_(tb_, dyn::gravityFor(tb_, BearingModel::Ideal)),
        q0_((Eigen::VectorXd(4) << 20 * kDeg, 40 * kDeg, 50 * kDeg, 30 * kDeg).finished()) {}

  Testbed tb_;
  dyn::Model model_;
  Eigen::VectorXd q0_;
  Planar b0_ = Planar::Zero();
};

TEST_F(PlannerTest, BaseRateMapAnnihilatesTheReactionNullSpace) {
  PlanarMotion pm(model_);
  pm.at(b0_, q0_);
  const Eigen::MatrixXd& A = pm.momentumMap();
  ASSERT_EQ(A.rows(), 3);
  // G = -(S^T H0 S)^-1 A: zero where A is zero, and the planar base-rate solve agrees.
  Eigen::VectorXd qd(4);
  qd << 0.1, -0.2, 0.05, 0.3;
  dyn::Workspace ws(model_);
  dyn::forwardKinematics(model_, dyn::planarPose(0, 0, 0, model_.base_com_height), q0_, ws);
  dyn::massMatrix(model_, ws);
  const Eigen::Vector3d ref = dyn::planarBaseRateFromMomentum(ws, qd, dyn::Vec6::Zero());
  EXPECT_LT((pm.baseRateMap() * qd - ref).norm(), kNullTol);
}

// The base motion of a straight joint segment depends on the path only: going back along it
// returns the base to its start, and splitting it at a point on the way changes nothing.
constexpr double kSegmentTol = 1e-12;  // [m, rad]: the propagator's tolerance over 2 segments

TEST_F(PlannerTest, SegmentBaseMotionDependsOnThePathOnly) {
  PlanarMotion pm(model_);
  const Planar b_a(0.1, -0.05, 0.2);
  const Eigen::VectorXd q_b = q0_ + (Eigen::VectorXd(4) << 0.3, -0.2, 0.25, -0.4).finished();
  const Planar b_b = pm.baseAfterSegment(b_a, q0_, q_b);
  EXPECT_GT((b_b - b_a).norm(), 1e-3);  // the segment does move the base
  EXPECT_LT((pm.baseAfterSegment(b_b, q_b, q0_) - b_a).norm(), kSegmentTol);
  const Eigen::VectorXd q_m = q0_ + 0.37 * (q_b - q0_);
  const Planar b_m = pm.baseAfterSegment(b_a, q0_, q_m);
  EXPECT_LT((pm.baseAfterSegment(b_m, q_m, q_b) - b_b).norm(), kSegmentTol);
  // To first order the base moves by G dq.
  const Eigen::VectorXd dq = 1e-4 * (q_b - q0_);
  pm.at(b_a, q0_ + 0.5 * dq);
  const Planar lin = pm.baseRateMap() * dq;
  EXPECT_LT((pm.baseAfterSegment(b_a, q0_, q0_ + dq) - b_a - lin).norm(), 1e-6 * lin.norm());
}

TEST_F(PlannerTest, TravelGoalKeepsTheBaseAndRespectsLimits) {
  Goal g;
  g.travel = 0.25;
  PlannerOptions opt;
  const Plan p = planReactionless(model_, b0_, q0_, g, opt);
  ASSERT_TRUE(p.feasible) << p.reason;
  EXPECT_NEAR(p.ee_travel, 0.25, 0.005);
  EXPECT_LT(p.predicted_base_shift, kPredictedBaseTol);
  EXPECT_LT(p.predicted_base_rotation, kPredictedBaseTol);
  EXPECT_LE(p.max_joint_speed, opt.max_speed * 1.001);
  EXPECT_LE(p.q.cwiseAbs().maxCoeff(), opt.joint_limit);
  EXPECT_NEAR(p.duration, p.qdot.cols() * opt.tick, 1e-12);
  // The tick rates are consistent with the knots.
  for (int k = 0; k < p.qdot.cols(); ++k)
    EXPECT_LT((p.q.col(k) + opt.tick * p.qdot.col(k) - p.q.col(k + 1)).norm(), 1e-12);
  // Starts and ends at rest: the cosine profile's first and last ticks are slow.
  EXPECT_LT(p.qdot.col(0).cwiseAbs().maxCoeff(), 0.05 * opt.max_speed);
  EXPECT_LT(p.qdot.col(p.qdot.cols() - 1).cwiseAbs().maxCoeff(), 0.05 * opt.max_speed);

  // The naive straight joint-space move to the same end configuration does move the base.
  const Plan nv = planNaive(model_, b0_, q0_, p.q.col(p.q.cols() - 1), p.ee_link,
                            static_cast<int>(p.qdot.cols()), opt.tick);
  EXPECT_GT(nv.predicted_base_shift, 1e-3);
  EXPECT_LT((nv.q.col(nv.q.cols() - 1) - p.q.col(p.q.cols() - 1)).norm(), 1e-12);
  std::printf(
      "travel 0.25: K=%ld T=%.1f s, vmax %.3f rad/s, naive predicted base %.4g m %.4g rad\n",
      static_cast<long>(p.qdot.cols()), p.duration, p.max_joint_speed, nv.predicted_base_shift,
      nv.predicted_base_rotation);
}

TEST_F(PlannerTest, PositionGoalOnTheCurveIsReached) {
  Goal g;
  g.travel = -0.15;
  const Plan along = planReactionless(model_, b0_, q0_, g);
  ASSERT_TRUE(along.feasible) << along.reason;
  Goal pos;
  pos.position = along.ee_end.head<2>();
  const Plan p = planReactionless(model_, b0_, q0_, pos);
  ASSERT_TRUE(p.feasible) << p.reason;
  EXPECT_LT(p.ee_error, PlannerOptions{}.position_tol);
  EXPECT_LT(p.predicted_base_shift, kPredictedBaseTol);
  EXPECT_GT(p.ee_travel, 0.14);
}

TEST_F(PlannerTest, GoalOffTheCurveIsRefusedWithItsDistance) {
  Goal g;
  g.travel = 0.2;
  const Plan along = planReactionless(model_, b0_, q0_, g);
  ASSERT_TRUE(along.feasible) << along.reason;
  // Step 5 cm across the curve's end-effector path at its end.
  PlanarMotion pm(model_);
  pm.at(b0_, along.q.col(along.q.cols() - 2));
  const Eigen::Vector2d a = pm.eePose(along.ee_link).head<2>();
  const Eigen::Vector2d t = (along.ee_end.head<2>() - a).normalized();
  Goal off;
  off.position = along.ee_end.head<2>() + 0.05 * Eigen::Vector2d(-t.y(), t.x());
  const Plan p = planReactionless(model_, b0_, q0_, off);
  EXPECT_FALSE(p.feasible);
  EXPECT_EQ(p.refusal, Refusal::OffCurve) << p.reason;
  EXPECT_NE(p.reason.find("reactionless curve"), std::string::npos) << p.reason;
  EXPECT_GT(p.ee_closest, 0.01);
  EXPECT_LE(p.ee_closest, 0.05 + 1e-3);
}

TEST_F(PlannerTest, OrientationGoalIsRefusedForFourJoints) {
  Goal g;
  g.position << 1.0, 0.3;
  g.theta = 0.5;
  const Plan p = planReactionless(model_, b0_, q0_, g);
  EXPECT_FALSE(p.feasible);
  EXPECT_EQ(p.refusal, Refusal::OrientationNotAllowed);
  EXPECT_NE(p.reason.find("n - 3 >= 3"), std::string::npos) << p.reason;
}

TEST_F(PlannerTest, FarGoalIsRefused) {
  Goal g;
  g.position << 3.0, 0.0;  // beyond the arm's reach
  const Plan p = planReactionless(model_, b0_, q0_, g);
  EXPECT_FALSE(p.feasible);
  EXPECT_EQ(p.refusal, Refusal::OffCurve) << p.reason;
}

TEST_F(PlannerTest, TooLongTravelHitsTheJointLimit) {
  Goal g;
  g.travel = 3.0;
  const Plan p = planReactionless(model_, b0_, q0_, g);
  EXPECT_FALSE(p.feasible);
  EXPECT_EQ(p.refusal, Refusal::JointLimit) << p.reason;
  EXPECT_NE(p.reason.find("deg"), std::string::npos);
}

TEST_F(PlannerTest, TooShortDurationIsRefused) {
  Goal g;
  g.travel = 0.25;
  PlannerOptions opt;
  opt.duration = 0.5;
  const Plan p = planReactionless(model_, b0_, q0_, g, opt);
  EXPECT_FALSE(p.feasible);
  EXPECT_EQ(p.refusal, Refusal::TooShort) << p.reason;
}

// A six-link arm has a 3-D reaction null space: 2-D position goals are steered to directly;
// where the steering stalls (orientation goals near an algorithmic singularity of J N) the goal
// is refused with the configuration.
TEST(PlannerSixLinks, SteersToPositionAndRefusesAStall) {
  YAML::Node doc = YAML::LoadFile(test::modelPath("fss_marsman_nominal.yaml").string());
  YAML::Node links = doc["arms"][0]["links"];
  for (const char* name : {"E", "F"}) {
    YAML::Node l;
    l["name"] = name;
    l["type"] = "marsman";
    links.push_back(l);
  }
  const Testbed tb = parseTestbed(doc, "six_links");
  const dyn::Model model(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  Eigen::VectorXd q0(6);
  q0 << 0, 30, -30, 30, -30, 30;
  q0 *= kDeg;
  PlanarMotion pm(model);
  pm.at(Planar::Zero(), q0);
  const Eigen::MatrixXd N = Eigen::JacobiSVD<Eigen::MatrixXd>(pm.momentumMap(), Eigen::ComputeFullV)
                                .matrixV()
                                .rightCols(3);
  EXPECT_LT((pm.momentumMap() * N).norm(), kNullTol);
  const Eigen::Vector3d x0 = pm.eePose(5);
  Goal g;
  g.position = x0.head<2>() + Eigen::Vector2d(-0.06, 0.04);
  const Plan p = planReactionless(model, Planar::Zero(), q0, g);
  ASSERT_TRUE(p.feasible) << p.reason;
  EXPECT_LT(p.ee_error, PlannerOptions{}.position_tol);
  EXPECT_LT(p.predicted_base_shift, kPredictedBaseTol);
  EXPECT_LT(p.predicted_base_rotation, kPredictedBaseTol);
  g.theta = x0[2] + 0.05;
  const Plan o = planReactionless(model, Planar::Zero(), q0, g);
  if (!o.feasible) {
    EXPECT_EQ(o.refusal, Refusal::Stalled) << o.reason;
    EXPECT_NE(o.reason.find("q = ["), std::string::npos) << o.reason;
  } else {
    EXPECT_LT(o.ee_angle_error, PlannerOptions{}.angle_tol);
  }
}

}  // namespace
}  // namespace fssim::reactionless
