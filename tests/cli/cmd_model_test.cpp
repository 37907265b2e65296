// `fssim model`: bad testbed input exits 2 naming the file, and writes nothing; MJCF stays the
// default format, byte for byte; `--format urdf` writes the URDF export (check_urdf accepts it);
// a bad --format, or a flag of the other format, exits 2 naming the flag.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/urdf.hpp"
#include "model/bad_testbeds.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using test::BadCase;
using test::edit;
using test::kBadCases;
using test::nominalText;
using ::testing::HasSubstr;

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

TEST(ModelCli, MjcfIsTheDefaultFormatAndUnchanged) {
  const std::string committed = test::readText(test::modelPath("fss_marsman_nominal.xml"));
  for (const char* flags : {"", " --format mjcf"}) {
    const auto r = test::runFssim(std::string("model models/fss_marsman_nominal.yaml") + flags);
    EXPECT_EQ(r.exit_code, 0) << flags;
    EXPECT_EQ(r.output, committed) << "flags '" << flags << "'";
  }
}

TEST(ModelCli, UrdfFormatWritesTheExportThatCheckUrdfAccepts) {
  test::TempDir dir("urdfcli");
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_branching.yaml"));
  // Default base (root) to stdout.
  const auto r0 = test::runFssim("model models/fss_marsman_branching.yaml --format urdf");
  EXPECT_EQ(r0.exit_code, 0) << r0.output;
  EXPECT_EQ(r0.output, generateUrdf(tb, {}));
  for (const char* base : {"root", "fixed", "floating", "planar"}) {
    const auto out = dir / (std::string(base) + ".urdf");
    const auto r = test::runFssim("model models/fss_marsman_branching.yaml --format urdf --base " +
                                  std::string(base) + " -o '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("wrote " + out.string() + " (URDF, " + base + " base)"));
    UrdfOptions opt;
    opt.base = parseUrdfBase(base);
    EXPECT_EQ(test::readText(out), generateUrdf(tb, opt)) << base;
    FILE* p = popen(("check_urdf '" + out.string() + "' 2>&1").c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string check;
    char buf[512];
    while (fgets(buf, sizeof buf, p)) check += buf;
    EXPECT_EQ(pclose(p), 0) << check;
    EXPECT_THAT(check, HasSubstr("Successfully Parsed XML")) << base;
  }
}

TEST(ModelCli, BadFormatOrAFlagOfTheOtherFormatExitsTwoNamingTheFlag) {
  test::TempDir dir("urdfbad");
  const auto out = dir / "never.urdf";
  struct Case {
    const char* flags;
    const char* flag;
  };
  const Case cases[] = {
      {"--format sdf", "--format"},
      {"--format urdf --base free", "--base"},
      {"--format urdf --bearing contact", "--bearing"},
      {"--format urdf --timestep 0.002", "--timestep"},
      {"--format urdf --integrator Euler", "--integrator"},
      {"--base planar", "--base"},
      {"--format mjcf --base floating", "--base"},
  };
  for (const Case& c : cases) {
    const auto r = test::runFssim(std::string("model models/fss_marsman_nominal.yaml ") + c.flags +
                                  " -o '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << c.flags << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.flag)) << c.flags;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.flags;
  }
}

TEST(ModelCli, BadTestbedWithUrdfFormatExitsTwoAndWritesNothing) {
  test::TempDir dir("urdfbadtb");
  const BadCase& c = kBadCases[0];
  const auto in = dir / "bad.yaml";
  const auto out = dir / "bad.urdf";
  test::writeText(in, edit(nominalText(), c.from, c.to));
  const auto r =
      test::runFssim("model '" + in.string() + "' --format urdf -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(c.message));
  EXPECT_THAT(r.output, HasSubstr(in.string() + ":"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

// The contact bearing model with a pad off the table: bad input of the testbed file (exit 2),
// naming the file, the pad's key and line; nothing written.
TEST(TestbedLoaderCli, ContactBearingWithAPadOffTheTableExitsTwo) {
  test::TempDir dir("padcli");
  const auto in = dir / "pad.yaml";
  const auto out = dir / "pad.xml";
  test::writeText(in, edit(nominalText(), "pad: {position: [0.195, 0.0, -0.12]",
                           "pad: {position: [0.195, 0.0, -0.10]"));
  const auto r =
      test::runFssim("model '" + in.string() + "' --bearing contact -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(in.string() + ":41: key 'link_types.marsman.pad': pad of link A "
                                                "is 0.02 m above the table"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

// `fssim --version`: the project version, the git revision, MuJoCo's version.
TEST(TestbedLoaderCli, VersionFlag) {
  const auto r = test::runFssim("--version");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::MatchesRegex("fssim [0-9]+\\.[0-9]+\\.[0-9]+ \\(git "
                                                "[^)]+\\), MuJoCo 2\\.2\\.2\n"));
}

}  // namespace
}  // namespace fssim
