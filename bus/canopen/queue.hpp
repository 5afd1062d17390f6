#pragma once
/// @file queue.hpp
/// FixedQueue: a first-in first-out ring of fixed capacity, allocated once at construction.
/// The stack's services append the frames they want sent to a FrameQueue the caller drains
/// (and their events to an event queue); a full queue drops the new element and counts it.
///
/// Real-time note: after construction push(), pop(), front(), operator[] and clear() do not
/// allocate, do not throw and do not block. Not thread-safe: one owner drains what it filled.

#include <linux/can.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace hil::canopen {

template <typename T>
class FixedQueue {
 public:
  /// Allocates room for `capacity` elements. Throws std::invalid_argument for capacity 0.
  explicit FixedQueue(std::size_t capacity) : ring_(capacity) {
    if (capacity == 0) throw std::invalid_argument("FixedQueue: capacity must be > 0");
  }

  /// Appends `v`. Returns false (and counts it in dropped()) when the queue is full.
  bool push(const T& v) noexcept {
    if (size_ == ring_.size()) {
      ++dropped_;
      return false;
    }
    ring_[(head_ + size_) % ring_.size()] = v;
    ++size_;
    return true;
  }
  /// Removes the oldest element into `out`; false when empty.
  bool pop(T& out) noexcept {
    if (size_ == 0) return false;
    out = ring_[head_];
    head_ = (head_ + 1) % ring_.size();
    --size_;
    return true;
  }
  /// i-th oldest element (0 = front); i < size().
  [[nodiscard]] const T& operator[](std::size_t i) const noexcept {
    return ring_[(head_ + i) % ring_.size()];
  }
  [[nodiscard]] const T& front() const noexcept { return ring_[head_]; }
  [[nodiscard]] const T& back() const noexcept { return (*this)[size_ - 1]; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] std::size_t capacity() const noexcept { return ring_.size(); }
  /// Elements refused because the queue was full, since construction.
  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_; }
  void clear() noexcept {
    head_ = 0;
    size_ = 0;
  }

 private:
  std::vector<T> ring_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  uint64_t dropped_ = 0;
};

/// Frames a service wants sent, oldest first.
using FrameQueue = FixedQueue<can_frame>;

}  // namespace hil::canopen
