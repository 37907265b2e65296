// The lab log folder (fssim/lab/lab_log.hpp): what is written is read back exactly (seeded
// random records of every stream, payloads of every size class), the manifest carries the
// layout and provenance, and a folder that breaks the format is refused naming the file, the
// line and the column.
#include "fssim/lab/lab_log.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "fssim/util/atomic_file.hpp"
#include "fssim/util/error.hpp"
#include "fssim/util/provenance.hpp"
#include "support/paths.hpp"

namespace fssim::lab {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path tempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("fssim_lablog_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  return d;
}

LabLog randomLog(uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  LabLog log;
  log.manifest.layout = layoutOf((test::sourceDir() / "models/fss_marsman_nominal.yaml").string());
  log.manifest.source = "test";
  log.manifest.clock = {{"telemetry", "test clock"}};
  log.manifest.extra = {{"note", "seeded"}};
  for (int i = 0; i < n; ++i) {
    Record r;
    r.t_ns = static_cast<int64_t>(rng() >> 1);  // [0, INT64_MAX]: a host clock is not negative
    r.stream = static_cast<Stream>(rng() % 3);
    r.link = r.stream == Stream::Vicon ? -1 : static_cast<int>(rng() % 4);
    r.src = {twin::Ipv4{static_cast<uint32_t>(rng())}, static_cast<int>(rng() % 65536)};
    r.dst = {twin::Ipv4{static_cast<uint32_t>(rng())}, static_cast<int>(rng() % 65536)};
    const std::size_t sizes[] = {0, 4, 16, 155, 1024, 1 + rng() % 3000};
    r.payload.resize(sizes[rng() % 6]);
    for (auto& b : r.payload) b = static_cast<uint8_t>(rng());
    log.records.push_back(std::move(r));
  }
  return log;
}

TEST(LabLog, WhatIsWrittenIsReadBackExactly) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const LabLog log = randomLog(seed, 200);
    const fs::path dir = tempDir("roundtrip");
    writeLabLog(dir, log);
    const LabLog back = readLabLog(dir);
    ASSERT_EQ(back.records.size(), log.records.size());
    for (std::size_t i = 0; i < log.records.size(); ++i) {
      const Record &a = log.records[i], &b = back.records[i];
      EXPECT_EQ(a.t_ns, b.t_ns);
      EXPECT_EQ(a.stream, b.stream);
      EXPECT_EQ(a.link, b.link);
      EXPECT_EQ(a.src, b.src);
      EXPECT_EQ(a.dst, b.dst);
      EXPECT_EQ(a.payload, b.payload);
    }
    const Manifest& m = back.manifest;
    EXPECT_EQ(m.layout.links, (std::vector<std::string>{"A", "B", "C", "D"}));
    EXPECT_EQ(m.layout.vicon_objects, (std::vector<std::string>{"base", "D_ee"}));
    EXPECT_EQ(m.layout.testbed_hash, log.manifest.layout.testbed_hash);
    EXPECT_THAT(m.layout.testbed_hash, ::testing::MatchesRegex("fnv1a64:[0-9a-f]{16}"));
    EXPECT_EQ(m.git_revision, provenance().git_revision);
    EXPECT_EQ(m.clock["telemetry"], "test clock");
    EXPECT_EQ(m.extra["note"], "seeded");
    EXPECT_TRUE(m.checks.contains("links"));  // the writer's checks (log_checks.hpp)
    // Same log, same bytes.
    const std::string first = readFile(dir / kDatagramsFile);
    writeLabLog(dir, log);
    EXPECT_EQ(readFile(dir / kDatagramsFile), first);
  }
}

// The error of reading a log whose datagrams.csv row 0 has `cell` in column `col` (the error
// names column `key`, default `col`).
InputError badCell(const std::string& col, const std::string& cell, const std::string& key = "") {
  LabLog log = randomLog(9, 3);
  log.records[0].stream = Stream::Telemetry;
  log.records[0].link = 1;
  log.records[0].payload = {0xab, 0xcd};
  const fs::path dir = tempDir("bad_" + col);
  writeLabLog(dir, log);
  std::string text = readFile(dir / kDatagramsFile);
  const std::size_t row = text.find('\n') + 1, end = text.find('\n', row);
  std::string line = text.substr(row, end - row);
  const char* cols[] = {"record",   "t_ns",     "stream",   "link", "src_addr",
                        "src_port", "dst_addr", "dst_port", "size", "payload"};
  std::vector<std::string> cells;
  for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
    b = std::min(line.find(',', a), line.size());
    cells.push_back(line.substr(a, b - a));
  }
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (col == cols[i]) cells[i] = cell;
  line.clear();
  for (const auto& c : cells) line += (line.empty() ? "" : ",") + c;
  writeFileAtomic(dir / kDatagramsFile, text.substr(0, row) + line + text.substr(end));
  try {
    readLabLog(dir);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / kDatagramsFile).string());
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.key(), key.empty() ? col : key);
    return e;
  }
  ADD_FAILURE() << col << " = " << cell << " accepted";
  return InputError("", 0, "", "");
}

TEST(LabLog, ABrokenDatagramsFileIsRefusedNamingLineAndColumn) {
  EXPECT_THAT(badCell("payload", "ABCD").message(), HasSubstr("not lowercase hex"));
  EXPECT_THAT(badCell("payload", "abc").message(), HasSubstr("3 hex digits for a size of 2"));
  EXPECT_THAT(badCell("size", "3", "payload").message(), HasSubstr("4 hex digits for a size of 3"));
  EXPECT_THAT(badCell("stream", "tele").message(), HasSubstr("not a stream"));
  EXPECT_THAT(badCell("link", "4").message(), HasSubstr("not an integer in [0, 3]"));
  EXPECT_THAT(badCell("record", "1").message(), HasSubstr("out of order"));
  EXPECT_THAT(badCell("src_addr", "1.2.3").message(), HasSubstr("not an IPv4 address"));
  EXPECT_THAT(badCell("dst_port", "65536").message(), HasSubstr("not an integer"));
  EXPECT_THAT(badCell("t_ns", "1.5e18").message(), HasSubstr("not an integer"));
  EXPECT_THAT(badCell("t_ns", "-1").message(), HasSubstr("not an integer in [0, "));
}

TEST(LabLog, ABrokenManifestIsRefusedNamingTheKey) {
  const fs::path dir = tempDir("manifest");
  writeLabLog(dir, randomLog(3, 2));
  const fs::path m = dir / kManifestFile;
  const std::string good = readFile(m);
  const auto refused = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    t.replace(t.find(from), from.size(), to);
    writeFileAtomic(m, t);
    try {
      readLabLog(dir);
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), m.string());
      return e.key();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refused("\"version\": 1", "\"version\": 2"), "version");
  EXPECT_EQ(refused("fssim-lab-log", "other"), "format");
  // A value of another type, or one beyond int, is refused at its key (not a JSON library's
  // type error, nor an integer wrapped into range).
  EXPECT_EQ(refused("\"fssim-lab-log\"", "7"), "format");
  EXPECT_EQ(refused("\"version\": 1", "\"version\": 4294967297"), "version");
  EXPECT_EQ(refused("\"clock\": {", "\"clock\": 5, \"clock_was\": {"), "clock");
  EXPECT_EQ(refused("\"records\": 2", "\"records\": 3"), "records");
  EXPECT_EQ(refused("\"links\"", "\"linkz\""), "links");
  EXPECT_EQ(refused("{", "["), "");  // not JSON
  fs::remove(m);
  EXPECT_THROW(readLabLog(dir), InputError);
}

}  // namespace
}  // namespace fssim::lab
