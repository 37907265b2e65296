#pragma once
// Makes every MuJoCo warning inside a test a failure: install once per test with
// `fssim::test::MujocoWarningGuard guard;`, and check the mjData's own warning counters with
// `expectNoMujocoWarnings(d)`.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <string>
#include <vector>

namespace fssim::test {

inline std::vector<std::string>& mujocoWarnings() {
  static std::vector<std::string> w;
  return w;
}

/// Routes mju_warning into a list; the destructor fails the test if anything arrived.
class MujocoWarningGuard {
 public:
  MujocoWarningGuard() {
    mujocoWarnings().clear();
    previous_ = mju_user_warning;
    mju_user_warning = [](const char* msg) { mujocoWarnings().emplace_back(msg); };
  }
  ~MujocoWarningGuard() {
    mju_user_warning = previous_;
    for (const auto& w : mujocoWarnings()) ADD_FAILURE() << "MuJoCo warning: " << w;
    mujocoWarnings().clear();
  }
  MujocoWarningGuard(const MujocoWarningGuard&) = delete;
  MujocoWarningGuard& operator=(const MujocoWarningGuard&) = delete;

 private:
  void (*previous_)(const char*) = nullptr;
};

/// Fails the test if `d` counted any warning (instability, contact buffer full, ...).
inline void expectNoMujocoWarnings(const mjData* d) {
  for (int i = 0; i < mjNWARNING; ++i) {
    EXPECT_EQ(d->warning[i].number, 0) << "MuJoCo warning counter " << i << " is non-zero";
  }
}

}  // namespace fssim::test
