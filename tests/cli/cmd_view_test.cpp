// `fssim view`: a run folder becomes one self-contained page; a folder that is not a run is bad
// input with nothing written; so is a truncated state.csv (exit 2, file:line:column on stderr).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/paths.hpp"

namespace fssim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(ViewCli, WritesOneSelfContainedPage) {
  test::TempDir dir("view_cli");
  const fs::path run = dir / "run";
  auto r = test::runFssim("run --max-duration 2 --no-render -o '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::runFssim("view '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("201 state rows -> 201 frames"));
  const std::string page = test::readText(run / "view.html");
  EXPECT_THAT(page, HasSubstr("\"format\":\"fssim-view/1\""));
  // Self-contained: the libraries are inlined, nothing is fetched.
  EXPECT_THAT(page, HasSubstr("REVISION=\"111\""));
  EXPECT_EQ(page.find("<script src="), std::string::npos);
  EXPECT_EQ(page.find("<link "), std::string::npos);
  r = test::runFssim("view '" + run.string() + "' -o '" + (dir / "copy.html").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(test::readText(dir / "copy.html"), page);  // same run, same bytes
}

TEST(ViewCli, NotARunIsBadInputAndWritesNothing) {
  test::TempDir dir("view_cli_bad");
  const fs::path out = dir / "page.html";
  auto r = test::runFssim("view '" + dir.path().string() + "' -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not a run folder: no summary.json"));
  EXPECT_FALSE(fs::exists(out));
  r = test::runFssim("view '" + (dir / "nowhere").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not a folder"));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(ViewCli, TruncatedStateIsBadInputAndWritesNothing) {
  test::TempDir dir("view_cli_cut");
  const fs::path run = dir / "run";
  auto r = test::runFssim("run --max-duration 1 --no-render -o '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string s = test::readText(run / "state.csv");
  s.resize(s.size() - 25);
  test::writeText(run / "state.csv", s);
  const auto before = std::distance(fs::directory_iterator(run), fs::directory_iterator());
  r = test::runFssim("view '" + run.string() + "' --serve 0");  // not served either
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("state.csv:102:"));
  EXPECT_THAT(r.output, HasSubstr("truncated"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("wrote")));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("serving")));
  EXPECT_FALSE(fs::exists(run / "view.html"));
  EXPECT_EQ(std::distance(fs::directory_iterator(run), fs::directory_iterator()), before);
}

}  // namespace
}  // namespace fssim
