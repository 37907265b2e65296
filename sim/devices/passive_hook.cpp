#include "fssim/devices/passive_hook.hpp"

#include <algorithm>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace fssim::devices {

namespace {
struct Entry {
  const mjData* d;
  PassiveForceFn fn;
  void* ctx;
  const PassiveForceHook* owner;
};

struct Registry {
  std::mutex mutex;
  std::vector<Entry> entries;
  mjfGeneric previous = nullptr;  // the callback found when the dispatcher was installed
  bool installed = false;
};

Registry& registry() {
  static Registry r;
  return r;
}

void dispatch(const mjModel* m, mjData* d) {
  Registry& r = registry();
  PassiveForceFn fn = nullptr;
  void* ctx = nullptr;
  mjfGeneric previous = nullptr;
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    previous = r.previous;
    for (const Entry& e : r.entries)
      if (e.d == d) {
        fn = e.fn;
        ctx = e.ctx;
        break;
      }
  }
  if (previous != nullptr && previous != dispatch) previous(m, d);
  if (fn != nullptr) fn(ctx, m, d);
}
}  // namespace

void PassiveForceHook::attach(const mjData* d, PassiveForceFn fn, void* ctx) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const Entry& e : r.entries)
    if (e.d == d && e.owner != this)
      throw std::logic_error("PassiveForceHook: this mjData already has a handler");
  const PassiveForceHook* self = this;
  r.entries.erase(std::remove_if(r.entries.begin(), r.entries.end(),
                                 [self](const Entry& e) { return e.owner == self; }),
                  r.entries.end());
  // Install the dispatcher, keeping a foreign callback (never the dispatcher itself, which a
  // caller may have saved and put back).
  if (!r.installed || mjcb_passive != dispatch) {
    r.previous = mjcb_passive == dispatch ? r.previous : mjcb_passive;
    mjcb_passive = dispatch;
    r.installed = true;
  }
  r.entries.push_back({d, fn, ctx, this});
  d_ = d;
}

bool PassiveForceHook::dispatching() { return mjcb_passive == dispatch; }

void PassiveForceHook::detach() {
  if (d_ == nullptr) return;
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  const mjData* d = d_;
  r.entries.erase(
      std::remove_if(r.entries.begin(), r.entries.end(), [d](const Entry& e) { return e.d == d; }),
      r.entries.end());
  d_ = nullptr;
  // The last handler gone: give the global callback back, unless somebody replaced ours.
  if (r.entries.empty() && r.installed) {
    if (mjcb_passive == dispatch) mjcb_passive = r.previous;
    r.previous = nullptr;
    r.installed = false;
  }
}

}  // namespace fssim::devices
