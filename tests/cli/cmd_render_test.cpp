// `fssim render` on a scenario file: simulates and renders the scenario's requests, or renders
// command-line requests from a recorded run without simulating again.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>

#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

// Width and height from a PNG's IHDR chunk.
std::pair<uint32_t, uint32_t> pngSize(const std::filesystem::path& p) {
  const std::string b = test::readText(p);
  EXPECT_GE(b.size(), 24u);
  EXPECT_EQ(b.substr(1, 3), "PNG");
  auto be32 = [&](std::size_t o) {
    return (uint32_t(uint8_t(b[o])) << 24) | (uint32_t(uint8_t(b[o + 1])) << 16) |
           (uint32_t(uint8_t(b[o + 2])) << 8) | uint32_t(uint8_t(b[o + 3]));
  };
  return {be32(16), be32(20)};
}

TEST(RenderCli, ScenarioIsRunThenRenderedAgainFromItsRecording) {
  test::TempDir dir("render_cli");
  const auto run = dir / "run";
  auto r = test::runFssim("render scenarios/default.yaml -o '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The default scenario asks for a top-down still of its end state.
  EXPECT_TRUE(std::filesystem::exists(run / "top_t20.000.png")) << r.output;
  ASSERT_TRUE(std::filesystem::exists(run / "state.csv"));

  const auto again = dir / "again";
  r = test::runFssim("render scenarios/default.yaml --states '" + (run / "state.csv").string() +
                     "' --still 5 --camera oblique --size 200x150 -o '" + again.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto png = again / "still_oblique_t5.000.png";
  ASSERT_TRUE(std::filesystem::exists(png)) << r.output;
  EXPECT_EQ(pngSize(png), (std::pair<uint32_t, uint32_t>{200, 150}));
  EXPECT_FALSE(std::filesystem::exists(again / "state.csv")) << "must not simulate again";
}

TEST(RenderCli, TestbedWithoutStatesIsBadInput) {
  test::TempDir dir("render_cli_bad");
  const auto r = test::runFssim("render models/fss_marsman_nominal.yaml --still 1 -o '" +
                                dir.path().string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--states"));
}

}  // namespace
}  // namespace fssim
