// Calibration inputs: the documented CSV formats read back what was written, a scenario's
// captures.csv reads as it stands, and every malformed row is reported with its line.
#include "fssim/calibrate/captures.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;
constexpr double kDeg = M_PI / 180.0;
constexpr double kTextTol = 1e-15;  // shortest round-trip text, one degree conversion

Testbed nominal() { return loadTestbed(test::modelPath("fss_marsman_nominal.yaml")); }
const std::vector<int> kChain = {0, 1, 2, 3};

// The InputError of reading `csv` as captures, or a failure when it reads.
InputError captureError(const std::string& csv) {
  const Testbed tb = nominal();
  try {
    calib::readCaptures(calib::parseCsv(csv, "caps.csv"), tb, 3, kChain);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << csv;
  return InputError("", 0, "", "");
}

const std::string kHeader = "base_x,base_y,base_theta_deg,ee_x,ee_y,ee_theta_deg,q_A_deg,q_B_deg,q_C_deg,q_D_deg\n";

TEST(Captures, WrittenCapturesReadBack) {
  const Testbed tb = nominal();
  calib::Capture c;
  c.base = calib::Pose2d(0.1, -0.2, 0.3);
  c.ee = calib::Pose2d(1.1, 0.7, -2.9);
  c.q = Eigen::Vector4d(0.1, -0.5, 1.2, -1.4);
  const std::string text = calib::capturesCsv(tb, kChain, {c, c});
  const calib::CaptureSet s = calib::readCaptures(calib::parseCsv(text, "x.csv"), tb, 3, kChain);
  ASSERT_EQ(s.captures.size(), 2u);
  EXPECT_EQ(s.captures[1].line, 3);
  EXPECT_LT((s.captures[0].base - c.base).norm(), kTextTol);
  EXPECT_LT((s.captures[0].ee - c.ee).norm(), kTextTol);
  EXPECT_LT((s.captures[0].q - c.q).norm(), kTextTol);
}

TEST(Captures, ScenarioStyleColumnsInRadiansWithRestFlags) {
  const Testbed tb = nominal();
  const std::string csv =
      "t,label,at_rest,base_x,base_y,base_theta,D_x,D_y,D_theta,q_A,q_B,q_C,q_D,qtrue_A\n"
      "1.0,after move 1,1,0.1,0.2,0.3,1.0,1.1,1.2,0.1,0.2,0.3,0.4,0.1\n"
      "2.0,after move 2,0,0.1,0.2,0.3,1.0,1.1,1.2,0.1,0.2,0.3,0.4,0.1\n";
  const calib::CaptureSet s = calib::readCaptures(calib::parseCsv(csv, "c.csv"), tb, 3, kChain);
  ASSERT_EQ(s.captures.size(), 1u);
  EXPECT_EQ(s.skipped_not_at_rest, 1);
  EXPECT_DOUBLE_EQ(s.captures[0].ee[2], 1.2);
  EXPECT_DOUBLE_EQ(s.captures[0].q[3], 0.4);
}

TEST(Captures, MalformedRowsAreReportedByLine) {
  const std::string row = "0,0,0,1,0,0,0,0,0,0\n";
  {
    const InputError e = captureError(kHeader + row + "# comment\n" + "0,0,zero,1,0,0,0,0,0,0\n");
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.key(), "base_theta_deg");
    EXPECT_THAT(e.what(), HasSubstr("'zero' is not a number"));
  }
  {
    const InputError e = captureError(kHeader + row + row + "0,0,0,1,0,0,0,0,0\n");
    EXPECT_EQ(e.line(), 4);
    EXPECT_THAT(e.what(), HasSubstr("9 cells, the header (line 1) has 10"));
  }
  {
    const InputError e = captureError(kHeader + "\n" + "0,0,0,1,0,,0,0,0,0\n");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.key(), "ee_theta_deg");
  }
  {
    const InputError e = captureError(kHeader + "0,0,0,1,0,0,0,nan,0,0\n");
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.key(), "q_B_deg");
  }
}

// Finite but absurd values (here -1e308) would overflow the residuals: refused on their line
// and column, for positions and angles alike.
TEST(Captures, AbsurdValuesAreRefusedByLineAndColumn) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  const std::string header = "base_x,base_y,base_theta_deg,ee_x,ee_y,ee_theta_deg,q_A_deg,q_B_deg,q_C_deg,q_D_deg\n";
  const std::string good = "0,0,0,1.5,0,0,0,0,0,0\n";
  for (const auto& [row, column] : std::vector<std::pair<std::string, std::string>>{
           {"-1e308,0,0,1.5,0,0,0,0,0,0\n", "base_x"},
           {"0,0,0,1.5,0,0,0,-1e308,0,0\n", "q_B_deg"},
           {"0,0,0,1.5,0,1e300,0,0,0,0\n", "ee_theta_deg"}}) {
    SCOPED_TRACE(column);
    try {
      calib::readCaptures(calib::parseCsv(header + good + row, "c.csv"), tb, 3, {0, 1, 2, 3});
      FAIL() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 3);
      EXPECT_EQ(e.key(), column);
      EXPECT_THAT(e.what(), ::testing::HasSubstr("is out of range"));
    }
  }
}

TEST(Captures, MissingAndAmbiguousColumnsNameTheHeaderLine) {
  {
    const InputError e = captureError(
        "# lab log\nbase_x,base_y,base_theta_deg,ee_x,ee_y,ee_theta_deg,q_A_deg,q_B_deg,q_C_deg,"
        "q_D_degs\n");
    EXPECT_EQ(e.line(), 2);
    EXPECT_THAT(e.what(), HasSubstr("joint reading of link D"));
    EXPECT_THAT(e.what(), HasSubstr("did you mean 'q_D_degs'"));
  }
  {
    const InputError e = captureError(
        "base_x,base_y,base_theta,base_theta_deg,ee_x,ee_y,ee_theta_deg,q_A_deg,q_B_deg,q_C_deg,"
        "q_D_deg\n");
    EXPECT_THAT(e.what(), HasSubstr("both 'base_theta' and 'base_theta_deg'"));
  }
}

TEST(Maneuvers, WrittenManeuversReadBackAndMultiJointRowsAreRefused) {
  const Testbed tb = nominal();
  calib::Maneuver m;
  m.base_before = calib::Pose2d(0, 0, 0.1);
  m.base_after = calib::Pose2d(0.01, -0.02, 0.05);
  m.q_before = Eigen::Vector4d(0.1, 0.2, 0.3, 0.4);
  m.q_after = Eigen::Vector4d(0.1, 0.9, 0.3, 0.4);
  std::string text = calib::maneuversCsv(tb, kChain, {m});
  const calib::ManeuverSet s = calib::readManeuvers(calib::parseCsv(text, "m.csv"), tb, kChain);
  ASSERT_EQ(s.maneuvers.size(), 1u);
  EXPECT_EQ(s.maneuvers[0].moved_link, 1);
  EXPECT_LT((s.maneuvers[0].q_after - m.q_after).norm(), kTextTol);
  EXPECT_LT((s.maneuvers[0].base_after - m.base_after).norm(), kTextTol);

  calib::Maneuver two = m;
  two.q_after[2] += 10 * kDeg;
  text = calib::maneuversCsv(tb, kChain, {m, m, two});
  try {
    calib::readManeuvers(calib::parseCsv(text, "m.csv"), tb, kChain);
    FAIL() << "a two-joint maneuver was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_THAT(e.what(), HasSubstr("joints B, C all moved"));
  }
  calib::Maneuver none = m;
  none.q_after = none.q_before;
  text = calib::maneuversCsv(tb, kChain, {none});
  EXPECT_THROW(calib::readManeuvers(calib::parseCsv(text, "m.csv"), tb, kChain), InputError);
}

}  // namespace
}  // namespace fssim

namespace fssim {
namespace {

TEST(Maneuvers, ConsecutiveCapturesBecomeManeuvers) {
  const Testbed tb = nominal();
  const std::string head = "t,at_rest,base_x,base_y,base_theta,q_A,q_B,q_C,q_D\n";
  const std::string csv = head +
                          "0,1,0,0,0,0,0,0,0\n"
                          "5,1,0.01,0,0.1,0.5,0,0,0\n"
                          "9,1,0.01,0,0.1,0.5,0,0,0\n"  // nothing moved: skipped
                          "12,1,0.02,0.01,0.2,0.5,-0.5,0,0\n";
  const calib::CsvTable t = calib::parseCsv(csv, "c.csv");
  EXPECT_FALSE(calib::isManeuverTable(t));
  const calib::ManeuverSet s = calib::maneuversFromCaptures(t, tb, kChain);
  ASSERT_EQ(s.maneuvers.size(), 2u);
  EXPECT_EQ(s.maneuvers[0].moved_link, 0);
  EXPECT_EQ(s.maneuvers[1].moved_link, 1);
  EXPECT_EQ(s.maneuvers[1].line, 5);
  EXPECT_DOUBLE_EQ(s.maneuvers[1].base_before[2], 0.1);
  try {
    calib::maneuversFromCaptures(calib::parseCsv(head + "0,1,0,0,0,0,0,0,0\n1,1,0,0,0,0.5,0.5,0,0\n",
                                                 "c.csv"),
                                 tb, kChain);
    FAIL() << "two joints moved between captures";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_THAT(e.what(), HasSubstr("since the capture on line 2"));
  }
}

}  // namespace
}  // namespace fssim
