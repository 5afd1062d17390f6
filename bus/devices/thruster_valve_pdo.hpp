#pragma once
/// @file thruster_valve_pdo.hpp
/// Thruster-valve process data on the CAN bus, laid out as CANopen (CiA 301) PDOs. One valve
/// device drives up to 8 valves; valves 0-3 travel in PDO1, valves 4-7 in PDO2.
///
/// | frame | COB-ID       | dlc | content                                                   |
/// |-------|--------------|-----|-----------------------------------------------------------|
/// | RPDO1 | 0x200 + node | 8   | on-time command, valves 0-3, uint16 LE each [100 us]      |
/// | RPDO2 | 0x300 + node | 8   | on-time command, valves 4-7                               |
/// | TPDO1 | 0x180 + node | 8   | on-time delivered in the last SYNC period, valves 0-3     |
/// | TPDO2 | 0x280 + node | 8   | on-time delivered, valves 4-7                             |
///
/// An on-time counts from the SYNC that applies it. A device applies the latest RPDOs at the next
/// SYNC (and clears them: a command is one firing, never repeated) and answers each SYNC with
/// its TPDOs. Pure functions, no allocation, no I/O; decoders return std::nullopt for a frame
/// that is not theirs or is malformed.

#include <linux/can.h>

#include <array>
#include <cstdint>
#include <optional>

namespace hil::devices::valve {

inline constexpr std::size_t kValvesPerPdo = 4;
inline constexpr std::size_t kMaxValves = 8;
inline constexpr double kOnTimeLsb_s = 100e-6;  ///< [s] per count
inline constexpr double kMaxOnTime_s = 65535 * kOnTimeLsb_s;

[[nodiscard]] constexpr uint32_t rpdo_cob_id(uint8_t node_id, int pdo) noexcept {
  return (pdo == 0 ? 0x200u : 0x300u) + node_id;
}
[[nodiscard]] constexpr uint32_t tpdo_cob_id(uint8_t node_id, int pdo) noexcept {
  return (pdo == 0 ? 0x180u : 0x280u) + node_id;
}

/// Four valves' on-times [s] of one PDO.
using OnTimes = std::array<double, kValvesPerPdo>;

/// On-time in counts: rounded to nearest, negative and NaN give 0, saturates at 65535.
[[nodiscard]] uint16_t on_time_counts(double on_time_s) noexcept;

/// pdo 0 carries valves 0-3, pdo 1 valves 4-7.
[[nodiscard]] can_frame encode_command(uint8_t node_id, int pdo, const OnTimes& t) noexcept;
[[nodiscard]] std::optional<OnTimes> decode_command(uint8_t node_id, int pdo,
                                                    const can_frame& f) noexcept;
[[nodiscard]] can_frame encode_delivered(uint8_t node_id, int pdo, const OnTimes& t) noexcept;
[[nodiscard]] std::optional<OnTimes> decode_delivered(uint8_t node_id, int pdo,
                                                      const can_frame& f) noexcept;

}  // namespace hil::devices::valve
