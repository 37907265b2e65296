#pragma once
/// @file mujoco_messages.hpp
/// @brief MuJoCo's warning and error text routed into fssim instead of stdout and
/// MUJOCO_LOG.TXT.
///
/// MuJoCo reports through two global callbacks: without them it prints "WARNING: ..." on stdout
/// and appends to MUJOCO_LOG.TXT in the current folder (mju_warning), or prints, logs and calls
/// exit() (mju_error). installMujocoHandlers() sets both, process-wide:
/// - a warning is appended to a thread-safe collector that the run reads (mujocoWarnings(),
///   takeMujocoWarnings()) and reports in its summary;
/// - an error throws fssim::MujocoError with MuJoCo's text (the call that raised it does not
///   complete; the mjData it was working on must not be used further).
/// Nothing is printed and no file is written. Idempotent; call it once before the first MuJoCo
/// call (the CLI's main does, tests may).

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace fssim {

/// An mju_error raised inside MuJoCo (e.g. a corrupt model or an exhausted arena).
class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Installs fssim's mju_user_warning and mju_user_error handlers.
void installMujocoHandlers();

/// True while fssim's handlers are the ones installed.
bool mujocoHandlersInstalled();

/// Warnings collected since the last take (oldest first), without clearing them.
std::vector<std::string> mujocoWarnings();

/// Warnings collected since the last take; clears the collector.
std::vector<std::string> takeMujocoWarnings();

/// Warnings received since the start of the process (also those taken; also those dropped
/// beyond the collector's capacity).
std::size_t mujocoWarningCount();

/// The warnings of one run. MuJoCo's warning callback is process-wide and says nothing of the
/// mjData it concerns, but a run (one mjData) is stepped by one thread at a time: while a scope
/// lives, every warning raised on the thread that made it is also counted in it (the newest
/// scope of the thread; an inner scope hides an outer one until it ends). Several runs in one
/// process, each on its own thread (Python's threads, sweeps' workers), each count their own.
/// Not copyable; must end on the thread that made it.
class MujocoWarningScope {
 public:
  MujocoWarningScope();
  ~MujocoWarningScope();
  MujocoWarningScope(const MujocoWarningScope&) = delete;
  MujocoWarningScope& operator=(const MujocoWarningScope&) = delete;

  std::size_t count() const { return count_; }
  /// The first warning's text ("" when none).
  const std::string& first() const { return first_; }

 private:
  friend void noteScopedMujocoWarning(const char* msg);
  MujocoWarningScope* outer_ = nullptr;
  std::size_t count_ = 0;
  std::string first_;
};

/// The collector keeps at most this many messages (later ones are counted, not kept), so a
/// run that warns on every step cannot grow without bound.
inline constexpr std::size_t kMaxKeptMujocoWarnings = 1000;

}  // namespace fssim
