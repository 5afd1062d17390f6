#pragma once
/// @file node.hpp
/// A CANopen slave: one object dictionary with NMT, heartbeat producer and consumer, SYNC
/// consumer (and producer when 0x1005 bit 30 is set), RPDOs/TPDOs, the default SDO server and
/// EMCY, wired together as CiA 301 describes. Passive: received frames and the current time are
/// pushed in (on_frame, on_tick); frames to send collect in tx(), which the caller drains onto
/// its CAN channel. No I/O, no threads, no clock.
///
/// Life cycle: construct (configure: validates the dictionary, throws std::invalid_argument
/// naming the object) -> boot(now) (reset node, boot-up message 0x700 + id [0x00], enters
/// pre-operational) -> NMT commands from the master. Reset node restores every default, reset
/// communication those of 0x1000..0x1FFF; both send a new boot-up message.
///
/// Services by NMT state (see nmt.hpp): SDO and SYNC in pre-operational and operational, PDOs
/// only in operational, EMCY frames in pre-operational and operational (recorded in 0x1003 in
/// every state), heartbeat in every state but initialising, NMT always.
///
/// At a SYNC the node, in this order, applies the synchronous RPDOs received since the previous
/// SYNC, calls NodeApplication::on_sync (where the device model updates its measured objects),
/// then samples and sends the synchronous TPDOs that are due.
///
/// EMCYs the stack raises itself: 0x8130 heartbeat consumer timeout (manufacturer byte 0 = node
/// id; cleared when every monitored node is back), 0x8210 RPDO shorter than its mapping, 0x8220
/// RPDO longer than its mapping, 0x8240 SYNC length not matching 0x1019, 0x8250 RPDO deadline
/// (event timer) missed. All set error register bit 4 (communication).
///
/// Write checks on communication objects (SDO abort codes): 0x1005/0x1014 29-bit or changed
/// while in use: value_range; 0x1016 entry with an invalid or duplicate node id: value_range;
/// 0x1019 changed while 0x1006 != 0: device_state, 1 or > 240: value_range; PDO objects: see
/// pdo.hpp; 0x1003: see emcy.hpp.
///
/// Real-time note: after construction, on_frame(), on_tick(), request_tpdo(), raise_emcy(),
/// clear_emcy() and boot() do not allocate, throw or block (proved by test_node). Not
/// thread-safe: call from one thread, or serialise.

#include <linux/can.h>

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "bus/canopen/emcy.hpp"
#include "bus/canopen/heartbeat.hpp"
#include "bus/canopen/nmt.hpp"
#include "bus/canopen/object_dictionary.hpp"
#include "bus/canopen/pdo.hpp"
#include "bus/canopen/queue.hpp"
#include "bus/canopen/sdo.hpp"
#include "bus/canopen/sync.hpp"
#include "bus/canopen/types.hpp"

namespace hil::canopen {

/// What the device model behind a node is told. Every callback runs inside on_frame / on_tick /
/// boot and must not block; the defaults do nothing.
class NodeApplication {
 public:
  virtual ~NodeApplication() = default;
  /// NMT state changed (including initialising -> pre-operational at boot-up).
  virtual void on_state_change(NmtState /*from*/, NmtState /*to*/, int64_t /*now_ns*/) noexcept {}
  /// Defaults were restored (reset_node or reset_communication), before the boot-up message.
  virtual void on_reset(NmtCommand /*which*/, int64_t /*now_ns*/) noexcept {}
  /// A SYNC (counter 0 = none), after synchronous RPDOs were applied, before TPDOs are sampled.
  virtual void on_sync(uint8_t /*counter*/, int64_t /*now_ns*/) noexcept {}
  /// RPDO n (1-based) was written to the dictionary.
  virtual void on_rpdo(unsigned /*n*/, int64_t /*now_ns*/) noexcept {}
  /// A heartbeat consumer event (0x1016 monitoring).
  virtual void on_heartbeat_event(const HeartbeatEvent& /*e*/) noexcept {}

 protected:
  NodeApplication() = default;
  NodeApplication(const NodeApplication&) = default;
  NodeApplication& operator=(const NodeApplication&) = default;
};

struct NodeConfig {
  uint8_t node_id = 1;                              ///< 1..127
  std::size_t tx_capacity = 64;                     ///< frames tx() holds before dropping
  int64_t sdo_timeout_ns = sdo::kDefaultTimeoutNs;  ///< [ns] SDO server segment timeout
};

struct NodeCounters {
  uint64_t frames = 0;        ///< frames pushed into on_frame
  uint64_t rejected = 0;      ///< malformed frames addressed to the node
  uint64_t blocked = 0;       ///< frames for a service the NMT state does not allow
  uint64_t nmt_commands = 0;  ///< NMT commands applied to this node
  uint64_t syncs = 0;         ///< SYNCs processed (received or produced)
  uint64_t sync_length_errors = 0;
  uint64_t heartbeats_sent = 0;
  uint64_t boot_ups = 0;
};

/// The identity object 0x1018.
struct Identity {
  uint32_t vendor_id = 0;
  uint32_t product_code = 0;
  uint32_t revision = 0;
  uint32_t serial = 0;
};

class Node final : private PdoListener {
 public:
  /// Takes the dictionary (freezes it) and configures every service from it. Requires 0x1000,
  /// 0x1001, 0x1018; uses the optional communication objects present. `app` may be null and
  /// must outlive the node. Throws std::invalid_argument for an invalid node id or dictionary.
  Node(ObjectDictionary od, const NodeConfig& config, NodeApplication* app = nullptr);
  ~Node() override = default;
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;
  Node(Node&&) = delete;
  Node& operator=(Node&&) = delete;

  /// Power-on: reset node at `now_ns`, boot-up message, pre-operational. Calling it again is a
  /// local reset node.
  void boot(int64_t now_ns) noexcept;

  /// Pushes a received frame. Returns what the node did with it.
  [[nodiscard]] RxResult on_frame(const can_frame& f, int64_t now_ns) noexcept;
  /// Runs timers (heartbeat, SYNC producer, TPDO event/inhibit, RPDO deadline, SDO timeout,
  /// heartbeat consumer, deferred EMCY) up to `now_ns`. Call at least as often as the finest
  /// period configured.
  void on_tick(int64_t now_ns) noexcept;

  /// Application event for TPDO n (see PdoService::request); false unless operational.
  [[nodiscard]] bool request_tpdo(unsigned n, int64_t now_ns) noexcept;
  /// Raises / clears an EMCY (see EmcyProducer). mfr: up to 5 manufacturer bytes.
  bool raise_emcy(uint16_t code, uint8_t register_bits, std::span<const uint8_t> mfr,
                  int64_t now_ns) noexcept;
  bool clear_emcy(uint16_t code, int64_t now_ns) noexcept;
  /// While set, SDO downloads to index >= 0x2000 are refused with local_control.
  void set_local_control(bool on) noexcept { sdo_.set_local_control(on); }

  [[nodiscard]] NmtState state() const noexcept { return nmt_.state(); }
  [[nodiscard]] uint8_t node_id() const noexcept { return node_id_; }
  [[nodiscard]] ObjectDictionary& od() noexcept { return od_; }
  [[nodiscard]] const ObjectDictionary& od() const noexcept { return od_; }
  /// Frames to send, oldest first; the caller pops them.
  [[nodiscard]] FrameQueue& tx() noexcept { return tx_; }
  [[nodiscard]] const NodeCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const PdoCounters& pdo_counters() const noexcept { return pdo_.counters(); }
  [[nodiscard]] const SdoServerCounters& sdo_counters() const noexcept { return sdo_.counters(); }
  [[nodiscard]] const HeartbeatConsumer& heartbeat_consumer() const noexcept {
    return hb_consumer_;
  }
  [[nodiscard]] const EmcyProducer& emcy() const noexcept { return emcy_; }
  [[nodiscard]] const PdoService& pdo() const noexcept { return pdo_; }

  [[nodiscard]] uint32_t device_type() const noexcept;
  [[nodiscard]] Identity identity() const noexcept;
  /// 0x1008 manufacturer device name (empty when absent); valid until 0x1008 is written.
  [[nodiscard]] std::string_view device_name() const noexcept;

 private:
  void on_rpdo_applied(unsigned n, bool exact_length, int64_t now_ns) noexcept override;
  void on_pdo_error(uint16_t emcy_code, unsigned n, int64_t now_ns) noexcept override;

  void install_hooks();
  void reset(bool full, int64_t now_ns) noexcept;
  void apply_nmt(const NmtRequest& r, int64_t now_ns) noexcept;
  void process_sync(uint8_t counter, int64_t now_ns) noexcept;
  void drain_heartbeat_events() noexcept;
  void refresh_sync_producer(int64_t now_ns) noexcept;
  void load_heartbeat_consumer() noexcept;
  [[nodiscard]] bool allowed(Service s) const noexcept { return service_allowed(state(), s); }
  [[nodiscard]] uint32_t sync_cob_id() const noexcept;
  [[nodiscard]] uint8_t sync_overflow() const noexcept;

  ObjectDictionary od_;
  uint8_t node_id_;
  NodeApplication* app_;
  FrameQueue tx_;
  NmtSlave nmt_;
  HeartbeatProducer hb_producer_;
  HeartbeatConsumer hb_consumer_;
  HeartbeatEventQueue hb_events_;
  SyncProducer sync_producer_;
  SdoServer sdo_;
  EmcyProducer emcy_;
  PdoService pdo_;
  NodeCounters counters_;
  int64_t now_ns_ = 0;                   // time of the frame / tick being processed (hooks see it)
  const SubObject* sync_cob_ = nullptr;  // 0x1005
  const SubObject* sync_period_ = nullptr;    // 0x1006
  const SubObject* sync_overflow_ = nullptr;  // 0x1019
  const SubObject* hb_time_ = nullptr;        // 0x1017
};

}  // namespace hil::canopen
