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
/// With a redundant bus (--can-redundant, scenario can.redundant) every heartbeat also goes out
/// on it, so the gateway knows the device is reachable there (ECSS-E-ST-50-15C bus monitoring);
/// the traffic stays on the nominal bus.
///
/// Run-time faults are counted and logged (throttled), never fatal: malformed frames addressed
/// to the node, SYNC counter mismatches, send failures. Counters go into the metrics file.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>

#include "bus/can/channel.hpp"
#include "bus/canopen/eds.hpp"
#include "bus/canopen/node.hpp"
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
  std::unique_ptr<can::Channel> redundant_;  // heartbeats only; null without a redundant bus
  uint64_t redundant_heartbeats_ = 0;
  std::unique_ptr<canopen::Node> node_;
  uint64_t tx_failures_ = 0;
  uint32_t bus_off_request_us_ = 0;  // set by the 0x2FF0 write hook, taken by run()
};

/// Index of the device runtime's bus-off test hook (see CanopenDevice).
inline constexpr uint16_t kBusOffTestHook = 0x2FF0;

}  // namespace hil::node
