#pragma once
/// @file sequence_check.hpp
/// Samples lost between writers and one reader, from the writers' sequence numbers.
///
/// Every wire sample carries `seq`, its writer's write count (hil::dds::Writer stamps it; a
/// failed write counts too, so a sample the writer could not publish is a gap as well). A reader
/// sees writers by their publication handle; per writer it expects seq + 1 after seq. What the
/// check counts, per reader:
///   - missing: samples skipped between two samples of one writer (lost on the way, or never
///     written because the write failed);
///   - before_first: samples a writer wrote before the first one this reader got (written
///     before the reader matched: a volatile event, a state overwritten in a keep-last 1
///     history). Kept apart: a reader that joins late has not lost what it never subscribed to;
///   - out_of_order: a sample older than its writer's newest, filling its gap (a keyed topic's
///     instances are taken in instance order: see kWindow); a duplicate is counted apart;
///   - untracked: samples of writers beyond the kWriters this check has room for.
/// Real-time: fixed storage, no allocation, no exceptions.
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>

namespace hil::dds {

class SequenceCheck {
 public:
  static constexpr std::size_t kWriters = 64;
  /// How far behind its writer's newest a sample may come and still fill its gap: take() hands
  /// over one writer's samples of different instances (keys) in instance order, not in the
  /// order written, so a keyed topic's samples arrive a few sequence numbers out of order.
  static constexpr uint32_t kWindow = 64;

  /// Sample `seq` of writer `writer` (publication handle, never 0 for a real writer).
  void on_sample(uint64_t writer, uint32_t seq) noexcept {
    for (std::size_t i = 0; i < used_; ++i) {
      if (writers_[i].writer == writer) {
        advance(writers_[i], seq);
        return;
      }
    }
    if (used_ == writers_.size()) {
      ++untracked_;
      return;
    }
    // Everything before the first sample is the writer's history before we joined, not a gap.
    writers_[used_++] = {writer, seq, ~uint64_t{0}, 0};
    if (seq > 1) before_first_ += seq - 1;
  }

  /// Samples missing: gaps that left the window unfilled, and gaps still open in it.
  [[nodiscard]] uint64_t missing() const noexcept {
    uint64_t open = 0;
    for (std::size_t i = 0; i < used_; ++i) open += static_cast<uint64_t>(64 - std::popcount(writers_[i].seen));
    return confirmed_ + open;
  }
  [[nodiscard]] uint64_t before_first() const noexcept { return before_first_; }
  /// Samples that came after a newer one of their writer (and filled their gap).
  [[nodiscard]] uint64_t out_of_order() const noexcept { return out_of_order_; }
  /// Samples seen twice (reliable DDS never delivers one twice).
  [[nodiscard]] uint64_t duplicates() const noexcept { return duplicates_; }
  [[nodiscard]] uint64_t untracked() const noexcept { return untracked_; }
  /// Writers seen so far (at most kWriters).
  [[nodiscard]] std::size_t writers() const noexcept { return used_; }
  /// The i-th writer seen (i < writers()): its publication handle and the samples missing of it.
  [[nodiscard]] uint64_t writer(std::size_t i) const noexcept { return writers_[i].writer; }
  [[nodiscard]] uint64_t missing_of(std::size_t i) const noexcept {
    return writers_[i].confirmed + static_cast<uint64_t>(64 - std::popcount(writers_[i].seen));
  }

 private:
  struct Entry {
    uint64_t writer = 0;
    uint32_t last = 0;   // newest seq seen
    uint64_t seen = 0;   // bit i: seq last - 1 - i seen (or before the first: not ours to miss)
    uint64_t confirmed = 0;  // this writer's share of confirmed_
  };

  void advance(Entry& e, uint32_t seq) noexcept {
    if (seq == e.last) {
      ++duplicates_;
      return;
    }
    if (seq < e.last) {
      const uint32_t back = e.last - 1 - seq;
      if (back >= kWindow) {  // counted missing already; it came after all
        if (e.confirmed > 0) {
          --e.confirmed;
          --confirmed_;
        }
        ++out_of_order_;
        return;
      }
      const uint64_t bit = uint64_t{1} << back;
      if ((e.seen & bit) != 0) {
        ++duplicates_;
      } else {
        e.seen |= bit;
        ++out_of_order_;
      }
      return;
    }
    const uint32_t d = seq - e.last;  // >= 1; the old newest becomes bit d - 1
    if (d > kWindow) {
      // The whole window leaves, and the gap beyond it is missing for good.
      const uint64_t gone = static_cast<uint64_t>(64 - std::popcount(e.seen)) + (d - 1 - kWindow);
      confirmed_ += gone;
      e.confirmed += gone;
      e.seen = 0;
    } else {
      const uint64_t leaving = d == 64 ? e.seen : e.seen >> (64 - d);
      const uint64_t gone = d - static_cast<uint64_t>(std::popcount(leaving));
      confirmed_ += gone;
      e.confirmed += gone;
      e.seen = (d == 64 ? 0 : e.seen << d) | (uint64_t{1} << (d - 1));
    }
    e.last = seq;
  }

  std::array<Entry, kWriters> writers_{};
  std::size_t used_ = 0;
  uint64_t confirmed_ = 0, before_first_ = 0, out_of_order_ = 0, duplicates_ = 0, untracked_ = 0;
};

}  // namespace hil::dds
