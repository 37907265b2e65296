// `fssim replay` on logs that are not clean (docs/REPLAY.md, "Bad input"): a log of another
// testbed (its links, its Vicon objects, a foreign object in a frame, a testbed file of another
// hash), host clocks that jump (back, forward), a gap far beyond a stream's rate (an absurd
// timestamp) and a relabelled row are refused naming the file and the record or key; gaps,
// duplicated (also every datagram twice) and reordered datagrams and a Vicon frame numbering
// that jumps are repaired as documented and still replay to round-off; a command at a
// telemetry's arrival goes to the next tick; a lag beyond its search is not determined.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "fssim/replay/replay.hpp"
#include "fssim/util/error.hpp"
#include "replay/replay_checks.hpp"
#include "replay/twin_log.hpp"
#include "support/paths.hpp"

namespace fssim::replay {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace checks;  // NOLINT: replay_checks.hpp

TEST(ReplayInput, ALogOfAnotherTestbedIsRefused) {
  test::TwinLogSpec spec;
  spec.duration = 1.0;
  const lab::LabLog good = test::makeTwinLog(spec);
  {  // A float of the two-arm testbed replayed as the nominal scenario: its links differ.
    test::TwinLogSpec two = spec;
    two.testbed = "models/fss_marsman_two_arm.yaml";
    two.command = [](int, double) { return NAN; };
    const test::TempDir dir("replay_two");
    lab::writeLabLog(dir.path() / "log", test::makeTwinLog(two));
    ReplayOptions opt;
    opt.log_dir = dir.path() / "log";
    opt.scenario = test::sourceDir() / "scenarios/default.yaml";
    try {
      runReplay(opt);
      ADD_FAILURE() << "not refused";
    } catch (const InputError& e) {
      EXPECT_THAT(e.file(), HasSubstr("manifest.json"));
      EXPECT_THAT(e.what(), HasSubstr("key 'links'"));
      EXPECT_THAT(e.what(), HasSubstr("a log of another testbed"));
    }
  }
  lab::LabLog other = good;
  // A frame naming an object the testbed does not stream: its record and line.
  other = good;
  const std::size_t i = nth(other, lab::Stream::Vicon, 7);
  other.records[i].payload[8] = 'X';  // "base" -> "Xase"
  expectRefusedAt(other, i, "Vicon object 'Xase'");
}

TEST(ReplayInput, AHostClockThatJumpsIsRefusedAtTheRecord) {
  test::TwinLogSpec spec;
  spec.duration = 2.0;
  const lab::LabLog good = test::makeTwinLog(spec);
  for (const double jump_s : {-0.5, 0.3, 0.025}) {
    lab::LabLog log = good;
    const std::size_t at = log.records.size() / 2;
    for (std::size_t i = at; i < log.records.size(); ++i)
      log.records[i].t_ns += static_cast<int64_t>(jump_s * 1e9);
    const std::string m = refusal(log, "datagrams.csv");
    SCOPED_TRACE(m);
    EXPECT_THAT(m, HasSubstr("the host clock jumped"));
    // Named at the jump: the first record after it (back), or the frame after it (forward).
    const std::size_t named = std::stoul(m.substr(m.find("key 'record ") + 12));
    EXPECT_GE(named, at);
    EXPECT_LT(named, at + 12);
  }
}

TEST(ReplayInput, GapsDuplicatesAndReorderedDatagramsAreRepaired) {
  test::TwinLogSpec spec;
  spec.duration = 2.0;
  lab::LabLog log = test::makeTwinLog(spec);
  const lab::LabLog clean = log;
  auto drop = [&](std::size_t i) { log.records.erase(log.records.begin() + static_cast<long>(i)); };
  // Gaps: five telemetry datagrams of link C in a row, twenty Vicon frames.
  for (int n = 0; n < 5; ++n) drop(nth(log, lab::Stream::Telemetry, 6, 2));
  for (int n = 0; n < 20; ++n) drop(nth(log, lab::Stream::Vicon, 90));
  // Duplicates, right behind the original: telemetry of link B, a Vicon frame; each once as an
  // exact copy 20 us later (delivered twice: kDuplicateNs), once 2 ms later (sent twice).
  for (const auto& [s, k, l] :
       {std::tuple{lab::Stream::Telemetry, 9, 1}, {lab::Stream::Vicon, 40, -2}}) {
    const std::size_t i = nth(log, s, k, l);
    for (const int64_t after : {int64_t{2'000'000}, int64_t{20'000}}) {
      lab::Record copy = log.records[i];
      copy.t_ns += after;
      log.records.insert(log.records.begin() + static_cast<long>(i) + 1, copy);
    }
  }
  // Reordered: link A's telemetry of tick 12 held back until just after tick 13's; two Vicon
  // frames swapped (their arrival times as recorded).
  const std::size_t a12 = nth(log, lab::Stream::Telemetry, 12, 0),
                    a13 = nth(log, lab::Stream::Telemetry, 13, 0);
  lab::Record late = log.records[a12];
  late.t_ns = log.records[a13].t_ns + 30'000;
  log.records.insert(log.records.begin() + static_cast<long>(a13) + 1, late);
  log.records.erase(log.records.begin() + static_cast<long>(a12));
  const std::size_t v = nth(log, lab::Stream::Vicon, 120);
  const std::size_t w = nth(log, lab::Stream::Vicon, 121);
  std::swap(log.records[v].payload, log.records[w].payload);
  const test::TempDir dir("replay_repair");
  const ReplayResult r = replayOf(log, dir);
  expectRoundOff(r);
  EXPECT_EQ(r.summary["dropped"]["duplicates"].get<long>(), 2);          // the exact copies
  EXPECT_EQ(r.summary["clocks"]["telemetry_same_tick"].get<long>(), 2);  // the copy, the late one
  EXPECT_EQ(r.summary["dropped"]["vicon_frame_again"].get<long>(), 2);   // the copy, the swapped
  // Every other telemetry datagram compared: the clean log's, minus 5 lost, 1 late.
  const long tel = static_cast<long>(
      std::count_if(clean.records.begin(), clean.records.end(),
                    [](const lab::Record& x) { return x.stream == lab::Stream::Telemetry; }));
  EXPECT_EQ(static_cast<long>(r.joint_rows.size() / r.joint_columns.size()), tel - 6);
}

// One absurd timestamp at a stream's end lengthened the replay to it (+1e6 s: std::bad_alloc,
// exit 1): a gap beyond kMaxGapPeriods of the stream's period with fewer than 3 datagrams after
// it is refused at the record after it (a pause followed by data: replay_limits_test.cpp).
TEST(ReplayInput, AGapFarBeyondAStreamsRateIsRefused) {
  test::TwinLogSpec spec;
  spec.duration = 1.0;
  const lab::LabLog good = test::makeTwinLog(spec);
  for (const auto& [stream, link, late_s] : {std::tuple{lab::Stream::Telemetry, 2, 1000.0},
                                             {lab::Stream::Telemetry, 0, 1e6},
                                             {lab::Stream::Vicon, -2, 1000.0}}) {
    lab::LabLog log = good;
    const std::size_t i = lastOf(log, stream, link);
    log.records[i].t_ns += static_cast<int64_t>(late_s * 1e9);
    expectRefusedAt(log, i, "the host clock jumped, or a timestamp is absurd");
  }
}

// A Vicon frame number that jumped skewed the Vicon clock fit (the frames after a single corrupt
// number were dropped as older; a renumbering near the end bent the line): a jump against the
// arrivals is a gap, the count continues by the arrivals, and the residuals stay at round-off.
TEST(ReplayInput, AViconFrameNumberThatJumpsIsRebasedOnTheArrivals) {
  test::TwinLogSpec spec;
  spec.duration = 2.0;
  const lab::LabLog good = test::makeTwinLog(spec);
  // (first frame, frames, by): the rest renumbered from the middle; from 5 frames before the
  // end (fewer than a clock-jump window); a restart from 0 (back). One corrupt or stale number:
  // replay_limits_test.cpp.
  for (const auto& [from, count, by] :
       {std::tuple{100, 1000, 1000}, {196, 1000, 1000}, {150, 1000, -150}}) {
    SCOPED_TRACE(::testing::Message() << "from " << from << " by " << by);
    lab::LabLog log = good;
    for (int n = from; n < from + count && n < 201; ++n) {
      auto& p = log.records[nth(log, lab::Stream::Vicon, n)].payload;
      const uint32_t f = static_cast<uint32_t>(n + by);
      for (int b = 0; b < 4; ++b)
        p[static_cast<std::size_t>(b)] = static_cast<uint8_t>(f >> (8 * b));
    }
    const test::TempDir dir("replay_renumber");
    const ReplayResult r = replayOf(log, dir);
    expectRoundOff(r);
    EXPECT_NEAR(r.summary["clocks"]["vicon"]["rate_hz"].get<double>(), spec.vicon_rate_hz, 0.01);
    EXPECT_EQ(r.summary["clocks"]["vicon"]["renumbered"].get<long>(), 1);
    EXPECT_EQ(r.vicon_rows.size() / r.vicon_columns.size(), countOf(log, lab::Stream::Vicon));
  }
}

// The link column was not checked against the addresses: a relabelled row was compared as
// another link's. Telemetry of link C labelled B, a command to D labelled A: refused at the row.
TEST(ReplayInput, ARowWhoseLinkIsNotItsEndpointsIsRefused) {
  test::TwinLogSpec spec;
  spec.duration = 1.0;
  const lab::LabLog good = test::makeTwinLog(spec);
  for (const auto& [stream, n, from, to] :
       {std::tuple{lab::Stream::Telemetry, 4, 2, 1}, {lab::Stream::Command, 3, 3, 0}}) {
    lab::LabLog log = good;
    const std::size_t i = nth(log, stream, n, from);
    ASSERT_LT(i, log.records.size());
    log.records[i].link = to;
    const std::string m = expectRefusedAt(log, i, fmt::format("is link {}'s", from));
    EXPECT_THAT(m, HasSubstr("a relabelled row"));
  }
}

// Every datagram delivered twice (a mirrored switch port, 1 us apart) was refused as a clock
// step of 0.001 ms: the exact copies are dropped and counted, the float replays to round-off.
TEST(ReplayInput, EveryDatagramDeliveredTwiceIsRepaired) {
  test::TwinLogSpec spec;
  spec.duration = 1.0;
  const lab::LabLog good = test::makeTwinLog(spec);
  lab::LabLog log = good;
  log.records.clear();
  for (const lab::Record& x : good.records) {
    log.records.push_back(x);
    log.records.push_back(x);
    log.records.back().t_ns += 1'000;
  }
  const test::TempDir dir("replay_twice");
  const ReplayResult r = replayOf(log, dir);
  expectRoundOff(r);
  EXPECT_EQ(r.summary["dropped"]["duplicates"].get<std::size_t>(), good.records.size());
  EXPECT_EQ(r.joint_rows.size() / r.joint_columns.size(), countOf(good, lab::Stream::Telemetry));
  EXPECT_EQ(r.summary["commands"]["fed"].get<std::size_t>(), countOf(good, lab::Stream::Command));
}

// A command stamped at the very arrival of its link's telemetry (a reply to it; a capture's us
// timestamps tie) went to that tick (lower_bound): it belongs to the next, and replays to 0.
TEST(ReplayInput, ACommandStampedAtATelemetryArrivalGoesToTheNextTick) {
  test::TwinLogSpec spec;
  spec.duration = 1.5;
  // On every other tick only: a command one tick early would find the firmware's buffer empty.
  spec.command = [](int l, double t) {
    return l == 1 && std::lround(10.0 * t) % 2 == 0 && t < 1.3 ? 0.1 + 0.3 * std::sin(3.0 * t)
                                                               : NAN;
  };
  lab::LabLog log = test::makeTwinLog(spec);
  // Each command was sent half a period before the tick that took it: stamp it at the arrival
  // of the telemetry of the tick before (the last before it).
  long moved = 0;
  for (lab::Record& c : log.records) {
    if (c.stream != lab::Stream::Command) continue;
    const lab::Record* before = nullptr;
    for (const lab::Record& t : log.records)
      if (t.stream == lab::Stream::Telemetry && t.link == c.link && t.t_ns < c.t_ns) before = &t;
    if (!before) continue;
    c.t_ns = before->t_ns;
    ++moved;
  }
  ASSERT_GE(moved, 5);
  const test::TempDir dir("replay_reply");
  expectRoundOff(replayOf(log, dir));
}

// A command after the replay's last step was not counted, and `taken` counted the firmware's
// refusals too: one sent to link B after the float's end is `after_end`, the others taken.
TEST(ReplayInput, CommandsAfterTheEndAreCountedAndTakenIsTakenOnly) {
  test::TwinLogSpec spec;
  spec.duration = 1.0;
  lab::LabLog log = test::makeTwinLog(spec);
  const std::size_t c = nth(log, lab::Stream::Command, 0, 1);
  lab::Record late = log.records[c];
  late.t_ns = log.records[lastOf(log, lab::Stream::Telemetry, 1)].t_ns + 300'000'000;
  log.records.push_back(late);
  const test::TempDir dir("replay_after_end");
  const ReplayResult r = replayOf(log, dir);
  const auto& n = r.summary["commands"];
  EXPECT_EQ(n["after_end"].get<std::size_t>(), 1u);
  EXPECT_EQ(n["fed"].get<std::size_t>(), countOf(log, lab::Stream::Command) - 1);
  EXPECT_EQ(n["refused"].get<long>(), 0);
  EXPECT_EQ(n["taken"], n["fed"]);
}

// A lag or drift at the edge of its search was reported determined: Vicon 0.25 s later than
// the links (the search spans a firmware period, 0.1 s), or its latency growing by 1 % (beyond
// the drifts searched): `latency_determined` false, `latency_at_search_edge` true.
TEST(ReplayInput, ALagOrDriftAtTheEdgeOfItsSearchIsNotDetermined) {
  for (const auto& [latency_s, growth] : {std::pair{0.25, 0.0}, {2e-4, 0.01}}) {
    test::TwinLogSpec spec;
    spec.duration = 2.0;
    spec.vicon_latency_s = latency_s;
    spec.vicon_latency_growth = growth;
    spec.command = [](int l, double t) { return l == 1 && t < 1.8 ? 0.4 : NAN; };
    const test::TempDir dir("replay_edge");
    const ReplayResult r = replayOf(test::makeTwinLog(spec), dir);
    const auto& v = r.summary["clocks"]["vicon"];
    SCOPED_TRACE(v.dump());
    EXPECT_FALSE(v["latency_determined"].get<bool>());
    EXPECT_TRUE(v["latency_at_search_edge"].get<bool>());
  }
}

// The testbed file was not checked against the manifest's hash, and a relative one was looked
// up in the current folder first: a log folder's own copy of its testbed (a lab's edited file,
// under the shipped name) is the one replayed, and recorded; a file of another hash is refused.
TEST(ReplayInput, TheManifestsTestbedIsTheLogFoldersAndOfItsHash) {
  test::TwinLogSpec spec;
  spec.duration = 0.5;
  lab::LabLog log = test::makeTwinLog(spec);
  const test::TempDir dir("replay_testbed");
  const fs::path copy = dir.path() / "log/models/fss_marsman_nominal.yaml";
  fs::create_directories(copy.parent_path());
  fs::copy_file(test::sourceDir() / spec.testbed, copy);
  { std::ofstream(copy, std::ios::app) << "# the lab's copy\n"; }
  log.manifest.layout.testbed = "models/fss_marsman_nominal.yaml";  // relative, as given
  log.manifest.layout.testbed_hash = lab::fileHash(copy);
  ReplayOptions opt;
  opt.log_dir = dir.path() / "log";
  lab::writeLabLog(opt.log_dir, log);
  const ReplayResult r = runReplay(opt);
  EXPECT_EQ(fs::path(r.summary["testbed"].get<std::string>()), copy);
  EXPECT_EQ(r.summary["testbed_hash"], log.manifest.layout.testbed_hash);
  expectRoundOff(r);
  fs::remove(copy);  // now the shipped file, whose hash is not the log's
  try {
    runReplay(opt);
    ADD_FAILURE() << "not refused";
  } catch (const InputError& e) {
    EXPECT_THAT(e.file(), HasSubstr("manifest.json"));
    EXPECT_THAT(e.what(), HasSubstr("key 'testbed_hash'"));
  }
}

}  // namespace
}  // namespace fssim::replay
