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

}  // namespace
}  // namespace fssim
