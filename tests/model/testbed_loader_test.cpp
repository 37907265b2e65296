// Testbed loader: the shipped files load with the values they state; every kind of bad input is
// refused with its own message naming file, line and key, through the library and the CLI.
#include "fssim/model/testbed_loader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fssim/model/yaml_util.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;
constexpr double kDeg = M_PI / 180.0;
constexpr double kExact = 1e-15;  // values read from text: exact up to the last bit or two

std::string nominalText() { return test::readText(test::modelPath("fss_marsman_nominal.yaml")); }

// Replaces the first occurrence of `from` (which must exist) in `text`.
std::string edit(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test setup: '" << from << "' not in the nominal file";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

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

// One row per kind of bad input: the edit that makes it, and what the message must say.
struct BadCase {
  const char* label;
  const char* from;
  const char* to;
  const char* message;
  int line;  // expected line in the message, 0 = not checked
};

const BadCase kBadCases[] = {
    {"unknown_top_key", "timestep: 0.001", "timestpe: 0.001",
     "key 'timestpe': unknown key (did you mean 'timestep'?)", 7},
    {"unknown_link_key", "    mass: 2.88 ", "    mas: 2.88 ",
     "key 'link_types.marsman.mas': unknown key (did you mean 'mass'?)", 0},
    {"missing_required", "  mass: 12.0                        # [kg]\n", "",
     "missing required key 'mass'", 0},
    {"nonpositive_mass", "mass: 12.0 ", "mass: -1.0 ", "key 'base.mass': must be positive", 10},
    {"not_positive_definite", "inertia: [0.22, 0.22, 0.22]", "inertia: [0.22, -0.22, 0.22]",
     "not positive definite", 11},
    {"triangle_inequality", "inertia: [0.04, 0.04, 0.04]", "inertia: [0.01, 0.01, 0.04]",
     "violates the triangle inequality", 0},
    {"not_symmetric", "inertia: [0.22, 0.22, 0.22]",
     "inertia: [[0.22, 0.01, 0], [0, 0.22, 0], [0, 0, 0.22]]", "not symmetric", 11},
    {"unknown_face", "face: +x", "face: +z", "'+z' is not one of +x, -x, +y, -y", 0},
    {"duplicate_name", "{name: C, type: marsman}", "{name: A, type: marsman}",
     "duplicate name 'A'", 0},
    {"non_finite", "com_height: 0.25", "com_height: .nan", "number must be finite", 13},
    {"unknown_type", "{name: B, type: marsman,", "{name: B, type: marsmen,",
     "unknown link type 'marsmen' (did you mean 'marsman'?)", 0},
    {"unknown_parent", "{name: C, type: marsman}", "{name: C, type: marsman, parent: Q}",
     "parent 'Q' is not an earlier link", 0},
    {"not_a_number", "gravity: 9.80665", "gravity: strong", "expected a number, got 'strong'", 0},
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.label; }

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

TEST(TestbedLoaderCli, BadInputExitsTwoAndWritesNothing) {
  test::TempDir dir("badcli");
  for (const BadCase& c : kBadCases) {
    const auto in = dir / (std::string(c.label) + ".yaml");
    const auto out = dir / (std::string(c.label) + ".xml");
    test::writeText(in, edit(nominalText(), c.from, c.to));
    const auto r = test::runFssim("model '" + in.string() + "' -o '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << c.label << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message)) << c.label;
    EXPECT_THAT(r.output, HasSubstr(in.string() + ":")) << c.label;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.label;
  }
  // A good file over an existing output replaces it; a bad one leaves it untouched.
  const auto out = dir / "keep.xml";
  test::writeText(out, "previous contents");
  const auto bad = dir / "nonpositive_mass.yaml";
  EXPECT_EQ(test::runFssim("model '" + bad.string() + "' -o '" + out.string() + "'").exit_code, 2);
  EXPECT_EQ(test::readText(out), "previous contents");
}

TEST(YamlUtil, ClosestMatchOnlyForTypos) {
  EXPECT_EQ(closestMatch("masss", {"mass", "inertia"}), "mass");
  EXPECT_EQ(closestMatch("colour", {"mass", "inertia"}), "");
  EXPECT_EQ(editDistance("kitten", "sitting"), 3);
}

}  // namespace
}  // namespace fssim
