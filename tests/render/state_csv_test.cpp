// States CSV: columns by name, strict errors, and posing ideal and free-joint models from rows.
#include "fssim/render/state_csv.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fssim/model/yaml_util.hpp"
#include "render/render_fixture.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

// Values are printed with 9-12 decimals in the fixture CSV.
constexpr double kCsvTol = 1e-8;
// Rotations composed in double precision.
constexpr double kAlgebraTol = 1e-12;

TEST(StateCsv, FindsColumnsByName) {
  const StateTable s = parseStateCsv(test::syntheticStatesCsv(11, 0.1), "s.csv");
  ASSERT_EQ(s.rows(), 11);
  EXPECT_THAT(s.links, ::testing::ElementsAre("B", "A", "C", "D"));
  EXPECT_NEAR(s.t[10], 1.0, kCsvTol);
  EXPECT_NEAR(s.base[10][0], -0.2 + 0.1, kCsvTol);
  EXPECT_NEAR(s.base[10][2], 0.25, kCsvTol);
  EXPECT_NEAR(s.qAt(10, 0), 0.8 * std::sin(0.7), kCsvTol);  // q_B
  EXPECT_NEAR(s.qAt(10, 1), 0.5 * std::sin(0.6), kCsvTol);  // q_A
}

InputError parseError(const std::string& text) {
  try {
    parseStateCsv(text, "bad.csv");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", 0, "", "");
}

TEST(StateCsv, ErrorsNameFileLineAndColumn) {
  const std::string head = "t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,q_A\n";
  {
    const InputError e =
        parseError("t,base_x,base_y,base_z,base_qw,base_qx,base_qy\n0,0,0,0,1,0,0\n");
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.key(), "base_qz");
  }
  {
    const InputError e = parseError(head + "0,0,0,0.25,1,0,0,0,0\n0.1,0,abc,0.25,1,0,0,0,0\n");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.key(), "base_y");
    EXPECT_THAT(e.what(), HasSubstr("bad.csv:3"));
  }
  EXPECT_EQ(parseError(head + "0,0,0,0.25,1,0,0,0\n").line(), 2);  // missing cell
  EXPECT_EQ(parseError(head + "1,0,0,0.25,1,0,0,0,0\n0.5,0,0,0.25,1,0,0,0,0\n").key(), "t");
  EXPECT_EQ(parseError(head + "0,0,0,0.25,2,0,0,0,0\n").key(), "base_qw");  // not unit
  EXPECT_EQ(parseError(head + "0,0,0,0.25,1,0,0,0,nan\n").key(), "q_A");
  EXPECT_THAT(parseError(head).what(), HasSubstr("no samples"));
  EXPECT_THAT(parseError("").what(), HasSubstr("empty"));
}

TEST(StatePoser, IdealBaseTakesXYAndYawFromTheQuaternion) {
  test::MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel(BearingModel::Ideal);
  const StateTable s = parseStateCsv(test::syntheticStatesCsv(21, 0.1), "s.csv");
  const StatePoser poser(*m, s);
  MjDataPtr d(mj_makeData(m.get()));
  const int row = 17;
  poser.setRow(row, d.get());
  mj_kinematics(m.get(), d.get());
  const int base = mj_name2id(m.get(), mjOBJ_BODY, "base");
  const double t = s.t[row];
  EXPECT_NEAR(d->xpos[3 * base], -0.2 + 0.1 * t, kCsvTol);
  EXPECT_NEAR(d->xpos[3 * base + 1], 0.15 * std::sin(0.4 * t), kCsvTol);
  EXPECT_NEAR(d->xpos[3 * base + 2], 0.25, kCsvTol);
  // Body orientation = the CSV quaternion (yaw about z).
  const double yaw = 0.3 * std::sin(0.5 * t);
  EXPECT_NEAR(d->xquat[4 * base], std::cos(yaw / 2), kCsvTol);
  EXPECT_NEAR(d->xquat[4 * base + 3], std::sin(yaw / 2), kCsvTol);
  const int jB = mj_name2id(m.get(), mjOBJ_JOINT, "B");
  EXPECT_NEAR(d->qpos[m->jnt_qposadr[jB]], 0.8 * std::sin(0.7 * t), kCsvTol);
  test::expectNoMujocoWarnings(d.get());
}

TEST(StatePoser, FreeBaseTakesThePoseAsItStands) {
  test::MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel(BearingModel::Free);
  // A tilted base: rotation about a skew axis.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const std::string csv = fmt::format(
      "t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,q_A,q_B,q_C,q_D\n"
      "0,0.1,-0.2,0.5,{:.17g},{:.17g},{:.17g},{:.17g},0.1,0.2,0.3,0.4\n",
      q.w(), q.x(), q.y(), q.z());
  const StateTable s = parseStateCsv(csv, "free.csv");
  const StatePoser poser(*m, s);
  MjDataPtr d(mj_makeData(m.get()));
  poser.setRow(0, d.get());
  mj_kinematics(m.get(), d.get());
  const int base = mj_name2id(m.get(), mjOBJ_BODY, "base");
  EXPECT_NEAR(d->xpos[3 * base + 2], 0.5, kAlgebraTol);
  for (int k = 0; k < 4; ++k)
    EXPECT_NEAR(d->xquat[4 * base + k], q.coeffs()[(k + 3) % 4], kAlgebraTol);
}

TEST(StatePoser, InterpolatesBetweenRows) {
  const test::TestModel m = test::nominalModel(BearingModel::Ideal);
  const std::string csv =
      "t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,q_A,q_B,q_C,q_D\n"
      "0,0,0,0.25,1,0,0,0,0,0,0,0\n"
      "1,1,-2,0.25,0.70710678118654752,0,0,0.70710678118654752,1,2,3,4\n";
  const StateTable s = parseStateCsv(csv, "i.csv");
  const StatePoser poser(*m, s);
  MjDataPtr d(mj_makeData(m.get()));
  poser.setTime(0.25, d.get());
  EXPECT_NEAR(d->qpos[m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "base_x")]], 0.25,
              kAlgebraTol);
  EXPECT_NEAR(d->qpos[m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "base_y")]], -0.5,
              kAlgebraTol);
  EXPECT_NEAR(d->qpos[m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "D")]], 1.0, kAlgebraTol);
  // Halfway, nlerp of identity and 90 deg about z is exactly 45 deg.
  poser.setTime(0.5, d.get());
  EXPECT_NEAR(d->qpos[m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "base_yaw")]], M_PI / 4,
              kAlgebraTol);
  // Clamped outside the span.
  poser.setTime(7.0, d.get());
  EXPECT_NEAR(d->qpos[m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "C")]], 3.0, kAlgebraTol);
  EXPECT_EQ(poser.rowAtOrBefore(0.99), 0);
  EXPECT_EQ(poser.rowAtOrBefore(1.0), 1);
  const BasePose p = interpolateBasePose(s, 0.5);
  EXPECT_NEAR(p.p_I_B.y(), -1.0, kAlgebraTol);
}

TEST(StatePoser, ColumnsMustMatchTheModelsJoints) {
  const test::TestModel m = test::nominalModel(BearingModel::Ideal);
  const std::string head = "t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,";
  const StateTable missing =
      parseStateCsv(head + "q_A,q_B,q_C\n0,0,0,0.25,1,0,0,0,0,0,0\n", "m.csv");
  try {
    StatePoser p(*m, missing);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "q_D");
  }
  const StateTable extra =
      parseStateCsv(head + "q_A,q_B,q_C,q_D,q_E\n0,0,0,0.25,1,0,0,0,0,0,0,0,0\n", "x.csv");
  EXPECT_THROW(StatePoser(*m, extra), InputError);
}

}  // namespace
}  // namespace fssim
