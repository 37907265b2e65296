#pragma once
// Checks shared by the replay input tests: a log replayed from a temporary folder, a refusal
// naming its file and record, residuals at round-off, records found by stream and link.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "fssim/replay/replay.hpp"
#include "fssim/util/error.hpp"
#include "replay/twin_log.hpp"

namespace fssim::replay::checks {

using fssim::test::TempDir;

inline constexpr double kViconRoundOff = 1e-12;  // [m, rad] (replay_test.cpp)

inline ReplayResult replayOf(const lab::LabLog& log, const TempDir& dir) {
  lab::writeLabLog(dir.path() / "log", log);
  ReplayOptions opt;
  opt.log_dir = dir.path() / "log";
  return runReplay(opt);
}

// The refusal's message, checked to name `file` (datagrams.csv or manifest.json).
inline std::string refusal(const lab::LabLog& log, const std::string& file) {
  const TempDir dir("replay_bad");
  try {
    replayOf(log, dir);
  } catch (const InputError& e) {
    EXPECT_THAT(e.file(), ::testing::HasSubstr(file));
    return e.what();
  }
  ADD_FAILURE() << "not refused";
  return "";
}

// Refused at record `i` of datagrams.csv (its line and key), the message holding `what`.
inline std::string expectRefusedAt(const lab::LabLog& log, std::size_t i, const std::string& what) {
  const std::string m = refusal(log, "datagrams.csv");
  EXPECT_THAT(m, ::testing::HasSubstr(fmt::format(":{}: key 'record {}'", i + 2, i)));
  EXPECT_THAT(m, ::testing::HasSubstr(what));
  return m;
}

inline void expectRoundOff(const ReplayResult& r) {
  for (const auto& [name, v] : r.summary["residuals"].items())
    EXPECT_LE(v["all"]["max_abs"].get<double>(), name[0] == 'q' ? 0.0 : kViconRoundOff) << name;
}

// Index of the n-th record of `stream` (and link, unless -2).
inline std::size_t nth(const lab::LabLog& log, lab::Stream stream, int n, int link = -2) {
  for (std::size_t i = 0; i < log.records.size(); ++i)
    if (log.records[i].stream == stream && (link == -2 || log.records[i].link == link) && n-- == 0)
      return i;
  return log.records.size();
}

// Index of the last record of `stream` (and link, unless -2).
inline std::size_t lastOf(const lab::LabLog& log, lab::Stream stream, int link = -2) {
  for (std::size_t i = log.records.size(); i-- > 0;)
    if (log.records[i].stream == stream && (link == -2 || log.records[i].link == link)) return i;
  return log.records.size();
}

inline std::size_t countOf(const lab::LabLog& log, lab::Stream stream) {
  return static_cast<std::size_t>(
      std::count_if(log.records.begin(), log.records.end(),
                    [&](const lab::Record& x) { return x.stream == stream; }));
}

}  // namespace fssim::replay::checks
