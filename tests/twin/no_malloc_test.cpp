// The twin's step does no heap allocation: commands in through the emulated network, devices,
// recording, telemetry and motion capture out.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>

#include "fssim/sections/builtin_sections.hpp"
#include "support/malloc_counter.hpp"
#include "support/mujoco_guard.hpp"
#include "support/sanitizer.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"

namespace fssim {
namespace {

// `steps` twin steps with traffic: every link a command at k % 100 == 50, a 3-byte datagram to
// link 1 at 60; `after` runs after each step. A template, not a std::function: nothing is
// allocated while allocations are counted.
template <class After>
void drive(twin::Twin& tw, const twin::UdpSocket& client, int steps, After after) {
  for (int k = 0; k < steps; ++k) {
    if (k % 100 == 50)
      for (int i = 0; i < 4; ++i) test::sendCommand(client, tw.linkEndpoint(i), 0.01f * i);
    if (k % 100 == 60) client.sendTo(tw.linkEndpoint(1), std::array<uint8_t, 3>{1, 2, 3});
    tw.serviceNetwork();
    tw.step();
    after();
  }
}

TEST(TwinNoMalloc, StepsWithTrafficAndFaultsAllocateNothing) {
  test::MujocoWarningGuard guard;
  const auto s = std::make_shared<const Scenario>(
      loadScenario(test::sourceDir() / "scenarios" / "default.yaml"));
  Simulation sim(s);  // with its plan: plan commands and UDP commands share the buffers
  twin::TwinOptions to;
  to.config.lockstep = true;
  to.config.faults.commands.reorder = 0.2;
  to.config.faults.commands.delay = 0.05;
  to.config.faults.telemetry.loss = 0.1;
  to.config.faults.telemetry.duplicate = 0.1;
  to.config.faults.telemetry.jitter = 0.02;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  long observed = 0;  // the live-feed hook is called once per step, allocating nothing
  double t_seen = -1.0;
  tw->setStepObserver([&](const Simulation& s_) {
    ++observed;
    t_seen = s_.time();
  });
  const twin::UdpSocket client = twin::UdpSocket::bound({block.ground, 0}, "test client");
  const auto run = [&](int steps) { drive(*tw, client, steps, [] {}); };
  run(500);  // warm-up
  test::startCountingAllocations();
  run(3000);
  const long allocations = test::stopCountingAllocations();
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(observed, 3500);
  EXPECT_EQ(t_seen, sim.time());
  EXPECT_GT(tw->counters().commands_in, 100);
  EXPECT_GT(tw->counters().telemetry_out, 100);
  EXPECT_GT(tw->counters().vicon_out, 300);
  EXPECT_GT(tw->counters().commands_bad, 30);
}

}  // namespace
}  // namespace fssim

namespace fssim {
namespace {

// Steps counted in the streaming test: to t = 19.5 s, through default.yaml's capture at the end
// of the first D move (a capture's record is sized at the start and filled in place),
// fewer under ASan (about 8x slower).
constexpr int kStreamSteps = test::kAddressSanitizer ? 3000 : 18500;

// Issue 26 item 3: the twin kept every row and every received datagram's record in memory
// for the whole run. Streaming (TwinOptions::record_dir), it keeps only the open ends of its
// logs: over 18.5 s of steps (a row per step) with command traffic, bad datagrams and telemetry
// faults it allocates nothing (the rows go to the files through fixed buffers), the open windows
// stay within their capacities and far below the records written, and the files grow as it goes.
TEST(TwinNoMalloc, AStreamingTwinRecordsInBoundedMemory) {
  test::MujocoWarningGuard guard;
  test::TempDir dir("twin_stream_bound");
  const auto s = std::make_shared<const Scenario>(
      loadScenario(test::sourceDir() / "scenarios" / "default.yaml"));
  Simulation sim(s);
  twin::TwinOptions to;
  to.config.lockstep = true;
  to.config.faults.commands.delay = 0.05;
  to.config.faults.telemetry.loss = 0.1;
  to.config.faults.telemetry.duplicate = 0.1;
  to.config.faults.telemetry.jitter = 0.02;
  to.state_every = 1;  // a row per step: 1 kHz of rows
  to.record_dir = dir / "rec";
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  const twin::UdpSocket client = twin::UdpSocket::bound({block.ground, 0}, "test client");
  const twin::TwinRecorder& rec = tw->recorder();
  std::size_t max_tel = 0, max_cmd = 0;
  const auto run = [&](int steps) {
    drive(*tw, client, steps, [&] {
      max_tel = std::max(max_tel, rec.runRecorder().openTelemetry());
      max_cmd = std::max(max_cmd, rec.openCommands());
    });
  };
  tw->startRecording();
  run(1000);  // warm-up
  const auto size = [&](const char* f) { return std::filesystem::file_size(dir / "rec" / f); };
  const auto state0 = size("state.csv");
  test::startCountingAllocations();
  run(kStreamSteps);
  const long allocations = test::stopCountingAllocations();
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(rec.streamError().empty()) << rec.streamError();
  EXPECT_LE(max_tel, rec.runRecorder().telemetryWindow());
  EXPECT_LT(max_tel, 200u);  // 4 links at 10 Hz over the 1.02 s horizon, and the margin
  // Commands in flight (50 ms) or waiting in the firmware's buffer, and those after them.
  EXPECT_LE(max_cmd, 200u);
  EXPECT_GT(tw->counters().commands_in, kStreamSteps / 25);
  EXPECT_GT(size("state.csv"), state0 + kStreamSteps * std::uintmax_t{400});  // rows streamed
  EXPECT_TRUE(rec.commands().empty());             // nothing kept per datagram
  EXPECT_TRUE(rec.result().state.values.empty());  // nor per row
  EXPECT_TRUE(rec.result().telemetry.empty());
  // t = 0 before counting, then the first D move's end inside it (none under ASan's shorter
  // span; the second waits for rest beyond the counted span).
  EXPECT_EQ(rec.result().captures.size(), test::kAddressSanitizer ? 1u : 2u);
}

// The streamed files of a twin are the bytes the in-memory twin writes at its stop (the same
// recorder, the same rows), with telemetry faults making records wait for their acceptance.
TEST(TwinStreaming, TheStreamedRecordingIsTheInMemoryOne) {
  test::MujocoWarningGuard guard;
  test::TempDir dir("twin_stream_same");
  const auto s = std::make_shared<const Scenario>(
      loadScenario(test::sourceDir() / "scenarios" / "default.yaml"));
  std::vector<std::string> texts[2];
  for (int streaming = 0; streaming < 2; ++streaming) {
    Simulation sim(s);
    twin::TwinOptions to;
    to.config.speed = 50.0;  // real time x50: 3 s in 60 ms
    to.config.duration = 3.0;
    to.config.faults.telemetry.loss = 0.2;
    to.config.faults.telemetry.delay = 0.03;
    to.config.faults.telemetry.jitter = 0.2;
    const std::filesystem::path out = dir / (streaming ? "stream" : "memory");
    if (streaming) to.record_dir = out;
    test::LoopbackBlock block;
    auto tw = test::makeTwin(sim, to, block);
    tw->run();
    tw->write(out);
    EXPECT_FALSE(std::filesystem::exists(out / "INCOMPLETE"));
    for (const char* f : {"state.csv", "telemetry.csv", "captures.csv", "summary.json"})
      texts[streaming].push_back(test::readText(out / f));
  }
  for (std::size_t i = 0; i < texts[0].size(); ++i) EXPECT_TRUE(texts[0][i] == texts[1][i]) << i;
  EXPECT_THAT(texts[1][1], ::testing::HasSubstr(",0,\n"));  // records never accepted
}

}  // namespace
}  // namespace fssim
