// `fssim replay` on logs that are not clean (docs/REPLAY.md, "Bad input"): a log of another
// testbed (its links, its Vicon objects, a foreign object in a frame) and host clocks that jump
// (back, forward) are refused naming the file and the record or key; gaps, duplicated and
// reordered datagrams are repaired as documented and still replay to round-off.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fssim/replay/replay.hpp"
#include "fssim/util/error.hpp"
#include "replay/twin_log.hpp"
#include "support/paths.hpp"

namespace fssim::replay {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kViconRoundOff = 1e-12;  // [m, rad] (replay_test.cpp)

ReplayResult replayOf(const lab::LabLog& log, const test::TempDir& dir) {
  lab::writeLabLog(dir.path() / "log", log);
  ReplayOptions opt;
  opt.log_dir = dir.path() / "log";
  return runReplay(opt);
}

// The refusal's message, checked to name `file` (datagrams.csv or manifest.json).
std::string refusal(const lab::LabLog& log, const std::string& file) {
  const test::TempDir dir("replay_bad");
  try {
    replayOf(log, dir);
  } catch (const InputError& e) {
    EXPECT_THAT(e.file(), HasSubstr(file));
    return e.what();
  }
  ADD_FAILURE() << "not refused";
  return "";
}

void expectRoundOff(const ReplayResult& r) {
  for (const auto& [name, v] : r.summary["residuals"].items())
    EXPECT_LE(v["all"]["max_abs"].get<double>(), name[0] == 'q' ? 0.0 : kViconRoundOff) << name;
}

// Index of the n-th record of `stream` (and link, unless -2).
std::size_t nth(const lab::LabLog& log, lab::Stream stream, int n, int link = -2) {
  for (std::size_t i = 0; i < log.records.size(); ++i)
    if (log.records[i].stream == stream && (link == -2 || log.records[i].link == link) && n-- == 0)
      return i;
  return log.records.size();
}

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
  const std::string m = refusal(other, "datagrams.csv");
  EXPECT_THAT(m, HasSubstr(fmt::format(":{}: key 'record {}'", i + 2, i)));
  EXPECT_THAT(m, HasSubstr("Vicon object 'Xase'"));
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
  // Duplicates, right behind the original: telemetry of link B, a Vicon frame.
  for (const auto& [s, k, l] :
       {std::tuple{lab::Stream::Telemetry, 9, 1}, {lab::Stream::Vicon, 40, -2}}) {
    const std::size_t i = nth(log, s, k, l);
    lab::Record copy = log.records[i];
    copy.t_ns += 20'000;
    log.records.insert(log.records.begin() + static_cast<long>(i) + 1, copy);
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
  EXPECT_EQ(r.summary["clocks"]["telemetry_same_tick"].get<long>(), 2);  // the copy, the late one
  EXPECT_EQ(r.summary["dropped"]["vicon_frame_again"].get<long>(), 2);   // the copy, the swapped
  // Every other telemetry datagram compared: the clean log's, minus 5 lost, 1 late.
  const long tel = static_cast<long>(
      std::count_if(clean.records.begin(), clean.records.end(),
                    [](const lab::Record& x) { return x.stream == lab::Stream::Telemetry; }));
  EXPECT_EQ(static_cast<long>(r.joint_rows.size() / r.joint_columns.size()), tel - 6);
}

}  // namespace
}  // namespace fssim::replay
