#pragma once
/// @file device_bridge.hpp
/// What the gateway knows of one CAN device, built from its profile (config/devices/*.yaml) and
/// EDS: which RPDO frames carry which command fields, which TPDO frames carry which telemetry
/// fields, in which units. No code here knows a device's objects: a profile for another device
/// (a real wheel with a CiA 402 torque object, say) changes the frames, not this file.
///
/// Per control tick: encode_commands() gives the RPDOs that carry at least one bound command
/// (mapped objects without a binding are sent as 0, dummies as 0). Per received frame:
/// on_tpdo() decodes the bound telemetry fields into telemetry(). The device answers every SYNC
/// with one set of synchronous TPDOs (transmission type 1) in order, so the n-th complete set
/// (sets(), counted from 0) answers the n-th SYNC the gateway sent, however late it arrives
/// (the gateway moves the count on with resync() when sets were lost: answer_lateness.hpp). A
/// synchronous TPDO arriving twice before its set is complete means one of the set was lost: the
/// set is given up (incomplete_sets()) and the new frame starts the next one.
///
/// Run time: no allocation (frames and tables are sized at construction).

#include <linux/can.h>

#include <array>
#include <cstdint>
#include <vector>

#include "bus/canopen/pdo_layout.hpp"
#include "nodes/common/scenario.hpp"

namespace hil::can_gateway {

inline constexpr std::size_t kMaxChannels = 8;

/// Command fields a device can be bound to (device_profile.hpp), per channel.
enum class CommandField : uint8_t { torque_Nm, on_time_s };
/// Telemetry fields, per channel.
enum class TelemetryField : uint8_t { speed_rad_s, torque_Nm, status, on_time_s, cycles, angle_rad, rate_rad_s };
inline constexpr std::size_t kTelemetryFields = 7;

struct ChannelCommands {
  std::array<double, kMaxChannels> torque_Nm{};
  std::array<double, kMaxChannels> on_time_s{};
};

struct ChannelTelemetry {
  std::array<std::array<double, kMaxChannels>, kTelemetryFields> v{};
  [[nodiscard]] double get(TelemetryField f, std::size_t c) const noexcept {
    return v[static_cast<std::size_t>(f)][c];
  }
};

class DeviceBridge {
 public:
  /// Throws config::ConfigError when the profile's layouts cannot be built (already checked by
  /// load_device_profile, so only on inconsistent input).
  explicit DeviceBridge(const config::GatewayDevice& device);

  [[nodiscard]] const config::GatewayDevice& device() const noexcept { return *device_; }
  [[nodiscard]] uint8_t node_id() const noexcept { return device_->node_id; }

  /// The RPDO frames for one tick's commands (valid until the next call). `saturated` counts
  /// values that did not fit their object.
  [[nodiscard]] const std::vector<can_frame>& encode_commands(const ChannelCommands& c) noexcept;
  [[nodiscard]] uint64_t saturated() const noexcept { return saturated_; }

  /// True when `id` (11-bit) is one of this device's TPDOs that carries a bound field.
  [[nodiscard]] bool owns(uint32_t id) const noexcept;
  /// After a complete set was used: collect the next one.
  void next_set() noexcept {
    received_mask_ = 0;
    ++sets_;
  }
  /// The device missed SYNCs (it was silent, then rebooted): the set it sends next answers
  /// SYNC number `n`; a half-collected set is dropped.
  void resync(uint64_t n) noexcept {
    received_mask_ = 0;
    sets_ = n;
  }
  /// Sets completed or given up so far = the index of the SYNC the set being collected answers.
  [[nodiscard]] uint64_t sets() const noexcept { return sets_; }
  [[nodiscard]] uint64_t incomplete_sets() const noexcept { return incomplete_; }
  /// Decodes a TPDO of this device; false (nothing changed) when it is shorter than its mapping
  /// or not this device's.
  [[nodiscard]] bool on_tpdo(const can_frame& f) noexcept;
  /// Every synchronous TPDO with a bound field of the current set has arrived.
  [[nodiscard]] bool tick_complete() const noexcept {
    return sync_mask_ != 0 && (received_mask_ & sync_mask_) == sync_mask_;
  }
  [[nodiscard]] bool has_synchronous_telemetry() const noexcept { return sync_mask_ != 0; }
  [[nodiscard]] const ChannelTelemetry& telemetry() const noexcept { return telemetry_; }
  /// TPDO COB-IDs with a bound field (for CAN filters).
  [[nodiscard]] std::vector<uint32_t> tpdo_ids() const;

 private:
  struct Bound {
    canopen::PdoEntry entry;
    uint8_t field;  // CommandField or TelemetryField
    uint8_t channel;
    double scale;
  };
  struct Frame {
    canopen::PdoLayout layout;
    std::vector<Bound> bound;
  };
  const config::GatewayDevice* device_;
  std::vector<Frame> rpdos_;  // with at least one bound command
  std::vector<Frame> tpdos_;  // with at least one bound telemetry field
  std::vector<can_frame> out_;
  ChannelTelemetry telemetry_{};
  uint32_t sync_mask_ = 0;      // bit i: tpdos_[i] is synchronous every SYNC
  uint32_t received_mask_ = 0;
  uint64_t sets_ = 0;
  uint64_t incomplete_ = 0;
  uint64_t saturated_ = 0;
};

}  // namespace hil::can_gateway
