// Case records carry a checksum of their content; a record cut short, empty or edited by hand is
// set aside (renamed, with a line in logs/set-aside.log) and its case runs again, both when a
// sweep resumes and when it is collected; nothing is used from it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "fssim/sweep/case_run.hpp"
#include "fssim/sweep/engine.hpp"
#include "fssim/sweep/table.hpp"
#include "fssim/util/atomic_file.hpp"
#include "sweep/sweep_fixture.hpp"

namespace fssim::sweep {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const char* kBody =
    "parameters:\n  - {name: m, path: testbed.base.mass, values: [11, 12, 13, 14]}\n"
    "metrics:\n  - {name: y, derived: mass_ratio}\n";
constexpr long kCases = 4;

std::vector<std::string> lines(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

fs::path asideOf(const SweepDir& dir, long i) {
  return dir.caseFile(i).string() + ".set-aside-1";
}

const auto kQuiet = [](long, const std::string&) {};

TEST(CaseRecords, CarryAChecksumOfTheirContent) {
  const test::SweepFiles f("records_sum");
  const SweepSpec s = f.spec(kBody);
  const CaseBuilder b(s);
  CaseRecord r = caseSkeleton(s, b, 1);
  r.status = "ok";
  r.metrics = {0.25};
  const std::string text = caseJson(s, r);
  EXPECT_EQ(recordProblem(text), "");
  auto j = nlohmann::ordered_json::parse(text);
  EXPECT_THAT(j.at("checksum").get<std::string>(), ::testing::MatchesRegex("fnv1a64:[0-9a-f]{16}"));
  // Layout does not matter, content does.
  EXPECT_EQ(recordProblem(j.dump()), "");
  j["metrics"]["y"] = 0.5;
  EXPECT_THAT(recordProblem(j.dump(2)), HasSubstr("does not match its checksum"));
  j.erase("checksum");
  EXPECT_EQ(recordProblem(j.dump(2)), "no checksum");
  EXPECT_EQ(recordProblem(""), "empty");
  EXPECT_THAT(recordProblem(text.substr(0, text.size() / 2)), HasSubstr("not JSON"));
}

TEST(CaseRecords, CutShortEmptyOrEditedRecordsAreSetAsideAndTheirCasesRunAgain) {
  const test::SweepFiles f("records_bad");
  const SweepSpec s = f.spec(kBody);
  const CaseBuilder b(s);
  const SweepDir dir(f.dir() / "out");
  ASSERT_EQ(runWorkerCases(s, b, dir, {0, 1, 2, 3}, kQuiet), 0);
  std::vector<std::string> good;
  for (long i = 0; i < kCases; ++i) good.push_back(readFile(dir.caseFile(i)));

  // A write cut short, an empty file, a metric edited by hand (still valid JSON).
  fssim::test::writeText(dir.caseFile(0), good[0].substr(0, good[0].size() / 2));
  fssim::test::writeText(dir.caseFile(1), "");
  auto edited = nlohmann::ordered_json::parse(good[2]);
  edited["metrics"]["y"] = 0.5;
  fssim::test::writeText(dir.caseFile(2), edited.dump(2) + "\n");

  // Resume: the three are set aside and pending again.
  EXPECT_EQ(dir.pending(kCases), (std::vector<long>{0, 1, 2}));
  for (long i = 0; i < 3; ++i) {
    EXPECT_FALSE(fs::exists(dir.caseFile(i))) << i;
    EXPECT_TRUE(fs::exists(asideOf(dir, i))) << i;
  }
  const auto log = lines(dir.setAsideLog());
  ASSERT_EQ(log.size(), 3u);
  EXPECT_THAT(log[0], HasSubstr("case 0: record cases/000/000000.json not JSON"));
  EXPECT_THAT(log[1], HasSubstr("case 1: record cases/000/000001.json empty"));
  EXPECT_THAT(log[2], HasSubstr("case 2: record cases/000/000002.json its content does not match"));
  EXPECT_THAT(log[2], HasSubstr("set aside as 000002.json.set-aside-1; the case runs again"));

  // The cases run again, to the same bytes; the good one is skipped.
  std::vector<std::string> seen;
  runWorkerCases(s, b, dir, {0, 1, 2, 3},
                 [&](long i, const std::string& st) { seen.push_back(std::to_string(i) + st); });
  EXPECT_EQ(seen, (std::vector<std::string>{"0ok", "1ok", "2ok", "3skipped"}));
  for (long i = 0; i < kCases; ++i) EXPECT_EQ(readFile(dir.caseFile(i)), good[i]) << i;
}

TEST(CaseRecords, CollectSetsABadRecordAsideAsMissing) {
  const test::SweepFiles f("records_collect");
  const SweepSpec s = f.spec(kBody);
  const CaseBuilder b(s);
  const SweepDir dir(f.dir() / "out");
  ASSERT_EQ(runWorkerCases(s, b, dir, {0, 1, 2, 3}, kQuiet), 0);
  const std::string good = readFile(dir.caseFile(3));
  fssim::test::writeText(dir.caseFile(3), good.substr(0, good.size() - 40));
  const Table t = collectTable(s, dir);  // no error: the record is set aside
  EXPECT_EQ(t.ok, 3);
  EXPECT_EQ(t.missing, 1);
  EXPECT_EQ(t.rows[3].status, "missing");
  EXPECT_THAT(t.rows[3].reason, HasSubstr("set aside"));
  EXPECT_EQ(readFile(asideOf(dir, 3)), good.substr(0, good.size() - 40));  // kept, renamed
  EXPECT_EQ(dir.pending(kCases), (std::vector<long>{3}));
}

}  // namespace
}  // namespace fssim::sweep
