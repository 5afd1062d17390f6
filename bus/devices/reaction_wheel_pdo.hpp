#pragma once
/// @file reaction_wheel_pdo.hpp
/// Reaction-wheel process data on the CAN bus, laid out as CANopen (CiA 301) PDOs so that a
/// CANopen device can take an emulated one's place:
///
/// | frame | COB-ID        | dlc | bytes 0-3 (int32, LE)          | bytes 4-7 (int32, LE)        |
/// |-------|---------------|-----|--------------------------------|------------------------------|
/// | SYNC  | 0x080         | 0/1 | [counter 1..240]               |                              |
/// | RPDO1 | 0x200 + node  | 8   | torque command [1e-6 N m]      | reserved, 0                  |
/// | TPDO1 | 0x180 + node  | 8   | measured speed [1e-3 rad/s]    | applied torque [1e-6 N m]    |
///
/// A device applies the latest RPDO1 at the next SYNC and answers each SYNC with one TPDO1.
/// Decoders return std::nullopt for a frame that is not theirs or is malformed (wrong dlc, RTR,
/// extended id, non-zero reserved bytes): the caller counts and logs the rejection.
/// Pure functions, no allocation, no I/O.

#include <linux/can.h>

#include <cstdint>
#include <optional>

namespace hil::devices::rw {

inline constexpr uint32_t kSyncCobId = 0x080;
[[nodiscard]] constexpr uint32_t rpdo1_cob_id(uint8_t node_id) noexcept { return 0x200u + node_id; }
[[nodiscard]] constexpr uint32_t tpdo1_cob_id(uint8_t node_id) noexcept { return 0x180u + node_id; }

inline constexpr double kTorqueLsb_Nm = 1e-6;    ///< [N m] per count
inline constexpr double kSpeedLsb_rad_s = 1e-3;  ///< [rad/s] per count

struct Command {
  double torque_Nm = 0.0;  ///< [N m] commanded motor torque
};
struct Telemetry {
  double speed_rad_s = 0.0;  ///< [rad/s] tachometer speed
  double torque_Nm = 0.0;    ///< [N m] torque applied over the last SYNC period
};

/// Quantise to the wire resolution (round to nearest, saturate at int32).
[[nodiscard]] int32_t quantize(double value, double lsb) noexcept;

[[nodiscard]] can_frame encode_sync(uint8_t counter) noexcept;  ///< counter 0 = no counter byte
/// The SYNC counter (0 when absent) or nullopt when the frame is not a valid SYNC.
[[nodiscard]] std::optional<uint8_t> decode_sync(const can_frame& f) noexcept;

[[nodiscard]] can_frame encode_command(uint8_t node_id, const Command& c) noexcept;
[[nodiscard]] std::optional<Command> decode_command(uint8_t node_id, const can_frame& f) noexcept;

[[nodiscard]] can_frame encode_telemetry(uint8_t node_id, const Telemetry& t) noexcept;
[[nodiscard]] std::optional<Telemetry> decode_telemetry(uint8_t node_id, const can_frame& f) noexcept;

/// SYNC counter for control tick k: 1..240 cycling (CiA 301 synchronous counter overflow 240).
[[nodiscard]] constexpr uint8_t sync_counter_for_tick(uint64_t tick) noexcept {
  return static_cast<uint8_t>(tick % 240u + 1u);
}

}  // namespace hil::devices::rw
