#pragma once
/// @file passive_hook.hpp
/// @brief Per-mjData custom passive forces through MuJoCo's single global callback mjcb_passive.
///
/// MuJoCo calls mjcb_passive at the end of mj_passive, in every evaluation of the dynamics (each
/// RK4 stage included), after the position and velocity stages: a force added there to
/// d->qfrc_passive is a function of the state being evaluated, as an ODE right-hand side must be.
/// The hook dispatches the global callback to the one handler attached to that mjData; an
/// mjData without a handler gets nothing. A callback installed before the first hook is kept and
/// called first; dispatching() tells whether somebody has since replaced the dispatcher (which
/// would silently drop the handlers: DeviceSet checks it every step).
///
/// Threads: the registry is guarded by a mutex (dispatch takes it once per evaluation), but
/// MuJoCo reads the global mjcb_passive unguarded, so attach the first hook and detach the last
/// one while no other thread is stepping. A model with passive forces disabled (mjDSBL_PASSIVE)
/// never reaches the callback.

#include <mujoco/mujoco.h>

namespace fssim::devices {

/// Adds forces to d->qfrc_passive for the state in d.
using PassiveForceFn = void (*)(void* ctx, const mjModel* m, mjData* d);

/// Attaches a handler to one mjData for the hook's lifetime (RAII; not copyable or movable).
class PassiveForceHook {
 public:
  PassiveForceHook() = default;
  ~PassiveForceHook() { detach(); }
  PassiveForceHook(const PassiveForceHook&) = delete;
  PassiveForceHook& operator=(const PassiveForceHook&) = delete;

  /// Attaches `fn(ctx, m, d)` to `d`, replacing this hook's previous attachment. Throws
  /// std::logic_error (and keeps the previous attachment) if another hook is attached to `d`.
  void attach(const mjData* d, PassiveForceFn fn, void* ctx);
  /// Detaches; no-op when not attached.
  void detach();
  bool attached() const { return d_ != nullptr; }
  /// True while MuJoCo's mjcb_passive is the hooks' dispatcher.
  static bool dispatching();

 private:
  const mjData* d_ = nullptr;
};

}  // namespace fssim::devices
