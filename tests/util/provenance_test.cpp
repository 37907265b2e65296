// Provenance: fssim's version from the project, the git revision of the source tree it was
// built from, MuJoCo's version from the library linked.
#include "fssim/util/provenance.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstdio>

#include "support/paths.hpp"

namespace fssim {
namespace {

std::string shell(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

TEST(Provenance, VersionsAndRevision) {
  const Provenance p = provenance();
  EXPECT_THAT(p.fssim_version, ::testing::MatchesRegex("[0-9]+\\.[0-9]+\\.[0-9]+"));
  const int v = mj_version();
  EXPECT_EQ(p.mujoco_version, std::to_string(v / 100) + "." + std::to_string(v / 10 % 10) + "." +
                                  std::to_string(v % 10));
  EXPECT_EQ(p.mujoco_header, "2.2.2");
  // The revision of this source tree's HEAD (a build captures it at build time; the tests are
  // built from the tree they run in).
  const std::string head =
      shell("git -C '" + test::sourceDir().string() + "' rev-parse --short=12 HEAD 2>/dev/null");
  if (head.empty()) {
    EXPECT_EQ(p.git_revision, "unknown");
  } else {
    EXPECT_EQ(p.git_revision.substr(0, head.size()), head) << p.git_revision;
  }
}

TEST(Provenance, JsonAndText) {
  const Provenance p = provenance();
  const nlohmann::json j = provenanceJson();
  EXPECT_EQ(j.at("fssim_version"), p.fssim_version);
  EXPECT_EQ(j.at("git_revision"), p.git_revision);
  EXPECT_EQ(j.at("mujoco_version"), p.mujoco_version);
  EXPECT_EQ(j.size(), 4u);
  EXPECT_EQ(versionText(), "fssim " + p.fssim_version + " (git " + p.git_revision + "), MuJoCo " +
                               p.mujoco_version);
}

}  // namespace
}  // namespace fssim
