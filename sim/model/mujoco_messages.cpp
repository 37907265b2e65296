#include "fssim/model/mujoco_messages.hpp"

#include <mujoco/mujoco.h>

#include <mutex>

namespace fssim {

// Counts a warning into the calling thread's scope (a friend of MujocoWarningScope).
void noteScopedMujocoWarning(const char* msg);

namespace {

struct Collector {
  std::mutex mutex;
  std::vector<std::string> kept;
  std::size_t total = 0;
};

Collector& collector() {
  static Collector c;
  return c;
}

thread_local MujocoWarningScope* t_scope = nullptr;

void onWarning(const char* msg) {
  noteScopedMujocoWarning(msg);
  Collector& c = collector();
  const std::lock_guard<std::mutex> lock(c.mutex);
  ++c.total;
  if (c.kept.size() < kMaxKeptMujocoWarnings) c.kept.emplace_back(msg ? msg : "");
}

// MuJoCo requires that an error handler does not return: unwind out of MuJoCo with an exception.
[[noreturn]] void onError(const char* msg) {
  throw MujocoError(std::string("MuJoCo error: ") + (msg ? msg : ""));
}

}  // namespace

void noteScopedMujocoWarning(const char* msg) {
  MujocoWarningScope* s = t_scope;
  if (s == nullptr) return;
  if (s->count_++ == 0) s->first_ = msg ? msg : "";
}

MujocoWarningScope::MujocoWarningScope() : outer_(t_scope) { t_scope = this; }

MujocoWarningScope::~MujocoWarningScope() { t_scope = outer_; }

void installMujocoHandlers() {
  mju_user_warning = onWarning;
  mju_user_error = onError;
}

bool mujocoHandlersInstalled() {
  return mju_user_warning == onWarning && mju_user_error == onError;
}

std::vector<std::string> mujocoWarnings() {
  Collector& c = collector();
  const std::lock_guard<std::mutex> lock(c.mutex);
  return c.kept;
}

std::vector<std::string> takeMujocoWarnings() {
  Collector& c = collector();
  const std::lock_guard<std::mutex> lock(c.mutex);
  std::vector<std::string> out;
  out.swap(c.kept);
  return out;
}

std::size_t mujocoWarningCount() {
  Collector& c = collector();
  const std::lock_guard<std::mutex> lock(c.mutex);
  return c.total;
}

}  // namespace fssim
