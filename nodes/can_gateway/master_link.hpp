#pragma once
/// @file master_link.hpp
/// A canopen::Master on a CAN channel, shared by the gateway's threads (one receives frames, one
/// runs the boot sequence and the control ticks) and used by `hil can sdo`: frames in under a
/// lock, timers and sending under the same lock, and blocking SDO transfers with a deadline for
/// configuration time (boot, command line). Not for the real-time path: the blocking calls wait.

#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "bus/can/channel.hpp"
#include "bus/canopen/master.hpp"

namespace hil::can_gateway {

struct SdoReply {
  bool ok = false;
  std::string error;          ///< why not ("SDO abort 0x06020000: object does not exist", "timeout")
  std::vector<uint8_t> data;  ///< upload: the bytes read
};

class MasterLink {
 public:
  /// `idle(ms)` is called while a blocking call waits: sleep (when another thread feeds frames)
  /// or receive-and-feed (single-threaded tools).
  MasterLink(can::Channel& channel, canopen::Master& master, std::function<void(int ms)> idle);

  /// Thread-safe: pushes a received frame into the master.
  canopen::RxResult feed(const can_frame& f, int64_t now_ns);
  /// Thread-safe: runs the master's timers and sends what it queued.
  void service(int64_t now_ns);
  /// Thread-safe: queues and sends an NMT command.
  void send_nmt(canopen::NmtCommand c, uint8_t node_id, int64_t now_ns);
  /// Thread-safe: the oldest master event, false when none.
  bool pop_event(canopen::MasterEvent& out);
  /// Thread-safe: a slave's last known NMT state.
  [[nodiscard]] std::optional<canopen::NmtState> state(uint8_t node_id);
  /// Thread-safe: when a slave's last boot-up or heartbeat came [ns, feed()'s clock].
  [[nodiscard]] std::optional<int64_t> last_heard_ns(uint8_t node_id);

  /// Blocking SDO upload / download (expedited or segmented, as the size needs).
  SdoReply upload(uint8_t node_id, uint16_t index, uint8_t sub, int timeout_ms);
  SdoReply download(uint8_t node_id, uint16_t index, uint8_t sub, const std::vector<uint8_t>& data,
                    int timeout_ms);

  [[nodiscard]] uint64_t send_failures() const noexcept { return send_failures_; }
  [[nodiscard]] uint64_t frames_sent() const noexcept { return frames_sent_; }

 private:
  void flush_locked();
  SdoReply wait_sdo(uint8_t node_id, uint32_t sequence_before, int timeout_ms);

  can::Channel& channel_;
  canopen::Master& master_;
  std::function<void(int)> idle_;
  std::mutex mutex_;
  uint64_t send_failures_ = 0;
  uint64_t frames_sent_ = 0;
};

}  // namespace hil::can_gateway
