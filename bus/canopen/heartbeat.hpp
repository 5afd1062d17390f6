#pragma once
/// @file heartbeat.hpp
/// Heartbeat producer (object 0x1017, producer heartbeat time [ms]) and consumer (object 0x1016,
/// entries (node id << 16) | consumer time [ms]), CiA 301 §7.2.8.3.2.
///
/// Producer: after the boot-up message, one heartbeat every period (drift-free: the next one is
/// due one period after the previous due time; after a stall longer than a period it restarts
/// from now). Period 0 disables it.
///
/// Consumer: tracks the NMT state of a set of nodes from their boot-up and heartbeat messages.
/// Monitoring of a node starts with its first heartbeat (a boot-up message restarts it, waiting
/// for the next heartbeat). A heartbeat not received within the consumer time is reported once,
/// as a timeout event whose late_ns is how far past the deadline the check ran
/// (now - (last heartbeat + consumer time)); the heartbeat that ends the silence is reported as
/// `resumed` with its own lateness. Consumer time 0 tracks the state without a deadline.
///
/// Events are appended to a caller-owned fixed queue (a full queue drops and counts them).
/// Real-time note: on_frame(), on_tick(), set() and the producer do not allocate or block;
/// add() is configure time.

#include <linux/can.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "bus/canopen/nmt.hpp"
#include "bus/canopen/queue.hpp"
#include "bus/canopen/types.hpp"

namespace hil::canopen {

class HeartbeatProducer {
 public:
  explicit HeartbeatProducer(uint8_t node_id) noexcept : node_id_(node_id) {}

  /// (Re)starts the timer at `now_ns` with `period_ms` [ms]: the first heartbeat is due one
  /// period later. 0 stops it.
  void start(int64_t now_ns, uint16_t period_ms) noexcept;

  /// Appends a heartbeat carrying `state` when one is due. Returns true if one was appended.
  bool on_tick(int64_t now_ns, NmtState state, FrameQueue& out) noexcept;

  [[nodiscard]] uint16_t period_ms() const noexcept { return period_ms_; }
  /// [ns] when the next heartbeat is due (meaningless while period_ms() == 0).
  [[nodiscard]] int64_t next_due_ns() const noexcept { return next_ns_; }

 private:
  uint8_t node_id_;
  uint16_t period_ms_ = 0;
  int64_t next_ns_ = 0;
};

enum class HeartbeatEventKind : uint8_t {
  boot_up,        ///< boot-up message received (the node is now pre-operational)
  state_changed,  ///< a heartbeat carried a state other than the last one seen
  timeout,        ///< no heartbeat within the consumer time; late_ns = now - deadline
  resumed,        ///< first heartbeat after a timeout; late_ns = its receipt - the deadline
};

struct HeartbeatEvent {
  HeartbeatEventKind kind;
  uint8_t node_id;
  NmtState state;     ///< state after the event (last known state for a timeout)
  NmtState previous;  ///< state before the event
  int64_t t_ns;       ///< [ns] time of the frame or of the check that found the timeout
  int64_t late_ns;    ///< [ns] timeout / resumed: lateness past the deadline; 0 otherwise
};

using HeartbeatEventQueue = FixedQueue<HeartbeatEvent>;

class HeartbeatConsumer {
 public:
  /// Room for `max_nodes` monitored nodes (allocated now).
  explicit HeartbeatConsumer(std::size_t max_nodes);

  /// Configure time: monitors `node_id` with `consumer_ms` [ms] (0 = track state only).
  /// Throws std::invalid_argument for an invalid node id, a node already present, or no room.
  void add(uint8_t node_id, uint16_t consumer_ms);

  /// Run time (e.g. a 0x1016 write): sets the consumer time of `node_id`, adding it if there is
  /// room; consumer_ms 0 with remove = true forgets the node. False when there is no room.
  [[nodiscard]] bool set(uint8_t node_id, uint16_t consumer_ms, bool remove = false) noexcept;
  /// Forgets every node.
  void clear() noexcept { n_ = 0; }

  /// Handles a boot-up/heartbeat frame of a tracked node. ignored: not a heartbeat COB-ID or an
  /// untracked node; rejected: tracked node, malformed frame (dlc != 1 or unknown state byte).
  [[nodiscard]] RxResult on_frame(const can_frame& f, int64_t now_ns,
                                  HeartbeatEventQueue& events) noexcept;

  /// Reports timeouts that have occurred by `now_ns`.
  void on_tick(int64_t now_ns, HeartbeatEventQueue& events) noexcept;
  /// Stall guard, off (0) by default: when on_tick() comes more than `gap_ns` after the
  /// previous one, the consumer itself was not running (a stalled or starved host, an emulated
  /// machine frozen for a moment) and cannot tell silence over the span it did not watch: every
  /// deadline moves by that span instead of expiring at once. Counted in stalls().
  void set_stall_guard(int64_t gap_ns) noexcept { stall_guard_ns_ = gap_ns; }
  [[nodiscard]] uint64_t stalls() const noexcept { return stalls_; }

  /// Last known state of `node_id`; nullopt when untracked or nothing received yet.
  [[nodiscard]] std::optional<NmtState> state(uint8_t node_id) const noexcept;
  /// True while `node_id` is in a reported, not yet resumed timeout.
  [[nodiscard]] bool timed_out(uint8_t node_id) const noexcept;
  /// [ns] when the last boot-up or heartbeat of `node_id` came (the caller's clock, as given to
  /// on_frame(); unlike the deadline, not moved by the stall guard); nullopt: none yet.
  [[nodiscard]] std::optional<int64_t> last_heard_ns(uint8_t node_id) const noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return n_; }
  [[nodiscard]] uint64_t timeouts() const noexcept { return timeouts_; }

 private:
  struct Entry {
    uint8_t node_id = 0;
    uint16_t consumer_ms = 0;
    bool seen = false;        // any boot-up/heartbeat received
    bool monitoring = false;  // a heartbeat received since the last boot-up
    bool timed_out = false;
    NmtState state = NmtState::initialising;
    int64_t last_ns = 0;   // the deadline's base (moved by the stall guard)
    int64_t heard_ns = 0;  // the last frame's time
  };
  [[nodiscard]] Entry* entry(uint8_t node_id) noexcept;
  [[nodiscard]] const Entry* entry(uint8_t node_id) const noexcept;

  std::vector<Entry> entries_;
  std::size_t n_ = 0;
  uint64_t timeouts_ = 0;
  int64_t stall_guard_ns_ = 0;
  int64_t last_tick_ns_ = 0;
  uint64_t stalls_ = 0;
};

/// Value of a 0x1016 sub-object: (node id << 16) | consumer time [ms].
[[nodiscard]] constexpr uint32_t heartbeat_consumer_entry(uint8_t node_id,
                                                          uint16_t consumer_ms) noexcept {
  return (static_cast<uint32_t>(node_id) << 16) | consumer_ms;
}

}  // namespace hil::canopen
