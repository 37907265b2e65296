#pragma once
/// @file fault_injector.hpp
/// @brief One emulated network path (one link, one direction) of the live twin: datagrams enter
/// at a simulated time and leave when due, lost, duplicated, reordered, delayed, field-swapped
/// or silenced as FaultSettings say (twin_config.hpp). With every fault off a datagram leaves
/// at the time it entered, unchanged.
///
/// Per datagram, five uniform draws u1..u5 from the path's own seeded stream, whatever happens
/// (so the stream's use does not depend on outcomes and a seed gives the same fates):
/// lost when u1 < loss; otherwise it is due at t + delay + u5 jitter, arrives twice when
/// u2 < duplicate (the copy right after it), has its fields swapped when u4 < swap (16-byte
/// telemetry datagrams), and is held back when u3 < reorder and no other datagram is held: a
/// held datagram leaves right after the next one that survives (the reorder model of
/// devices::UdpChannel). Inside a silent window every datagram is dropped. Fixed capacity; no
/// allocation after construction.

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "fssim/devices/rng.hpp"
#include "fssim/twin/twin_config.hpp"

namespace fssim::twin {

/// What became of a datagram on entry.
enum class Fate { Passed, Lost, Silenced, Overflow };

/// A datagram leaving the path.
struct Delivery {
  static constexpr int kMaxBytes = 64;  ///< content kept; longer datagrams keep their length
  std::array<uint8_t, kMaxBytes> bytes{};
  int size = 0;        ///< real length [bytes]
  int64_t tag = -1;    ///< the caller's tag, given on entry
  double t_in = 0.0;   ///< entry time [s]
  double t_due = 0.0;  ///< delivery time [s]
  bool duplicate = false;
  bool swapped = false;

  std::span<const uint8_t> view() const {
    return {bytes.data(), static_cast<std::size_t>(std::min(size, kMaxBytes))};
  }
};

struct FaultCounters {
  int64_t entered = 0, lost = 0, silenced = 0, overflowed = 0;
  int64_t duplicated = 0, reordered = 0, swapped = 0, delivered = 0;
};

class FaultChannel {
 public:
  static constexpr int kCapacity = 128;  ///< datagrams in transit at most

  FaultChannel() = default;
  /// `silent`: windows [from, to) of this path's link; `stream` separates the paths of a seed.
  FaultChannel(const FaultSettings& f, std::vector<std::pair<double, double>> silent, uint64_t seed,
               uint64_t stream);

  /// A datagram of `size` bytes (`bytes` may hold fewer: the content kept) enters at time t.
  Fate enter(std::span<const uint8_t> bytes, int size, double t, int64_t tag);
  /// The next datagram due at or before t (by due time, then entry order); false when none.
  bool deliver(double t, Delivery& out);
  /// Datagrams in transit (the held one included).
  int inTransit() const { return used_; }
  const FaultCounters& counters() const { return c_; }
  bool silentAt(double t) const;

 private:
  struct Slot {
    Delivery d;
    uint64_t order = 0;
    bool used = false;
    bool held = false;
  };
  Slot* freeSlot();
  void swapFields(Delivery& d, int pair) const;

  FaultSettings f_;
  std::vector<std::pair<double, double>> silent_;
  devices::Rng rng_;
  std::array<Slot, kCapacity> slots_{};
  int used_ = 0;
  uint64_t next_order_ = 0;
  Slot* held_ = nullptr;
  FaultCounters c_;
};

}  // namespace fssim::twin
