#pragma once
/// @file gimbal_device.hpp
/// The emulated gimbal-motor device: one or two torque-controlled axes. Protocol
/// (bus/devices/gimbal_pdo.hpp): the latest RPDO1 torque command applies at the next SYNC; each
/// SYNC is answered with the encoder angles (TPDO1) and the torques applied (TPDO2). Motor
/// model: torque clipped to the motor's limit, and no torque that drives an axis further into a
/// hard stop. Encoder: angle quantised to the encoder resolution. Passive: no I/O, no clock.

#include <linux/can.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "bus/devices/gimbal_pdo.hpp"

namespace hil::gimbal_driver {

struct Axis {
  double max_torque_Nm = std::numeric_limits<double>::infinity();  ///< [N m]
  double min_rad = -std::numeric_limits<double>::infinity();       ///< [rad] hard stop
  double max_rad = std::numeric_limits<double>::infinity();        ///< [rad] hard stop
  double encoder_lsb_rad = 1e-6;                                   ///< [rad] resolution
};

struct DeviceParams {
  uint8_t node_id = 1;
  std::size_t axis_count = 2;  ///< 1 or 2
  std::array<Axis, 2> axes{};
};

struct DeviceCounters {
  uint64_t syncs = 0, commands = 0, rejected = 0, limited = 0, at_stop = 0;
};

class GimbalMotorDevice {
 public:
  explicit GimbalMotorDevice(const DeviceParams& p) : p_(p) {}
  enum class FrameKind { ignored, command, sync, rejected };
  FrameKind on_frame(const can_frame& f, uint8_t* sync_counter) noexcept;
  /// At a SYNC: the torques [N m] the motors apply given the joint angles [rad].
  const std::array<double, 2>& apply(const std::array<double, 2>& angle_rad) noexcept;
  [[nodiscard]] can_frame angles_frame(const std::array<double, 2>& angle_rad) const noexcept;
  [[nodiscard]] can_frame applied_frame() const noexcept;
  [[nodiscard]] const DeviceCounters& counters() const noexcept { return counters_; }

 private:
  DeviceParams p_;
  DeviceCounters counters_;
  std::array<double, 2> command_{};
  std::array<double, 2> applied_{};
};

}  // namespace hil::gimbal_driver
