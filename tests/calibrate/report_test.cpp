// Identifiability analysis and report plumbing: the rank, condition and null directions of
// constructed Jacobians; the robust-loss and grouping options; the JSON report.
#include "fssim/calibrate/report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "fssim/model/yaml_util.hpp"

namespace fssim {
namespace {

using ::testing::ElementsAre;

TEST(Identifiability, FullRankHasNoNullDirection) {
  Eigen::MatrixXd J(4, 2);
  J << 1, 0, 0, 1e3, 1, 0, 0, 1e3;  // units differ: normalized columns compare them fairly
  const calib::Identifiability id = calib::analyzeJacobian(J);
  EXPECT_EQ(id.rank, 2);
  EXPECT_NEAR(id.condition, 1.0, 1e-12);
  EXPECT_TRUE(id.null_directions.empty());
}

TEST(Identifiability, NamesTheParametersOfEachNullDirection) {
  // Parameters 1 and 2 enter only as their sum; parameter 3 has no effect.
  Eigen::MatrixXd J(5, 4);
  J << 1, 2, 2, 0,  //
      0, 1, 1, 0,   //
      3, -1, -1, 0, //
      1, 0.5, 0.5, 0, //
      2, 4, 4, 0;
  const calib::Identifiability id = calib::analyzeJacobian(J);
  EXPECT_EQ(id.rank, 2);
  ASSERT_EQ(id.null_directions.size(), 2u);
  EXPECT_THAT(id.null_directions[0], ElementsAre(3));
  EXPECT_THAT(id.null_directions[1], ElementsAre(1, 2));
  EXPECT_TRUE(std::isinf(id.condition) || id.condition > 1e12);
}

TEST(Identifiability, FewerResidualsThanParametersIsRankDeficient) {
  Eigen::MatrixXd J(2, 3);
  J << 1, 2, 3, 4, 5, 7;
  const calib::Identifiability id = calib::analyzeJacobian(J);
  EXPECT_EQ(id.rank, 2);
  ASSERT_EQ(id.null_directions.size(), 1u);
  EXPECT_EQ(id.null_directions[0].size(), 3u);
}

TEST(ReportOptions, RobustLossAndGroupingAreParsedStrictly) {
  EXPECT_EQ(calib::parseRobust("huber:2.5").kind, "huber");
  EXPECT_DOUBLE_EQ(calib::parseRobust("cauchy:3").scale, 3.0);
  EXPECT_TRUE(calib::parseRobust("").kind.empty());
  for (const char* bad : {"huber", "huber:", "huber:-1", "huber:2x", "l1:2"})
    EXPECT_THROW(calib::parseRobust(bad), InputError) << bad;
  EXPECT_EQ(calib::parseGroup("per-link"), calib::Group::PerLink);
  EXPECT_THROW(calib::parseGroup("links"), InputError);
}

TEST(ReportOptions, JsonCarriesEstimatesTruthAndThesisValues) {
  calib::CalibrationReport r;
  r.kind = "kinematic";
  calib::Parameter p;
  p.name = "offset[B]";
  p.unit = "deg";
  p.display = 180 / M_PI;
  p.estimate = 0.1;
  p.sigma = 0.001;
  p.truth = 0.1012;
  p.thesis = 0.10125;
  p.determined = true;
  r.params = {p};
  r.ident = calib::analyzeJacobian(Eigen::MatrixXd::Identity(3, 1));
  const nlohmann::json j = nlohmann::json::parse(calib::reportJson(r));
  EXPECT_EQ(j["parameters"][0]["name"], "offset[B]");
  EXPECT_EQ(j["parameters"][0]["si_unit"], "rad");
  EXPECT_DOUBLE_EQ(j["parameters"][0]["truth"].get<double>(), 0.1012);
  EXPECT_DOUBLE_EQ(j["parameters"][0]["thesis"].get<double>(), 0.10125);
  EXPECT_TRUE(j["parameters"][0]["initial"].is_null());
  const std::string text = calib::formatReport(r);
  EXPECT_NE(text.find("5.729578"), std::string::npos) << text;  // 0.1 rad in degrees
}

}  // namespace
}  // namespace fssim
