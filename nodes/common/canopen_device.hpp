#pragma once
/// @file canopen_device.hpp
/// The process runtime of every emulated CANopen device: a canopen::Node built from the
/// device's EDS (config/devices/*.eds) with a DeviceModel as its application, on one CAN
/// channel. It boots the node (boot-up message, pre-operational: the gateway starts it), pushes
/// every received frame and the monotonic time into it, sends what it queues (heartbeat, SDO
/// answers, EMCY, TPDOs), and numbers the SYNCs: SYNC n of the run is control tick n (checked
/// against the SYNC counter when there is one).
///
/// Around each SYNC the caller's hooks run outside the stack's callbacks: `before_sync(tick)`
/// reads the plant (it may wait, in lockstep, for the plant's state of that tick) and sets the
/// model's inputs; `after_sync(tick)` publishes the model's physical effect. When the node is
/// stopped (NMT) the model still steps (see device_model.hpp), so the plant gets an effect for
/// every tick.
///
/// Power cuts (the generic "power off" fault, DevicePower in device_model.hpp): when the model
/// asks for one (DeviceModel::request_power_off, e.g. on an SDO write to its fault object), the
/// device goes dead at once: no frame leaves it (the pending answer to that write included, no
/// heartbeat, TPDO or EMCY, nothing on the redundant bus), received frames other than SYNC are
/// dropped, and every SYNC still numbers a tick, runs the hooks and steps the model with
/// enabled = false and powered() false (the physics goes on, the plant gets an effect for
/// every tick). When the requested wall time is over, the node reboots as at power-on (reset
/// node: dictionary defaults, boot-up message, pre-operational; the gateway starts it again).
/// Counted in the metrics: power_cuts, power_cycles, syncs_while_powered_off,
/// frames_ignored_while_powered_off, frames_dropped_by_power_cut.
///
/// Bus-off (the CAN fault `can_bus_off`, a test hook): a device whose EDS declares object
/// 0x2FF0 (UNSIGNED32, rw, "CAN controller bus-off test hook [us]") goes bus-off when it is
/// written N > 0 over SDO, as its CAN controller would after its transmit error counter passed
/// 255: at once (the answer to that write is lost with anything else queued), nothing leaves
/// the node and the node is given no frame (a bus-off controller takes no part in the bus),
/// for N us of wall time; the minimum a real controller needs is 128 occurrences of 11
/// recessive bits (1.408 ms at 1 Mbit/s), which the gateway enforces. The application goes on
/// meanwhile: every SYNC still numbers a tick, runs the hooks and steps the model, enabled as
/// the node's NMT state says (its last setpoints stay applied: the error behaviour of 0x1029 is
/// not modelled, the node keeps its NMT state). On recovery the node resumes (heartbeat
/// producer first) and sends EMCY 0x8140 "recovered from bus-off" (register 0x11: generic +
/// communication), reset at the next SYNC; 0x2FF0 reads 0 again. The object is the
/// testbed's, not a CiA object: a real device would be driven bus-off by error frames.
/// Counted: bus_offs, frames_ignored_while_bus_off, frames_dropped_by_bus_off.
///
/// Error frames (the CAN fault `can_error_frames`, a test hook): a device whose EDS declares
/// object 0x2FF1 (UNSIGNED16, rw, "CAN transmit error test hook [per mille]") has that fraction
/// of its transmissions corrupted on the wire (a disturbed transceiver), each destroyed by an
/// error frame and retried by the controller, and follows ISO 11898-1's fault confinement: its
/// transmit error counter rises by 8 per error and falls by 1 per frame sent; at 128 the node is
/// error passive (EMCY 0x8120 "CAN in error passive mode", reset when it falls back below), past
/// 255 it goes bus-off for the minimum recovery (1.408 ms) as above and starts again at 0. The
/// error frames themselves are not put on the wire (neither backend carries them from user
/// space). Counted: error_frames, error_passive_entries, bus_offs_by_errors.
///
/// Bus redundancy (--can-redundant, scenario can.redundant; ECSS-E-ST-50-15C style): the node is
/// on both buses (can::RedundantChannel) and talks on one, the active bus, starting on the
/// nominal one (--can). Every heartbeat goes out on both, so the master knows the node is
/// reachable on the other; everything else is sent and heard on the active bus only (frames
/// heard on the standby bus are counted, not processed). Heartbeat-based toggling, by object
/// 0x2F10 (kBusRedundancy; the master writes it and the 0x1016 entry at configuration):
///   sub1 the master's node id, sub2 Ntoggle (the most toggles; 0 = never), sub3 Ctoggle (toggles
///   so far, ro), sub4 the active bus (0 nominal, 1 redundant, ro).
/// When the master's heartbeat has not been heard on the active bus for its 0x1016 consumer
/// time, the node toggles to the other bus (while Ctoggle < Ntoggle) and the window starts again
/// there; the stack's own consumer raises EMCY 0x8130 for the missed heartbeat, sent on the new
/// bus. The emulation's clock goes on meanwhile: a SYNC heard on the standby bus steps the model
/// as a tick (no PDO: the node is not talking there), and in lockstep, while the active bus is
/// silent (no master heartbeat for 300 ms) and the plant has waited 300 ms for this device's
/// effect of the next tick, the device steps that tick by itself. After either, the SYNC counter
/// names the tick. Counted: bus_toggles, active_bus_at_end, frames_ignored_on_standby_bus,
/// syncs_heard_on_standby_bus, syncs_missed_self_stepped.
///
/// Run-time faults are counted and logged (throttled), never fatal: malformed frames addressed
/// to the node, SYNC counter mismatches, send failures. Counters go into the metrics file.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>

#include "bus/can/channel.hpp"
#include "bus/can/redundant_channel.hpp"
#include "bus/canopen/eds.hpp"
#include "bus/canopen/node.hpp"
#include "nodes/common/device_profile.hpp"
#include "nodes/common/device_model.hpp"
#include "nodes/common/node_runtime.hpp"

namespace hil::node {

class CanopenDevice {
 public:
  /// Builds the node's dictionary from `eds` (the device profile's, already parsed) for
  /// `node_id` (throws canopen::EdsError / std::invalid_argument naming the object), opens the
  /// context's CAN channel with filters for the node's frames, builds the node and attaches
  /// `model`. The model's configure() may run after this and before run().
  CanopenDevice(NodeContext& ctx, const canopen::Eds& eds, uint8_t node_id, DeviceModel& model);
  ~CanopenDevice();
  CanopenDevice(const CanopenDevice&) = delete;
  CanopenDevice& operator=(const CanopenDevice&) = delete;

  [[nodiscard]] canopen::Node& node() noexcept { return *node_; }
  [[nodiscard]] can::Channel& channel() noexcept { return *can_; }

  /// Boots the node and serves the bus until stop_requested(). Returns 0 at a stop, 1 when the
  /// CAN channel closed.
  int run(const std::function<void(uint64_t tick)>& before_sync,
          const std::function<void(uint64_t tick)>& after_sync);

 private:
  void drain() noexcept;

  NodeContext& ctx_;
  DeviceModel& model_;
  std::unique_ptr<can::Channel> can_;
  can::RedundantChannel* pair_ = nullptr;  // can_ itself with a redundant bus, else null
  uint64_t redundant_heartbeats_ = 0;
  std::unique_ptr<canopen::Node> node_;
  uint64_t tx_failures_ = 0;
  uint32_t bus_off_request_us_ = 0;  // set by the 0x2FF0 write hook (or the error frames), taken by run()
  // Error frames (0x2FF1): returns false when the node went bus-off trying to send `f`.
  bool transmit_errors(const can_frame& f) noexcept;
  uint16_t error_rate_pm_ = 0;  // per mille of the transmissions hit, set by the 0x2FF1 write hook
  uint32_t tec_ = 0;            // transmit error counter
  bool error_passive_ = false;
  uint64_t tx_tries_ = 0, error_frames_ = 0, error_passives_ = 0, error_bus_offs_ = 0;
};

/// Index of the device runtime's bus-off test hook (see CanopenDevice).
inline constexpr uint16_t kBusOffTestHook = 0x2FF0;
/// Index of the device runtime's error-frame test hook (see CanopenDevice).
inline constexpr uint16_t kErrorFrameTestHook = 0x2FF1;
/// The shortest bus-off: 128 x 11 recessive bits at 1 Mbit/s [us], rounded up.
inline constexpr uint32_t kBusOffMinUs = 1408;
/// Index of the bus-redundancy record (see CanopenDevice).
inline constexpr uint16_t kBusRedundancy = config::kBusRedundancyObject;

}  // namespace hil::node
