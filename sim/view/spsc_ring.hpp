#pragma once
// A bounded single-producer single-consumer queue of fixed-width records (live_server.cpp):
// the producer (the simulation thread) copies a record in and returns; it never blocks, never
// allocates, never makes a system call. When the queue is full the record is refused and the
// caller counts it. The consumer (the pump) moves everything queued into its own storage.
//
// Indices grow without bound (64 bits); slot = index & (capacity - 1). The producer publishes a
// record with a release store of head_, the consumer frees slots with a release store of tail_.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace fssim::view {

template <class T>
class SpscRing {
 public:
  /// `capacity` records (a power of two) of `width` values each.
  SpscRing(std::size_t capacity, std::size_t width)
      : capacity_(capacity), width_(width), data_(capacity * width) {
    if (capacity == 0 || (capacity & (capacity - 1)) != 0 || width == 0)
      throw std::invalid_argument("SpscRing: capacity must be a power of two, width > 0");
  }

  std::size_t width() const { return width_; }
  std::size_t capacity() const { return capacity_; }

  /// Producer: copies `width` values from `rec`; false (nothing copied) when full.
  bool push(const T* rec) {
    const uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= capacity_) return false;
    T* slot = &data_[(head & (capacity_ - 1)) * width_];
    for (std::size_t k = 0; k < width_; ++k) slot[k] = rec[k];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: appends every queued record to `out` (width values each); returns how many.
  std::size_t popAll(std::vector<T>* out) {
    const uint64_t tail = tail_.load(std::memory_order_relaxed);
    const uint64_t head = head_.load(std::memory_order_acquire);
    for (uint64_t i = tail; i < head; ++i) {
      const T* slot = &data_[(i & (capacity_ - 1)) * width_];
      out->insert(out->end(), slot, slot + width_);
    }
    tail_.store(head, std::memory_order_release);
    return static_cast<std::size_t>(head - tail);
  }

 private:
  const std::size_t capacity_, width_;
  std::vector<T> data_;
  alignas(64) std::atomic<uint64_t> head_{0};  ///< written by the producer
  alignas(64) std::atomic<uint64_t> tail_{0};  ///< written by the consumer
};

}  // namespace fssim::view
