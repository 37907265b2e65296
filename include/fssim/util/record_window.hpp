#pragma once
/// @file record_window.hpp
/// @brief The open end of a log whose records may still change after they were added (a
/// telemetry datagram not yet accepted, a command not yet taken): a ring of fixed capacity
/// keyed by the record's sequence number (0, 1, 2, ... in the order added). The owner adds at
/// the back and takes the oldest out at the front once it is final; a record taken out can no
/// longer be found (find: nullptr). Nothing is allocated after construction.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fssim {

template <class T>
class RecordWindow {
 public:
  explicit RecordWindow(std::size_t capacity = 1) : slots_(std::max<std::size_t>(capacity, 1)) {}

  std::size_t capacity() const { return slots_.size(); }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == slots_.size(); }
  /// Sequence number of the oldest record held, and one past the newest.
  int64_t firstSeq() const { return first_; }
  int64_t endSeq() const { return first_ + static_cast<int64_t>(size_); }

  /// Adds `v` (the window must not be full); returns its sequence number.
  int64_t push(const T& v) {
    slots_[slot(endSeq())] = v;
    ++size_;
    return endSeq() - 1;
  }
  /// The record of sequence number `seq`, or nullptr when it is not (or no longer) held.
  T* find(int64_t seq) { return seq >= first_ && seq < endSeq() ? &slots_[slot(seq)] : nullptr; }
  const T* find(int64_t seq) const {
    return seq >= first_ && seq < endSeq() ? &slots_[slot(seq)] : nullptr;
  }
  const T& front() const { return slots_[slot(first_)]; }
  void popFront() {
    ++first_;
    --size_;
  }

 private:
  std::size_t slot(int64_t seq) const { return static_cast<std::size_t>(seq) % slots_.size(); }
  std::vector<T> slots_;
  int64_t first_ = 0;
  std::size_t size_ = 0;
};

}  // namespace fssim
