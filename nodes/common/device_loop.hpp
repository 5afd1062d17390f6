#pragma once
/// @file device_loop.hpp
/// What every emulated CAN device node does around its device model: receive frames until a
/// stop, count and log (throttled) malformed ones, number the SYNCs (SYNC n is control tick n,
/// cross-checked against the SYNC counter), and, for devices whose sensors read the plant, wait
/// (bounded, lockstep only) for the plant's state of the tick being served.

#include <cstdint>
#include <functional>

#include "bus/can/channel.hpp"
#include "nodes/common/node_runtime.hpp"

namespace hil::node {

/// What a device model made of one frame.
enum class FrameVerdict { ignored, handled, rejected, sync };

/// The verdict for a device model's own frame classification (any enum with the enumerators
/// ignored, command, sync, rejected).
template <class Kind>
[[nodiscard]] constexpr FrameVerdict verdict_of(Kind k) noexcept {
  if (k == Kind::sync) return FrameVerdict::sync;
  if (k == Kind::rejected) return FrameVerdict::rejected;
  if (k == Kind::command) return FrameVerdict::handled;
  return FrameVerdict::ignored;
}

struct DeviceLoopCounters {
  uint64_t ticks = 0;                    ///< SYNCs served
  uint64_t sync_counter_mismatches = 0;  ///< SYNC counter not tick % 240 + 1
  uint64_t rx_errors = 0;
};

/// Runs until stop_requested(). `on_frame(frame, &counter)` classifies each frame (filling the
/// SYNC counter, 0 when absent); `on_sync(tick)` serves a SYNC. Returns 0 at a stop, 1 when the
/// CAN channel closes. Counters go into the context's metrics file.
int run_device_loop(NodeContext& ctx, can::Channel& can,
                    const std::function<FrameVerdict(const can_frame&, uint8_t*)>& on_frame,
                    const std::function<void(uint64_t tick)>& on_sync);

/// The plant's latest TruthState as a device sensor sees it.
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
