#pragma once
/// @file truth_follower.hpp
/// The plant's latest TruthState as a device's sensors see it: emulated devices whose sensors
/// read the plant (tachometer, encoders, stops) take the plant's state of the tick they serve.
///
/// - Lockstep: wait (5 s at most) for the state of `tick`.
/// - Real time: a device's tick numbers are its own count of SYNCs, which drifts from the plant's
///   ticks whenever the flight software skips ticks (a restart, a slow start). What a SYNC should
///   see is the plant's state of the tick it belongs to, which is the newest one; on a loaded
///   machine it may still be on its way. So each read waits, up to `realtime_wait`, for a state
///   newer than the one the previous read returned. Without the wait, one tachometer sample in two
///   was a tick old under load, and the flight software's wheel residual (which differences speeds
///   over a window) saw a one-tick momentum step that was never there.

#include <chrono>
#include <cstdint>

#include "nodes/common/node_runtime.hpp"

namespace hil::node {

class TruthFollower {
 public:
  explicit TruthFollower(dds::Participant& p, std::chrono::nanoseconds realtime_wait = std::chrono::nanoseconds{0});
  /// The plant's state for `tick` (see the file comment). Counts a stale read when it is not the
  /// state of `tick` (lockstep) or not newer than the previous read's (real time).
  const msg::TruthState& at(uint64_t tick, bool lockstep) noexcept;
  [[nodiscard]] bool valid() const noexcept { return have_; }
  [[nodiscard]] uint64_t stale() const noexcept { return stale_; }

 private:
  void drain() noexcept;
  dds::Reader<msg::TruthState> reader_;
  dds::WaitSet ws_;
  std::chrono::nanoseconds realtime_wait_;
  msg::TruthState latest_{};
  bool have_ = false;
  bool served_any_ = false;
  uint64_t served_tick_ = 0;  ///< real time: the tick of the state the previous read returned
  uint64_t stale_ = 0;
};

}  // namespace hil::node
