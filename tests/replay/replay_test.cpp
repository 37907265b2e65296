// `fssim replay` (fssim/replay/replay.hpp): a log of a twin float written by the C++ side
// (twin_log.hpp) replays to residuals at round-off on the same model, with its clocks estimated
// from the data; another model gives residuals that are not; gaps, duplicated and reordered
// datagrams are repaired as documented (docs/REPLAY.md).
#include "fssim/replay/replay.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "fssim/util/error.hpp"
#include "replay/twin_log.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "support/sanitizer.hpp"

namespace fssim::replay {
namespace {

namespace fs = std::filesystem;
using test::TwinLogSpec;

// The Vicon stream carries mm (x 1e3, then / 1e3 here): a few ulp of the position [m].
constexpr double kViconRoundOff = 1e-12;  // [m, rad]

struct Replayed {
  ReplayResult r;
  lab::LabLog log;
};

Replayed replayOf(const lab::LabLog& log, const test::TempDir& dir, const fs::path& scenario = {}) {
  lab::writeLabLog(dir.path() / "log", log);
  ReplayOptions opt;
  opt.log_dir = dir.path() / "log";
  opt.scenario = scenario;
  return {runReplay(opt), log};
}

long countOf(const lab::LabLog& log, lab::Stream s) {
  return static_cast<long>(std::count_if(log.records.begin(), log.records.end(),
                                         [&](const lab::Record& r) { return r.stream == s; }));
}

double maxAbs(const nlohmann::ordered_json& res, const std::string& q) {
  return res.at(q).at("all").at("max_abs").get<double>();
}

void expectRoundOff(const ReplayResult& r) {
  const auto& res = r.summary["residuals"];
  for (const auto& [name, v] : res.items()) {
    const bool joint = name.rfind("q", 0) == 0;
    // The joints compare the firmware's float32 readings: the same model gives the same bytes.
    EXPECT_LE(v["all"]["max_abs"].get<double>(), joint ? 0.0 : kViconRoundOff) << name;
    EXPECT_GT(v["all"]["n"].get<long>(), 0) << name;
  }
}

TEST(Replay, ATwinFloatReplaysToRoundOffWithItsClocksEstimated) {
  test::MujocoWarningGuard guard;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Under ASan (8x slower) the first case only (it is the first of the three in Release).
  const int cases = test::kAddressSanitizer ? 1 : 3;
  for (int c = 0; c < cases; ++c) {
    TwinLogSpec spec;
    spec.seed = rng();
    spec.speed = 1.0 + 4.0 * u(rng);
    spec.latency_s = 1e-4 + 1e-3 * u(rng);
    spec.vicon_latency_s = 1e-4 + 1e-3 * u(rng);
    spec.jitter_s = 2e-4 * u(rng);
    const double a = 0.5 * u(rng), w = 1.0 + 4.0 * u(rng);
    spec.command = [a, w](int l, double t) { return t < 1.5 ? a * std::sin(w * t + l) : 0.0; };
    const test::TempDir dir("replay");
    const Replayed x = replayOf(test::makeTwinLog(spec), dir);
    SCOPED_TRACE(::testing::Message() << "case " << c << " speed " << spec.speed);
    expectRoundOff(x.r);
    // Every datagram compared: 4 links x 31 ticks, 301 frames.
    EXPECT_EQ(static_cast<long>(x.r.joint_rows.size() / x.r.joint_columns.size()),
              countOf(x.log, lab::Stream::Telemetry));
    EXPECT_EQ(static_cast<long>(x.r.vicon_rows.size() / x.r.vicon_columns.size()),
              countOf(x.log, lab::Stream::Vicon));
    const auto& clk = x.r.summary["clocks"];
    EXPECT_NEAR(clk["speed"].get<double>(), spec.speed, 1e-4 * spec.speed);
    EXPECT_NEAR(clk["vicon"]["rate_hz"].get<double>(), spec.vicon_rate_hz, 0.01);
    // The Vicon stream's latency beyond the links', estimated [ms].
    const double extra_ms = (spec.vicon_latency_s - spec.latency_s) * 1e3;
    EXPECT_NEAR(clk["vicon"]["vs_links_ms"].get<double>(), extra_ms, 0.05);
    // ... and from the motion, to within half a physics step of replay time.
    EXPECT_TRUE(clk["vicon"]["latency_determined"].get<bool>());
    EXPECT_NEAR(clk["vicon"]["latency_vs_links_host_ms"].get<double>(), extra_ms,
                0.5 / spec.speed + 0.05);
    // Uniform jitter of width J: RMS J / sqrt(12) about its mean.
    EXPECT_NEAR(clk["links"][0]["jitter_rms_ms"].get<double>(), spec.jitter_s * 1e3 / 3.4641,
                0.3 * spec.jitter_s * 1e3 + 1e-6);
    EXPECT_EQ(x.r.summary["commands"]["fed"].get<long>(), countOf(x.log, lab::Stream::Command));
    const auto& seg = x.r.summary["segments"];
    // Maneuvering first; the end may still be (a joint settling near kMovingRate until then).
    ASSERT_GE(seg.size(), 1u);
    EXPECT_EQ(seg[0]["kind"], "maneuvering");
  }
}

// The segment labels flickered every 1-3 ms while a joint settled near kMovingRate: a coast
// begins only after kSettleS without a command or a moving joint, so no segment but the last is
// shorter than that (the random floats of the test above, which stop and settle).
TEST(Replay, SegmentsDoNotFlickerWhileAJointSettles) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int c = 0; c < 3; ++c) {
    TwinLogSpec spec;
    spec.seed = rng();
    spec.duration = 2.0;
    const double a = 0.2 + 0.5 * u(rng), w = 1.0 + 4.0 * u(rng), stop = 0.5 + u(rng);
    spec.command = [a, w, stop](int l, double t) {
      return t < stop ? a * std::sin(w * t + l) : 0.0;
    };
    const test::TempDir dir("replay_segments");
    const Replayed x = replayOf(test::makeTwinLog(spec), dir);
    const auto& seg = x.r.summary["segments"];
    SCOPED_TRACE(seg.dump());
    for (std::size_t i = 0; i + 1 < seg.size(); ++i)
      EXPECT_GE(seg[i]["to_s"].get<double>() - seg[i]["from_s"].get<double>(), kSettleS - 1e-9);
  }
}

// The residuals measure the model: the calibrated testbed's arm differs from the nominal one.
TEST(Replay, AnotherModelLeavesResidualsBeyondRoundOff) {
  const test::TempDir dir("replay_model");
  TwinLogSpec spec;
  const Replayed same = replayOf(test::makeTwinLog(spec), dir);
  expectRoundOff(same.r);
  spec.testbed = "models/fss_marsman_calibrated.yaml";
  lab::LabLog log = test::makeTwinLog(spec);
  log.manifest.layout =
      lab::layoutOf((test::sourceDir() / "models/fss_marsman_nominal.yaml").string());
  const test::TempDir dir2("replay_model2");
  const Replayed other = replayOf(log, dir2);
  const auto& res = other.r.summary["residuals"];
  EXPECT_GT(maxAbs(res, "D_ee_x") + maxAbs(res, "D_ee_y"), 1e-4);
  EXPECT_GT(maxAbs(res, "base_yaw"), 1e-6);
}

}  // namespace
}  // namespace fssim::replay
