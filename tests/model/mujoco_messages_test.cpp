// MuJoCo's warnings and errors reach fssim, never stdout or MUJOCO_LOG.TXT.
#include "fssim/model/mujoco_messages.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

// Runs the test body in a fresh current folder (MuJoCo writes its log file there), restoring
// the previous handlers afterwards.
class MujocoMessages : public ::testing::Test {
 protected:
  void SetUp() override {
    old_warning_ = mju_user_warning;
    old_error_ = mju_user_error;
    old_cwd_ = std::filesystem::current_path();
    std::filesystem::current_path(dir_.path());
    installMujocoHandlers();
    takeMujocoWarnings();
  }
  void TearDown() override {
    std::filesystem::current_path(old_cwd_);
    mju_user_warning = old_warning_;
    mju_user_error = old_error_;
  }
  test::TempDir dir_{"mjmsg"};
  std::filesystem::path old_cwd_;
  void (*old_warning_)(const char*) = nullptr;
  void (*old_error_)(const char*) = nullptr;
};

TEST_F(MujocoMessages, DivergingStepWarnsIntoTheCollector) {
  ASSERT_TRUE(mujocoHandlersInstalled());
  const MjModelPtr m =
      buildMujocoModel(loadTestbed(test::modelPath("fss_marsman_nominal.yaml")), ModelOptions{});
  const MjDataPtr d(mj_makeData(m.get()));
  const std::size_t before = mujocoWarningCount();
  d->qvel[0] = NAN;  // MuJoCo resets the state and warns "Nan, Inf or huge value in QVEL"
  testing::internal::CaptureStdout();
  mj_step(m.get(), d.get());
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(out, "");
  EXPECT_EQ(mujocoWarningCount(), before + 1);
  const std::vector<std::string> w = takeMujocoWarnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_THAT(w[0], HasSubstr("Nan, Inf or huge value in QVEL"));
  EXPECT_TRUE(mujocoWarnings().empty());  // taken
  EXPECT_FALSE(std::filesystem::exists(dir_ / "MUJOCO_LOG.TXT"));
}

TEST_F(MujocoMessages, ErrorThrowsInsteadOfExiting) {
  const MjModelPtr m =
      buildMujocoModel(loadTestbed(test::modelPath("fss_marsman_nominal.yaml")), ModelOptions{});
  const MjDataPtr d(mj_makeData(m.get()));
  testing::internal::CaptureStdout();
  // More stack than the arena holds: mju_error inside MuJoCo.
  EXPECT_THROW(mj_stackAlloc(d.get(), d->nstack + 1), MujocoError);
  try {
    mju_error("fssim test error");
    FAIL();
  } catch (const MujocoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("fssim test error"));
  }
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "MUJOCO_LOG.TXT"));
}

TEST_F(MujocoMessages, CollectorIsBounded) {
  const std::size_t before = mujocoWarningCount();
  for (std::size_t i = 0; i < kMaxKeptMujocoWarnings + 5; ++i) mju_warning("flood");
  EXPECT_EQ(mujocoWarnings().size(), kMaxKeptMujocoWarnings);
  EXPECT_EQ(mujocoWarningCount(), before + kMaxKeptMujocoWarnings + 5);
  takeMujocoWarnings();
}

}  // namespace
}  // namespace fssim
