#pragma once
/// @file master.hpp
/// The master side of a CANopen network, for the CAN gateway and command-line tools: NMT
/// commands, state tracking and heartbeat monitoring of many slaves, one SDO client per slave,
/// a SYNC producer, an optional heartbeat of its own, and EMCY decoding. Passive like Node:
/// frames and time are pushed in; frames to send collect in tx(), events in events().
///
/// Events (MasterEvent, oldest first; a full queue drops and counts):
///   heartbeat     boot-up, state change, timeout (with lateness), resumed (see heartbeat.hpp)
///   emcy          an EMCY from a known slave (decoded)
///   sdo_finished  a transfer of a slave's SDO client ended (result in `sdo`; data in
///                 sdo(node)->data() until the next transfer on that client)
///
/// Real-time note: after configuration (constructor, add_slave) nothing allocates, throws or
/// blocks. Not thread-safe: one thread pushes frames and ticks (or serialise).

#include <linux/can.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "bus/canopen/emcy.hpp"
#include "bus/canopen/heartbeat.hpp"
#include "bus/canopen/nmt.hpp"
#include "bus/canopen/queue.hpp"
#include "bus/canopen/sdo.hpp"
#include "bus/canopen/sync.hpp"
#include "bus/canopen/types.hpp"

namespace hil::canopen {

struct MasterConfig {
  uint8_t node_id = 0;        ///< own node id for its heartbeat (0 = no heartbeat)
  uint16_t heartbeat_ms = 0;  ///< [ms] own producer heartbeat time (0 = none)
  std::size_t max_slaves = 16;
  std::size_t tx_capacity = 256;  ///< frames
  std::size_t event_capacity = 64;
  std::size_t sdo_buffer_bytes = 1024;  ///< per slave client
  int64_t sdo_timeout_ns = sdo::kDefaultTimeoutNs;
  uint32_t sync_cob_id = kSyncCobIdDefault;
  uint32_t sync_period_us = 0;  ///< [us] 0 = SYNC only by produce_sync()
  uint8_t sync_overflow = 0;    ///< 0 = no counter byte, 2..240
};

enum class MasterEventKind : uint8_t { heartbeat, emcy, sdo_finished };

struct MasterEvent {
  MasterEventKind kind = MasterEventKind::heartbeat;
  uint8_t node_id = 0;
  int64_t t_ns = 0;            ///< [ns]
  HeartbeatEvent heartbeat{};  ///< kind heartbeat
  EmcyMessage emcy{};          ///< kind emcy
  SdoResult sdo{};             ///< kind sdo_finished
};

class Master {
 public:
  /// Throws std::invalid_argument for a heartbeat with an invalid node id or zero capacities.
  explicit Master(const MasterConfig& config);
  Master(const Master&) = delete;
  Master& operator=(const Master&) = delete;

  /// Configure time: tracks `node_id`, monitoring its heartbeat with `heartbeat_consumer_ms`
  /// [ms] (0 = track state only), and gives it an SDO client. Throws std::invalid_argument
  /// for an invalid or repeated node id, or more than max_slaves.
  void add_slave(uint8_t node_id, uint16_t heartbeat_consumer_ms);

  /// Starts the periodic schedules (own heartbeat, SYNC if sync_period_us > 0) at `now_ns`.
  void start(int64_t now_ns) noexcept;

  /// Queues an NMT command for `node_id` (0 = all nodes).
  void send_nmt(NmtCommand command, uint8_t node_id) noexcept;
  /// Queues one SYNC now (for a gateway that drives SYNC from its control tick).
  void produce_sync() noexcept { sync_.produce(tx_); }

  /// The SDO client of a slave, nullptr for a node never added.
  [[nodiscard]] SdoClient* sdo(uint8_t node_id) noexcept;

  /// Pushes a received frame: heartbeats, EMCYs and SDO responses of known slaves are handled.
  [[nodiscard]] RxResult on_frame(const can_frame& f, int64_t now_ns) noexcept;
  /// Heartbeat deadlines, SDO timeouts, SYNC and own heartbeat schedules.
  void on_tick(int64_t now_ns) noexcept;
  /// The heartbeat consumer's stall guard (HeartbeatConsumer::set_stall_guard).
  void set_heartbeat_stall_guard(int64_t gap_ns) noexcept { consumer_.set_stall_guard(gap_ns); }
  [[nodiscard]] uint64_t heartbeat_stalls() const noexcept { return consumer_.stalls(); }

  /// Last known NMT state of a slave (nullopt: unknown node or nothing heard yet).
  [[nodiscard]] std::optional<NmtState> slave_state(uint8_t node_id) const noexcept {
    return consumer_.state(node_id);
  }
  [[nodiscard]] bool slave_timed_out(uint8_t node_id) const noexcept {
    return consumer_.timed_out(node_id);
  }
  /// [ns] when the slave's last boot-up or heartbeat came; nullopt: none yet.
  [[nodiscard]] std::optional<int64_t> slave_last_heard_ns(uint8_t node_id) const noexcept {
    return consumer_.last_heard_ns(node_id);
  }

  [[nodiscard]] FrameQueue& tx() noexcept { return tx_; }
  [[nodiscard]] FixedQueue<MasterEvent>& events() noexcept { return events_; }
  [[nodiscard]] SyncProducer& sync() noexcept { return sync_; }
  [[nodiscard]] uint64_t rejected() const noexcept { return rejected_; }

 private:
  void forward_heartbeat_events() noexcept;
  void report_sdo(std::size_t i, int64_t now_ns) noexcept;

  MasterConfig config_;
  FrameQueue tx_;
  FixedQueue<MasterEvent> events_;
  HeartbeatConsumer consumer_;
  HeartbeatEventQueue hb_events_;
  HeartbeatProducer heartbeat_;
  SyncProducer sync_;
  std::vector<std::unique_ptr<SdoClient>> clients_;
  std::vector<uint32_t> reported_;  // last SdoResult::sequence reported, per client
  uint64_t rejected_ = 0;
};

}  // namespace hil::canopen
