#include "fssim/twin/fault_injector.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

namespace fssim::twin {

namespace {
// Times that are a whole number of steps apart compare with this slack [s].
constexpr double kTimeEps = 1e-12;
constexpr int kField = 4;  // one float32
}  // namespace

FaultChannel::FaultChannel(const FaultSettings& f, std::vector<std::pair<double, double>> silent,
                           uint64_t seed, uint64_t stream)
    : f_(f), silent_(std::move(silent)), rng_(seed, stream) {}

bool FaultChannel::silentAt(double t) const {
  for (const auto& [from, to] : silent_)
    if (t + kTimeEps >= from && t + kTimeEps < to) return true;
  return false;
}

FaultChannel::Slot* FaultChannel::freeSlot() {
  for (Slot& s : slots_)
    if (!s.used) return &s;
  return nullptr;
}

// The byte-swap fault on a 16-byte telemetry datagram (position, velocity, torque, checksum):
// Rotate shifts the fields by one place, (v, tau, checksum, q); Exchange swaps one pair of the
// three data fields, `pair` 0: (q, v), 1: (v, tau), 2: (q, tau).
void FaultChannel::swapFields(Delivery& d, int pair) const {
  uint8_t w[4][kField];
  std::memcpy(w, d.bytes.data(), sizeof w);
  int to[4] = {3, 0, 1, 2};  // field i goes to place to[i]
  if (f_.swap_kind == SwapKind::Exchange) {
    const int a[3] = {0, 1, 0}, b[3] = {1, 2, 2};
    for (int i = 0; i < 4; ++i) to[i] = i;
    std::swap(to[a[pair]], to[b[pair]]);
  }
  for (int i = 0; i < 4; ++i) std::memcpy(d.bytes.data() + kField * to[i], w[i], kField);
}

Fate FaultChannel::enter(std::span<const uint8_t> bytes, int size, double t, int64_t tag) {
  ++c_.entered;
  // Five draws per datagram whatever happens.
  const double u_loss = rng_.uniform(), u_dup = rng_.uniform(), u_reorder = rng_.uniform(),
               u_swap = rng_.uniform(), u_delay = rng_.uniform();
  if (silentAt(t)) {
    ++c_.silenced;
    return Fate::Silenced;
  }
  if (u_loss < f_.loss) {
    ++c_.lost;
    return Fate::Lost;
  }
  Slot* s = freeSlot();
  if (!s) {
    ++c_.overflowed;
    return Fate::Overflow;
  }
  Delivery& d = s->d;
  d.size = size;
  d.bytes.fill(0);
  if (!bytes.empty())  // an empty span's data() may be null, which memcpy must not get
    std::memcpy(d.bytes.data(), bytes.data(),
                std::min<std::size_t>(bytes.size(), static_cast<std::size_t>(Delivery::kMaxBytes)));
  d.tag = tag;
  d.t_in = t;
  d.t_due = t + f_.delay + u_delay * f_.jitter;
  d.duplicate = false;
  d.swapped = false;
  if (u_swap < f_.swap && size == 4 * kField) {
    // Which fields: the draw, rescaled within [0, swap), picks one of the three exchanges.
    swapFields(d, std::min(2, static_cast<int>(3.0 * u_swap / f_.swap)));
    d.swapped = true;
    ++c_.swapped;
  }
  s->used = true;
  s->held = false;
  ++used_;
  if (!held_ && u_reorder < f_.reorder) {
    s->held = true;  // leaves right after the next datagram that survives
    held_ = s;
    ++c_.reordered;
  } else {
    s->order = next_order_++;
  }
  if (u_dup < f_.duplicate) {
    if (Slot* c = freeSlot()) {
      c->d = d;
      c->d.duplicate = true;
      c->used = true;
      c->held = false;
      c->order = next_order_++;
      ++used_;
      ++c_.duplicated;
    }
  }
  if (held_ && held_ != s) {
    held_->d.t_due = std::max(held_->d.t_due, d.t_due);
    held_->order = next_order_++;
    held_->held = false;
    held_ = nullptr;
  }
  return Fate::Passed;
}

bool FaultChannel::deliver(double t, Delivery& out) {
  if (used_ == 0) return false;
  Slot* best = nullptr;
  for (Slot& s : slots_) {
    if (!s.used || s.held || s.d.t_due > t + kTimeEps) continue;
    if (!best || s.d.t_due < best->d.t_due || (s.d.t_due == best->d.t_due && s.order < best->order))
      best = &s;
  }
  if (!best) return false;
  out = best->d;
  best->used = false;
  --used_;
  ++c_.delivered;
  return true;
}

}  // namespace fssim::twin
