#pragma once
/// @file device_model.hpp
/// The physics behind an emulated CANopen device. A DeviceModel is the NodeApplication of one
/// canopen::Node built from the device's EDS: commands arrive in the node's object dictionary
/// (RPDOs applied at SYNC, or SDO writes), the model steps its physics once per SYNC and writes
/// its measured objects back into the dictionary, and the node then samples the TPDOs from them.
///
/// One SYNC = one control tick. The runtime (canopen_device.hpp) calls, per SYNC frame:
///   begin_sync(tick) -> node.on_frame(SYNC) [-> on_sync -> step(tick, true, now)]
/// and, when the NMT state kept the node from processing the SYNC (stopped), step(tick, false,
/// now) itself: the physics goes on (a stopped drive outputs nothing) and the plant still gets
/// the device's effect for every tick.
///
/// No DDS, no I/O, no clock: plant inputs are set on the concrete model before the SYNC, its
/// physical effect is read after it. Tested alone with a Node and frames.

#include <cstdint>
#include <span>

#include "bus/canopen/node.hpp"

namespace hil::node {

class DeviceModel : public canopen::NodeApplication {
 public:
  /// The node this model serves (set once, before Node::boot).
  void attach(canopen::Node& n) noexcept { node_ = &n; }
  /// Marks the start of SYNC `tick` (SYNC n of the run is control tick n).
  void begin_sync(uint64_t tick) noexcept {
    tick_ = tick;
    synced_ = false;
  }
  /// True when the node ran on_sync (and so step) since begin_sync.
  [[nodiscard]] bool synced() const noexcept { return synced_; }

  /// One SYNC period of physics for `tick`. `enabled` is false when the node's NMT state kept
  /// it from processing the SYNC (stopped): the drive applies nothing, the physics goes on.
  /// Reads commands from node().od(), writes measured objects, raises / clears EMCYs.
  virtual void step(uint64_t tick, bool enabled, int64_t now_ns) noexcept = 0;

  void on_sync(uint8_t /*counter*/, int64_t now_ns) noexcept final {
    synced_ = true;
    step(tick_, true, now_ns);
  }

 protected:
  DeviceModel() = default;
  [[nodiscard]] canopen::Node& node() noexcept { return *node_; }
  [[nodiscard]] bool attached() const noexcept { return node_ != nullptr; }
  /// Raises `code` once while `active` holds and clears it when it stops holding; returns
  /// the new state. `latched` is the caller's memory of the condition.
  bool emcy_condition(bool active, bool& latched, uint16_t code, uint8_t register_bits,
                      std::span<const uint8_t> mfr, int64_t now_ns) noexcept {
    if (active && !latched) {
      (void)node().raise_emcy(code, register_bits, mfr, now_ns);
    } else if (!active && latched) {
      (void)node().clear_emcy(code, now_ns);
    }
    latched = active;
    return active;
  }

 private:
  canopen::Node* node_ = nullptr;
  uint64_t tick_ = 0;
  bool synced_ = false;
};

}  // namespace hil::node
