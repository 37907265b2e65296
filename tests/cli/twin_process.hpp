#pragma once
// Shared by the tests that start `fssim twin` as a process (cmd_twin_test.cpp,
// cmd_twin_recording_test.cpp): the binary in the background, its arguments on a loopback
// block, waiting for it to answer.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"

namespace fssim::test {

namespace fs = std::filesystem;

// The fssim binary started in the background from the source folder, output into a file.
class Background {
 public:
  /// `in_child`: run in the child before exec (resource limits).
  Background(const std::vector<std::string>& args, const fs::path& log,
             const std::function<void()>& in_child = {}) {
    pid_ = ::fork();
    if (pid_ == 0) {
      if (in_child) in_child();
      if (::chdir(test::sourceDir().c_str()) != 0) ::_exit(127);
      FILE* f = std::freopen(log.c_str(), "w", stdout);
      if (!f || ::dup2(::fileno(stdout), 2) < 0) ::_exit(127);
      std::vector<char*> argv{const_cast<char*>(FSSIM_BINARY)};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(FSSIM_BINARY, argv.data());
      ::_exit(127);
    }
  }
  ~Background() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  void signal(int sig) const { ::kill(pid_, sig); }
  /// Killed by SIGKILL and reaped.
  void killHard() {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  /// Exit code, or -1 when it did not exit within `timeout_s` (then it is killed).
  int wait(double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    while (std::chrono::steady_clock::now() < until) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
};

inline std::vector<std::string> twinArgs(const std::string& input, const test::LoopbackBlock& b,
                                         const fs::path& out, std::vector<std::string> extra) {
  std::vector<std::string> a = {"twin",     input,          "--links-base", b.links_base.str(),
                                "--ground", b.ground.str(), "-o",           out.string()};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Waits until the twin answers hello on its control port; then the answers to the earlier
// hellos (queued while the twin was starting) are read away, so that they are not taken for the
// answer to the next request.
inline bool waitForTwin(const test::LoopbackBlock& b, const twin::UdpSocket& s) {
  for (int i = 0; i < 200; ++i) {
    if (test::request(s, {b.links_base, 4096}, "hello", 0.05).empty()) continue;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::array<uint8_t, 512> buf{};
    while (s.receive(buf)) {
    }
    return true;
  }
  return false;
}

}  // namespace fssim::test
