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
///
/// Power supply (the generic "power off" fault): a model may ask for its device's supply to be
/// cut for a while (request_power_off, e.g. from a write hook on its fault-injection object).
/// DevicePower (below) is the switch the runtime drives, the same way in every device process
/// and in the tests: after each frame the node processed (and after each step) it takes the
/// request; from then until the time is up the device is dead:
///   - the node gets no frame and no on_tick: no heartbeat, TPDO, SDO answer or EMCY goes out
///     (the answer to the write that cut the power is dropped with anything else the node had
///     queued since the last drain: the supply was gone before it left);
///   - each SYNC still numbers a tick and steps the physics: begin_sync(tick), then
///     step(tick, false, now) with powered() false, so the plant gets an effect every tick;
///   - at the end (wall time, `now_ns` of update()): on_power(true) (the model drops its
///     volatile electronics state and whatever the power cycle clears), then Node::boot: reset
///     node (dictionary defaults, on_reset), boot-up message, pre-operational, as at power-on.

#include <cstddef>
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

  /// False while the device's supply is cut (see the file comment); step() is then called with
  /// enabled = false and should apply no drive at all.
  [[nodiscard]] bool powered() const noexcept { return powered_; }
  /// The pending request's off time [ns] (0: none), and forgets it. For DevicePower.
  [[nodiscard]] int64_t take_power_off_request() noexcept {
    const int64_t off = power_off_request_ns_;
    power_off_request_ns_ = 0;
    return off;
  }
  /// The supply went off (`on` false) or came back (`on` true, before Node::boot). For
  /// DevicePower; calls on_power.
  void set_powered(bool on, int64_t now_ns) noexcept {
    powered_ = on;
    on_power(on, now_ns);
  }

 protected:
  DeviceModel() = default;
  /// Asks for the supply to be cut now, for `off_ns` [ns] of wall time (> 0; a second request
  /// before it is taken replaces the first; ignored while already off).
  void request_power_off(int64_t off_ns) noexcept {
    if (off_ns > 0 && powered_) power_off_request_ns_ = off_ns;
  }
  /// The supply went off / came back (see set_powered). Default: nothing.
  virtual void on_power(bool /*on*/, int64_t /*now_ns*/) noexcept {}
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
  bool powered_ = true;
  int64_t power_off_request_ns_ = 0;
};

/// The supply switch of one device (see the file comment): the device runtime and the tests
/// drive a node and its model through it. No clock of its own: times are the caller's
/// (monotonic wall time in the runtime). Real-time safe (no allocation, nothing throws).
class DevicePower {
 public:
  DevicePower(canopen::Node& node, DeviceModel& model) noexcept : node_(node), model_(model) {}

  /// Call after every frame given to the node and after every step (and, while off, at least
  /// every few ms). Powered: takes a pending cut and applies it (drops the node's queued
  /// frames, model off). Off: when `now_ns` has reached the end of the cut, powers up
  /// (model on, Node::boot at `now_ns`: the boot-up frame is queued). Returns powered().
  bool update(int64_t now_ns) noexcept {
    if (on_) {
      const int64_t off = model_.take_power_off_request();
      if (off > 0) {
        on_ = false;
        on_at_ns_ = now_ns + off;
        ++cuts_;
        dropped_ += node_.tx().size();
        node_.tx().clear();
        model_.set_powered(false, now_ns);
      }
    } else if (now_ns >= on_at_ns_) {
      on_ = true;
      ++cycles_;
      (void)model_.take_power_off_request();
      model_.set_powered(true, now_ns);
      node_.boot(now_ns);
    }
    return on_;
  }

  /// While off, the runtime's SYNC: the tick's physics with the drive dead.
  void sync_while_off(uint64_t tick, int64_t now_ns) noexcept {
    model_.begin_sync(tick);
    model_.step(tick, false, now_ns);
  }
  /// While off: drops whatever the node queued (nothing leaves a dead device); returns how many.
  std::size_t discard_tx() noexcept {
    const std::size_t n = node_.tx().size();
    node_.tx().clear();
    dropped_ += n;
    return n;
  }

  [[nodiscard]] bool on() const noexcept { return on_; }
  /// [ns] when the device powers up again (meaningful while off).
  [[nodiscard]] int64_t on_at_ns() const noexcept { return on_at_ns_; }
  [[nodiscard]] uint64_t cuts() const noexcept { return cuts_; }      ///< power cuts applied
  [[nodiscard]] uint64_t cycles() const noexcept { return cycles_; }  ///< power-ups after a cut
  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_; }

 private:
  canopen::Node& node_;
  DeviceModel& model_;
  bool on_ = true;
  int64_t on_at_ns_ = 0;
  uint64_t cuts_ = 0;
  uint64_t cycles_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace hil::node
