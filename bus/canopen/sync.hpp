#pragma once
/// @file sync.hpp
/// SYNC object (CiA 301 §7.2.5): COB-ID from 0x1005 (bits 0-10; bit 30 set = this device
/// produces SYNC), communication cycle period 0x1006 [us], synchronous counter overflow value
/// 0x1019 (0 = no counter byte, 2..240 = counter runs 1..overflow).
///
///   SYNC  COB-ID 0x080 (default), dlc 0, or dlc 1: [counter 1..overflow]
///
/// The producer emits one SYNC per period, drift-free: due times are start + k * period; when a
/// tick comes later than a whole period, the missed SYNCs are not sent in a burst but counted
/// and the schedule restarts from now. produce() emits one SYNC immediately for callers that
/// drive SYNC from their own control tick.
///
/// Real-time note: no allocation, no blocking.

#include <linux/can.h>

#include <cstdint>
#include <optional>

#include "bus/canopen/queue.hpp"
#include "bus/canopen/types.hpp"

namespace hil::canopen {

/// SYNC frame on `cob_id` (11 bits); counter 0 = no counter byte (dlc 0).
[[nodiscard]] can_frame encode_sync(uint32_t cob_id, uint8_t counter) noexcept;

/// Counter of a SYNC on `cob_id` (0 when dlc 0); nullopt when the frame is not a SYNC on that
/// COB-ID, dlc > 1, or the counter byte is 0 or > 240.
[[nodiscard]] std::optional<uint8_t> decode_sync(const can_frame& f, uint32_t cob_id) noexcept;

class SyncProducer {
 public:
  SyncProducer() = default;

  /// Sets COB-ID (11 bits), period [us] (0 = only produce()) and counter overflow (0 or 1 = no
  /// counter byte, 2..240; larger values are clamped to 240). Keeps the schedule and counter
  /// when nothing changed, otherwise restarts the counter at 1.
  void configure(uint32_t cob_id, uint32_t period_us, uint8_t overflow) noexcept;

  /// Starts the periodic schedule: the first SYNC is due at now_ns + period.
  void start(int64_t now_ns) noexcept;
  void stop() noexcept { running_ = false; }
  [[nodiscard]] bool running() const noexcept { return running_; }

  /// Appends a SYNC when one is due. Returns true if one was appended.
  bool on_tick(int64_t now_ns, FrameQueue& out) noexcept;

  /// Appends one SYNC now (advancing the counter), independent of the schedule.
  void produce(FrameQueue& out) noexcept;

  /// Counter carried by the last SYNC sent (0 before the first or without counter).
  [[nodiscard]] uint8_t last_counter() const noexcept { return last_counter_; }
  [[nodiscard]] uint64_t produced() const noexcept { return produced_; }
  /// Due SYNCs skipped because a tick came more than one period late.
  [[nodiscard]] uint64_t missed() const noexcept { return missed_; }
  [[nodiscard]] uint32_t period_us() const noexcept { return period_us_; }

 private:
  uint32_t cob_id_ = kSyncCobIdDefault;
  uint32_t period_us_ = 0;
  uint8_t overflow_ = 0;
  uint8_t next_counter_ = 1;
  uint8_t last_counter_ = 0;
  bool running_ = false;
  int64_t next_ns_ = 0;
  uint64_t produced_ = 0;
  uint64_t missed_ = 0;
};

}  // namespace hil::canopen
