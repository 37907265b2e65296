// `fssim model`: bad testbed input exits 2 naming the file, and writes nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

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
