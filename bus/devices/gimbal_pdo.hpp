#pragma once
/// @file gimbal_pdo.hpp
/// Two-axis gimbal-motor process data on the CAN bus, laid out as CANopen (CiA 301) PDOs.
///
/// | frame | COB-ID       | dlc | bytes 0-3 (int32 LE)            | bytes 4-7 (int32 LE)         |
/// |-------|--------------|-----|---------------------------------|------------------------------|
/// | RPDO1 | 0x200 + node | 8   | axis 0 motor torque [1e-6 N m]  | axis 1 motor torque          |
/// | TPDO1 | 0x180 + node | 8   | axis 0 encoder angle [1e-6 rad] | axis 1 encoder angle         |
/// | TPDO2 | 0x280 + node | 8   | axis 0 applied torque [1e-6 N m]| axis 1 applied torque        |
///
/// The device applies the latest RPDO1 at the next SYNC and answers each SYNC with TPDO1 and
/// TPDO2. Pure functions, no allocation; decoders return std::nullopt for a frame that is not
/// theirs or is malformed.

#include <linux/can.h>

#include <array>
#include <cstdint>
#include <optional>

namespace hil::devices::gimbal {

inline constexpr double kTorqueLsb_Nm = 1e-6;
inline constexpr double kAngleLsb_rad = 1e-6;
using Pair = std::array<double, 2>;

[[nodiscard]] constexpr uint32_t rpdo1_cob_id(uint8_t node) noexcept { return 0x200u + node; }
[[nodiscard]] constexpr uint32_t tpdo1_cob_id(uint8_t node) noexcept { return 0x180u + node; }
[[nodiscard]] constexpr uint32_t tpdo2_cob_id(uint8_t node) noexcept { return 0x280u + node; }

[[nodiscard]] can_frame encode_torque_command(uint8_t node, const Pair& torque_Nm) noexcept;
[[nodiscard]] std::optional<Pair> decode_torque_command(uint8_t node, const can_frame& f) noexcept;
[[nodiscard]] can_frame encode_angles(uint8_t node, const Pair& angle_rad) noexcept;
[[nodiscard]] std::optional<Pair> decode_angles(uint8_t node, const can_frame& f) noexcept;
[[nodiscard]] can_frame encode_applied(uint8_t node, const Pair& torque_Nm) noexcept;
[[nodiscard]] std::optional<Pair> decode_applied(uint8_t node, const can_frame& f) noexcept;

}  // namespace hil::devices::gimbal
