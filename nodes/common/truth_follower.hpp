#pragma once
/// @file truth_follower.hpp
/// The plant's latest TruthState as a device's sensors see it: emulated devices whose sensors
/// read the plant (tachometer, encoders, stops) wait for the plant's state of the tick they
/// serve, bounded and in lockstep only.

#include <cstdint>

#include "nodes/common/node_runtime.hpp"

namespace hil::node {

class TruthFollower {
 public:
  explicit TruthFollower(dds::Participant& p);
  /// The latest state, after waiting (lockstep only, 5 s at most) for the one of `tick`.
  /// Counts a stale read when it is not the state of `tick`.
  const msg::TruthState& at(uint64_t tick, bool lockstep) noexcept;
  [[nodiscard]] bool valid() const noexcept { return have_; }
  [[nodiscard]] uint64_t stale() const noexcept { return stale_; }

 private:
  void drain() noexcept;
  dds::Reader<msg::TruthState> reader_;
  dds::WaitSet ws_;
  msg::TruthState latest_{};
  bool have_ = false;
  uint64_t stale_ = 0;
};

}  // namespace hil::node
