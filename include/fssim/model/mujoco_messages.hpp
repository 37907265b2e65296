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

/// The collector keeps at most this many messages (later ones are counted, not kept), so a
/// run that warns on every step cannot grow without bound.
inline constexpr std::size_t kMaxKeptMujocoWarnings = 1000;

}  // namespace fssim
