// Testbed loader: the shipped files load with the values they state; every kind of bad input is
// refused with its own message naming file, line and key (the CLI's exit code: tests/cli).
#include "fssim/model/testbed_loader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fssim/model/yaml_util.hpp"
#include "model/bad_testbeds.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using test::BadCase;
using test::edit;
using test::kBadCases;
using test::nominalText;
using ::testing::HasSubstr;
constexpr double kDeg = M_PI / 180.0;
constexpr double kExact = 1e-15;  // values read from text: exact up to the last bit or two

Testbed parse(const std::string& text) { return parseTestbed(YAML::Load(text), "bad.yaml"); }

TEST(TestbedLoader, NominalValuesAsWritten) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  EXPECT_EQ(tb.name, "fss_marsman_nominal");
  EXPECT_EQ(tb.bearing, BearingModel::Ideal);
  EXPECT_DOUBLE_EQ(tb.base.mass, 12.0);
  EXPECT_TRUE(tb.base.inertia.isApprox(Eigen::Matrix3d::Identity() * 0.22, kExact));
  ASSERT_EQ(tb.numJoints(), 4);
  ASSERT_EQ(tb.arms.size(), 1u);
  for (int i = 0; i < 4; ++i) {
    const Link& L = tb.links[i];
    EXPECT_EQ(L.parent, i - 1);
    EXPECT_DOUBLE_EQ(L.mass, 2.88);
    EXPECT_DOUBLE_EQ(L.length, 0.39);
    EXPECT_NEAR(L.com.x(), 0.195, kExact);
    EXPECT_NEAR(L.upper, 90 * kDeg, kExact);
  }
  EXPECT_EQ(tb.links[0].T_parent_joint.p, Eigen::Vector3d(0.2, 0.0, -0.13));
  EXPECT_EQ(tb.links[1].T_parent_joint.p, Eigen::Vector3d(0.39, 0.0, 0.0));
  EXPECT_NEAR(tb.totalMass(), 12.0 + 4 * 2.88, 1e-12);
}

TEST(TestbedLoader, CalibratedValuesAndOverrides) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_calibrated.yaml"));
  ASSERT_EQ(tb.numJoints(), 4);
  EXPECT_DOUBLE_EQ(tb.links[0].length, 0.382532);
  EXPECT_DOUBLE_EQ(tb.links[3].length, 0.335136);  // per-link override of the type
  EXPECT_DOUBLE_EQ(tb.links[3].com.x(), 0.167568);
  EXPECT_DOUBLE_EQ(tb.links[2].inertia(2, 2), 0.034634);
  EXPECT_NEAR(tb.links[1].offset, 5.801469 * kDeg, kExact);
  EXPECT_NEAR(tb.links[3].offset, -1.391795 * kDeg, kExact);
  const Transform& T = tb.arms[0].T_base_joint1;
  EXPECT_DOUBLE_EQ(T.p.x(), 0.205857);
  EXPECT_DOUBLE_EQ(T.p.y(), 0.015531);
  EXPECT_NEAR(std::atan2(T.R(1, 0), T.R(0, 0)), 18.211043 * kDeg, 1e-14);
  // Joint 2 sits at link 1's distal joint, which moved with its calibrated length.
  EXPECT_DOUBLE_EQ(tb.links[1].T_parent_joint.p.x(), 0.382532);
}

TEST(TestbedLoader, TwoArmsAndBranchingTrees) {
  const Testbed two = loadTestbed(test::modelPath("fss_marsman_two_arm.yaml"));
  ASSERT_EQ(two.arms.size(), 2u);
  EXPECT_EQ(two.numJoints(), 8);
  EXPECT_EQ(two.links[4].name, "E");
  EXPECT_EQ(two.links[4].parent, -1);
  // The -x face's frame points along -x: joint 1 of the left arm is at (-0.2, 0).
  EXPECT_NEAR(two.arms[1].T_base_joint1.p.x(), -0.2, 1e-15);
  EXPECT_NEAR(two.arms[1].T_base_joint1.R(0, 0), -1.0, 1e-15);

  const Testbed br = loadTestbed(test::modelPath("fss_marsman_branching.yaml"));
  // File order A B C D E; depth-first keeps it (E is B's second child), then the side arm.
  std::vector<std::string> names;
  for (const auto& L : br.links) names.push_back(L.name);
  EXPECT_EQ(names, (std::vector<std::string>{"A", "B", "C", "D", "E", "S1", "S2"}));
  EXPECT_EQ(br.links[br.linkIndex("E")].parent, br.linkIndex("B"));
  EXPECT_EQ(br.links[br.linkIndex("B")].children, (std::vector<int>{2, 4}));
  EXPECT_TRUE(br.links[br.linkIndex("D")].isLeaf());
  EXPECT_TRUE(br.links[br.linkIndex("E")].isLeaf());
  EXPECT_FALSE(br.links[br.linkIndex("C")].isLeaf());
  const Eigen::Matrix3d& R = br.links[br.linkIndex("E")].T_parent_joint.R;
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 45 * kDeg, 1e-15);
}

TEST(TestbedLoader, BranchReorderedDepthFirst) {
  // A branch listed before the chain continues is still stored depth-first.
  const std::string text = edit(
      nominalText(), "      - {name: C, type: marsman}",
      "      - {name: X, type: marsman, parent: A}\n      - {name: C, type: marsman, parent: B}");
  const Testbed tb = parse(text);
  std::vector<std::string> names;
  for (const auto& L : tb.links) names.push_back(L.name);
  EXPECT_EQ(names, (std::vector<std::string>{"A", "B", "C", "D", "X"}));
  EXPECT_EQ(tb.links[4].parent, 0);
  for (std::size_t i = 0; i < tb.links.size(); ++i) EXPECT_LT(tb.links[i].parent, int(i));
}

class BadTestbed : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadTestbed, RefusedWithItsOwnMessage) {
  const BadCase& c = GetParam();
  const std::string text = edit(nominalText(), c.from, c.to);
  try {
    parse(text);
    FAIL() << "accepted: " << c.label;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(c.message));
    EXPECT_THAT(e.what(), HasSubstr("bad.yaml:"));
    if (c.line > 0) {
      EXPECT_EQ(e.line(), c.line) << e.what();
    }
    EXPECT_GT(e.line(), 0) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(AllKinds, BadTestbed, ::testing::ValuesIn(kBadCases),
                         [](const auto& info) { return std::string(info.param.label); });

TEST(TestbedLoader, SecondArmOnOccupiedFace) {
  const std::string text = nominalText() +
                           "  - name: other\n    face: +x\n    links:\n"
                           "      - {name: Z, type: marsman}\n";
  try {
    parse(text);
    FAIL() << "a second arm on the +x face was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("face +x already carries arm 'arm'"));
    EXPECT_THAT(e.what(), HasSubstr("arms[1].face"));
  }
}

// One link too many between the base and a leaf: refused at load with the limit, not by
// MuJoCo's XML parser later (tests/model/mjcf_test.cpp compiles the deepest accepted chain).
TEST(TestbedLoader, ChainDeeperThanMujocoCanNestIsRefused) {
  std::string text = nominalText();
  std::string chain;
  for (int i = 0; i < 96; ++i)
    chain += "      - {name: L" + std::to_string(i) + ", type: marsman}\n";
  text = text.substr(0, text.find("      - {name: A, type: marsman}")) + chain;
  try {
    parse(text);
    FAIL() << "a 96-link chain was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("key 'arms[0].links[95]': link 'L95' is 96 links from the "
                                    "base; at most 95 are supported"));
    EXPECT_EQ(e.line(), 49 + 95);
  }
}

// A prismatic joint's default armature is a mass [kg]: 0 (no screw lead is modelled), not the
// rotary N^2 J_rotor [kg m^2] a revolute joint gets; a given value is kept as it is.
TEST(TestbedLoader, PrismaticDefaultArmatureIsZeroKg) {
  std::string text = edit(nominalText(), "type: revolute", "type: prismatic");
  text = edit(text, "lower_deg: -90", "lower: -0.05");
  text = edit(text, "upper_deg: 90", "upper: 0.05");
  const Testbed tb = parse(text);
  ASSERT_EQ(tb.links[2].joint, JointType::Prismatic);
  EXPECT_EQ(tb.links[2].armature, 0.0);
  EXPECT_EQ(tb.links[2].lower, -0.05);
  const Testbed rev = parse(nominalText());
  EXPECT_NEAR(rev.links[2].armature, 30.0 * 30.0 * 29000 * 1e-10, kExact);
  const Testbed given =
      parse(edit(text, "{name: C, type: marsman", "{name: C, type: marsman, armature: 0.4"));
  EXPECT_EQ(given.links[2].armature, 0.4);
}

// base_to_joint1 alone places joint 1; keys it leaves out take the face's default mount
// (half the footprint out of the face, height 0) and theta 0.
TEST(TestbedLoader, BaseToJoint1KeysDefaultToTheFacesDefaultMount) {
  const Testbed tb =
      parse(edit(nominalText(), "{x: 0.2, y: 0.0, z: -0.13, theta_deg: 0.0}", "{y: 0.01}"));
  EXPECT_EQ(tb.arms[0].T_base_joint1.p, Eigen::Vector3d(0.16, 0.01, 0.0));
  EXPECT_TRUE(tb.arms[0].T_base_joint1.R.isIdentity(0.0));
}

// Pads keep where they were given, for messages after loading (e.g. the contact model's check).
TEST(TestbedLoader, PadsKnowTheirSource) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_calibrated.yaml"));
  EXPECT_EQ(tb.base.pads[1].source.key, "base.pads[1]");
  EXPECT_EQ(tb.links[0].pad.source.key, "link_types.marsman.pad");
  EXPECT_EQ(tb.links[3].pad.source.key, "arms[0].links[3].pad");
  EXPECT_GT(tb.links[3].pad.source.line, 50);
}

TEST(TestbedLoader, YamlSyntaxErrorNamesLine) {
  try {
    parse("base: {mass: 1\narms: [");
    FAIL();
  } catch (const InputError&) {
    FAIL() << "YAML::Load itself throws before parseTestbed";
  } catch (const YAML::Exception&) {
  }
  test::TempDir dir("syntax");
  test::writeText(dir / "t.yaml", "name: x\nbase: {mass: 1\narms: [\n");
  try {
    loadTestbed(dir / "t.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("YAML syntax error"));
    EXPECT_GT(e.line(), 0);
  }
}

// A message without a line says so by leaving it out, never "file:0:".
TEST(YamlUtil, InputErrorWithoutALine) {
  EXPECT_STREQ(InputError("nope.yaml", 0, "", "cannot open file").what(),
               "nope.yaml: cannot open file");
  EXPECT_STREQ(InputError("a.yaml", 3, "k", "bad").what(), "a.yaml:3: key 'k': bad");
  try {
    loadTestbed("/nonexistent/nope.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/nope.yaml: cannot open file");
  }
}

TEST(YamlUtil, ClosestMatchOnlyForTypos) {
  EXPECT_EQ(closestMatch("masss", {"mass", "inertia"}), "mass");
  EXPECT_EQ(closestMatch("colour", {"mass", "inertia"}), "");
  EXPECT_EQ(closestMatch("table", {"telemetry", "table_tilt"}), "table_tilt");  // a prefix
  // The key without its unit: the one candidate that extends it, before a closer typo (a new
  // user's `direction:` was offered 'duration').
  EXPECT_EQ(closestMatch("direction", {"duration", "direction_deg", "length"}), "direction_deg");
  EXPECT_EQ(closestMatch("speed", {"speed_deg_s", "speed_rad_s"}), "");  // two: ambiguous
  EXPECT_EQ(closestMatch("tab", {"table_a", "table_b"}), "");                  // of two: none
  // Two extend it: none, not a closer typo of another key ('tube' was offered for 'table').
  EXPECT_EQ(closestMatch("table", {"table_tilt", "table_map", "tube"}), "");
  EXPECT_EQ(editDistance("kitten", "sitting"), 3);
}

}  // namespace
}  // namespace fssim
