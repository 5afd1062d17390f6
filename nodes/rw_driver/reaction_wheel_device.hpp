#pragma once
/// @file reaction_wheel_device.hpp
/// The emulated reaction-wheel device: its command/telemetry protocol on CAN (RPDO1 torque
/// command applied at the next SYNC, TPDO1 speed and torque answered to each SYNC) and its
/// torque and speed limits. Passive: frames and the rotor speed are pushed in, the applied
/// torque and frames to send come out; no I/O, no clock, no allocation.

#include <linux/can.h>

#include <cstdint>

#include "bus/devices/reaction_wheel_pdo.hpp"

namespace hil::rw_driver {

struct DeviceParams {
  uint8_t node_id = 1;
  double max_torque_Nm = 0.1;      ///< [N m] motor torque limit
  double max_speed_rad_s = 600.0;  ///< [rad/s] no torque that would spin the rotor further past it
};

struct DeviceCounters {
  uint64_t commands = 0;     ///< RPDO1 accepted
  uint64_t syncs = 0;        ///< SYNC received
  uint64_t rejected = 0;     ///< frames for this device that were malformed
  uint64_t saturations = 0;  ///< SYNC periods where a limit cut the command
};

class ReactionWheelDevice {
 public:
  explicit ReactionWheelDevice(const DeviceParams& p) : p_(p) {}

  enum class FrameKind { ignored, command, sync, rejected };

  /// Feeds one received frame. For a SYNC, *sync_counter receives its counter (0 if none).
  FrameKind on_frame(const can_frame& f, uint8_t* sync_counter) noexcept;

  /// At a SYNC: applies the latest command within the limits given the rotor speed; returns the
  /// torque [N m] the motor really applies over the coming period.
  double apply(double speed_rad_s) noexcept;

  /// The TPDO1 answering this SYNC.
  [[nodiscard]] can_frame telemetry(double speed_rad_s) const noexcept;

  [[nodiscard]] const DeviceCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] double commanded_torque() const noexcept { return command_Nm_; }
  [[nodiscard]] const DeviceParams& params() const noexcept { return p_; }

 private:
  DeviceParams p_;
  DeviceCounters counters_;
  double command_Nm_ = 0.0;
  double applied_Nm_ = 0.0;
};

}  // namespace hil::rw_driver
