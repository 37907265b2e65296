// URDF export read from disk by the consumers' own tools: urdfdom's check_urdf (Debian
// liburdfdom-tools, the parser under ROS, Pinocchio and KDL) accepts every shipped testbed's
// export in every base form and reports its tree; MuJoCo's mj_loadXML loads the same files
// without a warning.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/urdf.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

const UrdfBase kBases[] = {UrdfBase::Root, UrdfBase::Fixed, UrdfBase::Floating, UrdfBase::Planar};

std::vector<std::string> shippedTestbeds() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(test::sourceDir() / "models"))
    if (e.path().extension() == ".yaml") out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

struct Run {
  int status = -1;
  std::string output;
};

Run run(const std::string& cmd) {
  Run r;
  FILE* p = popen((cmd + " 2>&1 < /dev/null").c_str(), "r");
  if (!p) return r;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) r.output += buf;
  r.status = pclose(p);
  return r;
}

// check_urdf's verdict on one exported file: parsed, rooted where the base form says, every
// link in the tree it prints.
void expectCheckUrdfAccepts(const Testbed& tb, UrdfBase b, const std::filesystem::path& file) {
  UrdfOptions opt;
  opt.base = b;
  test::writeText(file, generateUrdf(tb, opt));
  const Run r = run("check_urdf '" + file.string() + "'");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Successfully Parsed XML"));
  EXPECT_THAT(r.output, HasSubstr(b == UrdfBase::Root ? "root Link: base" : "root Link: world"));
  EXPECT_THAT(r.output, HasSubstr("robot name is: " + tb.name));
  for (const Link& L : tb.links) EXPECT_THAT(r.output, HasSubstr(":  " + L.name + "\n")) << L.name;
  EXPECT_EQ(r.output.find("rror"), std::string::npos) << r.output;
}

TEST(UrdfTools, CheckUrdfAcceptsEveryShippedExport) {
  test::TempDir dir("urdf_check");
  for (const std::string& f : shippedTestbeds()) {
    const Testbed tb = loadTestbed(test::modelPath(f));
    for (UrdfBase b : kBases) {
      SCOPED_TRACE(f + " base " + toString(b));
      expectCheckUrdfAccepts(tb, b, dir / (f + "_" + toString(b) + ".urdf"));
    }
  }
}

TEST(UrdfTools, CheckUrdfAcceptsEscapedNames) {
  test::TempDir dir("urdf_names");
  Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  tb.name = "fss <\"&'> test";
  tb.links[0].name = "A&B";
  tb.links[1].name = "<C>";
  tb.links[2].name = "\"D'";
  expectCheckUrdfAccepts(tb, UrdfBase::Planar, dir / "names.urdf");
}

TEST(UrdfTools, MujocoLoadsEveryShippedExportFromDiskWithoutWarnings) {
  test::TempDir dir("urdf_mj");
  for (const std::string& f : shippedTestbeds()) {
    const Testbed tb = loadTestbed(test::modelPath(f));
    for (UrdfBase b : kBases) {
      SCOPED_TRACE(f + " base " + toString(b));
      test::MujocoWarningGuard guard;
      UrdfOptions opt;
      opt.base = b;
      const auto file = dir / (f + "_" + toString(b) + ".urdf");
      test::writeText(file, generateUrdf(tb, opt));
      char error[1024] = "";
      MjModelPtr m(mj_loadXML(file.string().c_str(), nullptr, error, sizeof error));
      ASSERT_NE(m, nullptr) << error;
      EXPECT_STREQ(error, "");
      MjDataPtr d(mj_makeData(m.get()));
      for (int k = 0; k < 100; ++k) mj_step(m.get(), d.get());
      test::expectNoMujocoWarnings(d.get());
    }
  }
}

}  // namespace
}  // namespace fssim
