// The Slurm task side without a cluster: a task runs its own chunk, then takes the cases of the
// other chunks no task has claimed, from their far end; a requeued task takes back its own
// claims; every case runs once.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fssim/sweep/case_run.hpp"
#include "fssim/sweep/engine.hpp"
#include "fssim/sweep/slurm_engine.hpp"
#include "fssim/util/atomic_file.hpp"
#include "sweep/sweep_fixture.hpp"

namespace fssim::sweep {
namespace {

TEST(SlurmTask, OwnChunkFirstThenTheOthersFromTheirFarEnd) {
  const std::vector<std::vector<long>> chunks = {{0, 1, 2}, {3, 4, 5}, {6, 7}};
  EXPECT_EQ(taskOrder(chunks, 0), (std::vector<long>{0, 1, 2, 5, 4, 3, 7, 6}));
  EXPECT_EQ(taskOrder(chunks, 1), (std::vector<long>{3, 4, 5, 7, 6, 2, 1, 0}));
  EXPECT_EQ(taskOrder(chunks, 2), (std::vector<long>{6, 7, 2, 1, 0, 5, 4, 3}));
}

TEST(SlurmTask, AFastTaskTakesTheCasesOfOneThatHasNotStarted) {
  const test::SweepFiles f("slurm_task");
  const SweepSpec s =
      f.spec("parameters:\n  - {name: m, path: testbed.base.mass, values: [11, 12, 13, 14]}\n");
  const CaseBuilder b(s);
  const SweepDir dir(f.dir() / "out");
  const auto tasks = f.dir() / "out" / "slurm" / "submit-0" / "tasks.txt";
  writeFileAtomic(tasks, "0-1\n2-3\n");
  std::vector<std::string> seen;
  const auto note = [&](long i, const std::string& st) {
    seen.push_back(std::to_string(i) + " " + st);
  };
  // Task 0 runs alone (task 1 has not started): its cases, then task 1's from the end.
  EXPECT_EQ(runSlurmTask(s, b, dir, tasks, 0, note), 0);
  EXPECT_EQ(seen, (std::vector<std::string>{"0 ok", "1 ok", "3 ok", "2 ok"}));
  EXPECT_EQ(readFile(tasks.parent_path() / "claims" / "000002"), "task 0\n");
  // Task 1 then finds nothing left to claim.
  seen.clear();
  EXPECT_EQ(runSlurmTask(s, b, dir, tasks, 1, note), 0);
  EXPECT_TRUE(seen.empty());
  // Task 0 requeued takes its claims back and skips what has a record.
  EXPECT_EQ(runSlurmTask(s, b, dir, tasks, 0, note), 0);
  EXPECT_EQ(seen, (std::vector<std::string>{"0 skipped", "1 skipped", "3 skipped", "2 skipped"}));
  for (long i = 0; i < 4; ++i) EXPECT_TRUE(dir.finished(i)) << i;
  EXPECT_THROW(runSlurmTask(s, b, dir, tasks, 2, note), InputError);
}

}  // namespace
}  // namespace fssim::sweep
