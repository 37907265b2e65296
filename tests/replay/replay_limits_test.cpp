// `fssim replay` at the limits of its bad-input repairs (docs/REPLAY.md, "Bad input"): a stale or
// corrupt Vicon frame number is dropped, not taken for a renumbering; a command sent twice back
// to back is fed twice; a Vicon pause (a Tracker restart) is accepted, an absurd or offset host
// timestamp refused without sizing the replay from it; a negative host timestamp refused.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>

#include "fssim/replay/replay.hpp"
#include "fssim/util/error.hpp"
#include "replay/replay_checks.hpp"
#include "replay/twin_log.hpp"

namespace fssim::replay {
namespace {

using ::testing::HasSubstr;
using namespace checks;  // NOLINT: replay_checks.hpp

constexpr double kRateTolHz = 0.01;  // the Vicon rate recovered from the arrivals [Hz]

void setFrameNumber(lab::Record& r, uint32_t f) {
  for (int b = 0; b < 4; ++b)
    r.payload[static_cast<std::size_t>(b)] = static_cast<uint8_t>(f >> (8 * b));
}

// One stale datagram (frame 40 re-sent 1 ms after frame 90) became a new frame with stale poses
// and re-based every later frame one index late; one corrupt number (frame 120 + 1000) was
// re-based twice. The next frames do not continue either number: the datagram is dropped.
TEST(ReplayLimits, AStaleOrCorruptViconFrameNumberIsDropped) {
  test::TwinLogSpec spec;
  spec.duration = 2.0;
  const lab::LabLog good = test::makeTwinLog(spec);
  for (const bool stale : {true, false}) {
    SCOPED_TRACE(stale ? "stale frame 40 after 90" : "frame 120 corrupt");
    lab::LabLog log = good;
    std::size_t compared = countOf(good, lab::Stream::Vicon);
    if (stale) {
      const std::size_t at = nth(log, lab::Stream::Vicon, 90);
      lab::Record again = log.records[nth(log, lab::Stream::Vicon, 40)];
      again.t_ns = log.records[at].t_ns + 1'000'000;
      log.records.insert(log.records.begin() + static_cast<long>(at) + 1, again);
    } else {
      setFrameNumber(log.records[nth(log, lab::Stream::Vicon, 120)], 1120);
      --compared;
    }
    const test::TempDir dir("replay_stale");
    const ReplayResult r = replayOf(log, dir);
    expectRoundOff(r);
    EXPECT_EQ(r.summary["clocks"]["vicon"]["renumbered"].get<long>(), 0);
    EXPECT_EQ(r.summary["dropped"]["vicon_frame_again"].get<long>(), 1);
    EXPECT_NEAR(r.summary["clocks"]["vicon"]["rate_hz"].get<double>(), spec.vicon_rate_hz,
                kRateTolHz);
    EXPECT_EQ(r.vicon_rows.size() / r.vicon_columns.size(), compared);
  }
}

// A command sent twice back to back (the same bytes to the same link 2 us apart) was dropped as
// a datagram delivered twice: the firmware takes both, the replay feeds both.
TEST(ReplayLimits, ACommandSentTwiceBackToBackIsFedTwice) {
  test::TwinLogSpec spec;
  spec.duration = 1.0;
  lab::LabLog log = test::makeTwinLog(spec);
  const std::size_t i = nth(log, lab::Stream::Command, 5, 1);
  ASSERT_LT(i, log.records.size());
  lab::Record twice = log.records[i];
  twice.t_ns += 2'000;
  log.records.insert(log.records.begin() + static_cast<long>(i) + 1, twice);
  const test::TempDir dir("replay_cmd_twice");
  const ReplayResult r = replayOf(log, dir);
  EXPECT_EQ(r.summary["dropped"]["duplicates"].get<long>(), 0);
  EXPECT_EQ(r.summary["commands"]["fed"].get<std::size_t>(), countOf(log, lab::Stream::Command));
}

// A 3 s pause of the Vicon stream (300 frames: a Tracker restart, its numbers continued or
// restarted from 0) was refused as a gap beyond 100 periods: accepted, and replays to round-off.
TEST(ReplayLimits, AViconPauseMidLogIsAccepted) {
  test::TwinLogSpec spec;
  spec.duration = 4.0;
  const lab::LabLog good = test::makeTwinLog(spec);
  constexpr int kFrom = 50, kPaused = 300;
  for (const bool restart : {false, true}) {
    SCOPED_TRACE(restart ? "numbers restarted" : "numbers continued");
    lab::LabLog log = good;
    for (int n = 0; n < kPaused; ++n)
      log.records.erase(log.records.begin() +
                        static_cast<long>(nth(log, lab::Stream::Vicon, kFrom)));
    const std::size_t a = nth(log, lab::Stream::Vicon, kFrom);
    uint32_t f = 0;
    for (std::size_t i = a; restart && i < log.records.size(); ++i)
      if (log.records[i].stream == lab::Stream::Vicon) setFrameNumber(log.records[i], f++);
    const test::TempDir dir("replay_pause");
    const ReplayResult r = replayOf(log, dir);
    expectRoundOff(r);
    EXPECT_NEAR(r.summary["clocks"]["vicon"]["rate_hz"].get<double>(), spec.vicon_rate_hz,
                kRateTolHz);
    EXPECT_EQ(r.summary["clocks"]["vicon"]["renumbered"].get<long>(), restart ? 1 : 0);
    EXPECT_EQ(r.vicon_rows.size() / r.vicon_columns.size(), countOf(log, lab::Stream::Vicon));
  }
}

// +1e6 s on a stream's last datagrams, or on the whole Vicon stream, sized the replay from it
// (std::bad_alloc, exit 1): an isolated timestamp is refused at it, a span its datagrams cannot
// support at the last, Vicon frames none of which fall within the links' span at the first.
TEST(ReplayLimits, AnAbsurdOrOffsetHostTimestampIsRefused) {
  test::TwinLogSpec spec;
  spec.duration = 1.0;
  const lab::LabLog good = test::makeTwinLog(spec);
  constexpr int64_t kLateNs = int64_t{1'000'000} * 1'000'000'000;  // 1e6 s
  auto late = [&](lab::Stream stream, int link, int last_n) {      // its last last_n datagrams
    lab::LabLog log = good;
    for (std::size_t j = log.records.size(); j-- > 0 && last_n > 0;)
      if (log.records[j].stream == stream && (link == -2 || log.records[j].link == link)) {
        log.records[j].t_ns += kLateNs;
        --last_n;
      }
    return log;
  };
  expectRefusedAt(late(lab::Stream::Vicon, -2, 1), lastOf(good, lab::Stream::Vicon),
                  "a timestamp is absurd");
  const lab::LabLog tel = late(lab::Stream::Telemetry, 0, 4);
  expectRefusedAt(tel, lastOf(tel, lab::Stream::Telemetry, 0), "per datagram");
  lab::LabLog offset = good;
  for (lab::Record& x : offset.records)
    if (x.stream == lab::Stream::Vicon) x.t_ns += kLateNs;
  expectRefusedAt(offset, nth(offset, lab::Stream::Vicon, 0), "none within the links' span");
}

// A negative host timestamp (INT64_MIN: differences of timestamps overflowed) was read: refused
// by the reader naming datagrams.csv, the line and `t_ns` (exit 2).
TEST(ReplayLimits, ANegativeHostTimestampIsRefused) {
  test::TwinLogSpec spec;
  spec.duration = 1.0;
  const lab::LabLog good = test::makeTwinLog(spec);
  for (const int64_t t : {INT64_MIN, int64_t{-1}}) {
    lab::LabLog log = good;
    const std::size_t i = nth(log, lab::Stream::Vicon, 3);
    log.records[i].t_ns = t;
    EXPECT_THAT(refusal(log, "datagrams.csv"), HasSubstr(fmt::format(":{}: key 't_ns'", i + 2)))
        << t;
  }
}

}  // namespace
}  // namespace fssim::replay
