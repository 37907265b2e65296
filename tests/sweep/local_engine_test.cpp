// The local engine's driver with stand-in workers (shell scripts speaking the worker protocol):
// a worker that dies running a case gets that case recorded as crashed and is replaced; one
// that does not start stops the sweep; cases run in-process skip those with a record.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "fssim/sweep/case_run.hpp"
#include "fssim/sweep/engine.hpp"
#include "fssim/util/atomic_file.hpp"
#include "sweep/sweep_fixture.hpp"

namespace fssim::sweep {
namespace {

using ::testing::HasSubstr;

std::filesystem::path script(const test::SweepFiles& f, const std::string& name,
                             const std::string& body) {
  const auto p = f.dir() / name;
  fssim::test::writeText(p, "#!/bin/sh\n" + body);
  ::chmod(p.c_str(), 0755);
  return p;
}

const char* kBody = "parameters:\n  - {name: m, path: testbed.base.mass, values: [11, 12, 13]}\n";

TEST(LocalEngine, ACaseWhoseWorkerDiesIsRecordedCrashedAndTheRestGoOn) {
  const test::SweepFiles f("local_crash");
  const SweepSpec s = f.spec(kBody);
  const CaseBuilder b(s);
  const SweepDir dir(f.dir() / "out");
  LocalOptions o;
  o.workers = 2;
  o.progress = false;
  // Takes one case and dies by SIGSEGV.
  o.exe = script(f, "crash.sh", "echo ready\nread i\nkill -SEGV $$\n");
  const EngineRun run = runLocal(s, b, dir, {0, 1, 2}, o);
  EXPECT_FALSE(run.interrupted);
  EXPECT_EQ(run.ran, 3);
  EXPECT_EQ(run.bad, 3);
  for (long i = 0; i < 3; ++i) {
    const CaseRecord r = parseCaseJson(s, readFile(dir.caseFile(i)), "record");
    EXPECT_EQ(r.status, "crashed");
    EXPECT_THAT(r.reason, HasSubstr("killed by signal 11"));
    EXPECT_EQ(r.values[0].number, 11.0 + i);  // the case's parameters are archived
  }
}

TEST(LocalEngine, AWorkerThatDoesNotStartStopsTheSweep) {
  const test::SweepFiles f("local_nostart");
  const SweepSpec s = f.spec(kBody);
  const CaseBuilder b(s);
  LocalOptions o;
  o.progress = false;
  o.exe = script(f, "fail.sh", "echo 'no sweep here' >&2\nexit 2\n");
  try {
    runLocal(s, b, SweepDir(f.dir() / "out"), {0, 1, 2}, o);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("did not start (exit 2)"));
  }
}

TEST(LocalEngine, WorkerCasesSkipThoseWithARecord) {
  const test::SweepFiles f("local_skip");
  const SweepSpec s = f.spec(kBody);
  const CaseBuilder b(s);
  const SweepDir dir(f.dir() / "out");
  CaseRecord r = caseSkeleton(s, b, 1);
  r.status = "ok";
  writeFileAtomic(dir.caseFile(1), caseJson(s, r));
  std::vector<std::string> seen;
  const long bad = runWorkerCases(s, b, dir, {0, 1, 2}, [&](long i, const std::string& st) {
    seen.push_back(std::to_string(i) + " " + st);
  });
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(seen, (std::vector<std::string>{"0 ok", "1 skipped", "2 ok"}));
  EXPECT_EQ(parseCaseJson(s, readFile(dir.caseFile(2)), "2").metrics.size(), 0u);
}

}  // namespace
}  // namespace fssim::sweep
