// The atomic writers make their files power-loss safe: the temporary file is fsync'ed before
// the rename and its folder after it, as are the folders they create (counted by
// atomicFileSyncs()).
#include <gtest/gtest.h>

#include "fssim/util/atomic_file.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

TEST(AtomicFileSync, AFileAndItsFolderAreSynced) {
  const test::TempDir dir("atomic_sync_one");
  const std::uint64_t before = atomicFileSyncs();
  writeFileAtomic(dir / "a.txt", "one");
  EXPECT_EQ(atomicFileSyncs() - before, 2u);  // the file, then its folder
  EXPECT_EQ(readFile(dir / "a.txt"), "one");
  writeFileAtomic(dir / "a.txt", [](std::ostream& o) { o << "two"; });
  EXPECT_EQ(atomicFileSyncs() - before, 4u);
  EXPECT_EQ(readFile(dir / "a.txt"), "two");
}

TEST(AtomicFileSync, FoldersItCreatesAreSyncedInTheirParents) {
  const test::TempDir dir("atomic_sync_nested");
  const std::uint64_t before = atomicFileSyncs();
  writeFileAtomic(dir / "x" / "y" / "a.txt", "one");
  // The file, its folder y, and the entries of y in x and of x in dir.
  EXPECT_EQ(atomicFileSyncs() - before, 4u);
}

TEST(AtomicFileSync, AFileSetSyncsEachFileAndTheFolderOnce) {
  const test::TempDir dir("atomic_sync_set");
  const std::uint64_t before = atomicFileSyncs();
  writeFileSetAtomic(dir / "set", {{"a.csv", "a"}, {"b.csv", "b"}, {"summary.json", "{}"}});
  EXPECT_EQ(atomicFileSyncs() - before, 5u);  // 3 files, the folder, its entry in dir
  EXPECT_EQ(readFile(dir / "set" / "summary.json"), "{}");
}

}  // namespace
}  // namespace fssim
