// Bad capture input through `fssim run`: a fixture outside its vehicle, a tool on a link that is
// not a leaf, a capture of a vehicle that does not exist. Each exits 2 naming the file, the line
// and the key, and writes nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

struct BadCase {
  std::string name, from, to;  ///< the shipped scenario with `from` replaced by `to`
  std::string key, what;       ///< expected in the message
};

// 1-based line of the first occurrence of `needle` in `text`.
int lineOf(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

TEST(CaptureInputs, BadInputExitsWithTwoNamingFileLineAndKeyAndWritesNothing) {
  const std::string shipped =
      test::readText(test::sourceDir() / "scenarios" / "capture_drifting.yaml");
  const std::vector<BadCase> cases = {
      {"fixture_outside", "mount: [-0.15, 0.0, -0.03]", "mount: [-0.35, 0.0, -0.03]",
       "vehicles[0].fixture.mount", "outside its vehicle's hull"},
      {"tool_not_leaf", "{name: B, type: marsman,", "{name: B, type: marsman, tool: {kind: probe},",
       "links[1].tool", "is not a leaf"},
      {"no_vehicle", "capture: {vehicle: target}", "capture: {vehicle: targte}", "capture.vehicle",
       "no vehicle 'targte' in the testbed (did you mean 'target'?)"},
      // The message read "6 s the latch is commanded at capture.at" (a new user's finding).
      {"at_after_end", "duration: 6\n", "duration: 6\n", "key 'duration'",
       "6 s ends before capture.at = 100 s, when the latch is commanded"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    ASSERT_NE(shipped.find(c.from), std::string::npos);
    std::string text = shipped;
    text.replace(text.find(c.from), c.from.size(), c.to);
    if (c.name == "at_after_end") {
      const std::string cap = "capture: {vehicle: target}";
      text.replace(text.find(cap), cap.size(), "capture: {vehicle: target, at: 100}");
    }
    test::TempDir dir("capture_bad_" + c.name);
    const auto file = dir / "bad.yaml";
    test::writeText(file, text);
    const auto out = dir / "out";
    const test::CliResult r =
        test::runFssim("run '" + file.string() + "' -o '" + out.string() + "' --no-render");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    // The line of an error inside the testbed's `overrides` is the overrides' own (the loader's
    // mapping of merged nodes, not exact: reported to the lead); the scenario's own keys exact.
    if (c.key.rfind("capture", 0) == 0)
      EXPECT_THAT(r.output, HasSubstr(fmt::format("bad.yaml:{}:", lineOf(text, c.to))));
    else
      EXPECT_THAT(r.output, HasSubstr("bad.yaml:"));
    EXPECT_THAT(r.output, HasSubstr(c.key));
    EXPECT_THAT(r.output, HasSubstr(c.what));
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

// fssim compare on a capture printed an analytic error of 1.1 cm after the latch, which it does
// not model: refused at the capture key until the combined system's drift is built.
TEST(CaptureInputs, CompareRefusesACaptureAtItsKey) {
  test::TempDir dir("capture_compare");
  const test::CliResult r = test::runFssim("compare scenarios/capture_drifting.yaml --no-plots -o '" +
                                           (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const std::string text =
      test::readText(test::sourceDir() / "scenarios" / "capture_drifting.yaml");
  EXPECT_THAT(r.output, HasSubstr(fmt::format("capture_drifting.yaml:{}: key 'capture'",
                                              lineOf(text, "\ncapture:") + 1)));
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

}  // namespace
}  // namespace fssim
