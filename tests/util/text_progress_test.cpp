// The UTF-8 check, console number formatting, the progress bar's ETA and the output-set writer.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "fssim/util/atomic_file.hpp"
#include "fssim/util/progress.hpp"
#include "fssim/util/text.hpp"

namespace fssim {
namespace {

namespace fs = std::filesystem;

TEST(Text, Utf8ValidityFollowsRfc3629) {
  EXPECT_TRUE(isValidUtf8("plain"));
  EXPECT_TRUE(isValidUtf8("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x9a\x80"));  // é € rocket
  EXPECT_FALSE(isValidUtf8("bad\xff"));
  EXPECT_FALSE(isValidUtf8("\xc3\x28"));          // bad continuation
  EXPECT_FALSE(isValidUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(isValidUtf8("\xed\xa0\x80"));      // surrogate U+D800
  EXPECT_FALSE(isValidUtf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_FALSE(isValidUtf8("\xe2\x82"));          // truncated
  EXPECT_TRUE(hasControlBytes("a\tb"));
  EXPECT_FALSE(hasControlBytes("a b"));
}

TEST(Text, ShortNumberHasNoFloatNoise) {
  EXPECT_EQ(shortNumber(19.900000000000002), "19.9");
  EXPECT_EQ(shortNumber(19900 * 0.001), "19.9");
  EXPECT_EQ(shortNumber(0.001), "0.001");
  EXPECT_EQ(shortNumber(20.0), "20");
  EXPECT_EQ(shortNumber(1e-9), "1e-09");
}

TEST(Progress, EtaText) {
  char b[32];
  EXPECT_STREQ(formatEta(41.2, b, sizeof b), "ETA 0:42");
  EXPECT_STREQ(formatEta(725, b, sizeof b), "ETA 12:05");
  EXPECT_STREQ(formatEta(3723, b, sizeof b), "ETA 1:02:03");
  EXPECT_STREQ(formatEta(0, b, sizeof b), "ETA 0:00");
  EXPECT_STREQ(formatEta(-1, b, sizeof b), "ETA --:--");
  EXPECT_STREQ(formatEta(std::numeric_limits<double>::infinity(), b, sizeof b), "ETA --:--");
  EXPECT_STREQ(formatEta(std::nan(""), b, sizeof b), "ETA --:--");
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(FileSet, ReplacesTheSetAsAWhole) {
  const fs::path dir =
      fs::temp_directory_path() / ("fssim_fileset_" + std::to_string(std::random_device{}()));
  writeFileSetAtomic(dir, {{"a.csv", "old a"}, {"b.csv", "old b"}, {"summary.json", "old"}});
  const auto paths =
      writeFileSetAtomic(dir, {{"a.csv", "new a"}, {"summary.json", "new"}}, {"a.csv", "b.csv"});
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(slurp(dir / "a.csv"), "new a");
  EXPECT_EQ(slurp(dir / "summary.json"), "new");
  EXPECT_FALSE(fs::exists(dir / "b.csv"));  // an older run's member this run does not write
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
  EXPECT_EQ(n, 2);  // no temporaries left
  // A file that cannot be written (a folder where its temporary goes) leaves the old set as it
  // was and removes the temporaries already written.
  fs::create_directories(dir / ("summary.json.tmp." + std::to_string(::getpid())));
  EXPECT_ANY_THROW(writeFileSetAtomic(dir, {{"a.csv", "x"}, {"summary.json", "z"}}));
  EXPECT_FALSE(fs::exists(dir / ("a.csv.tmp." + std::to_string(::getpid()))));
  EXPECT_EQ(slurp(dir / "a.csv"), "new a");
  EXPECT_EQ(slurp(dir / "summary.json"), "new");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fssim
