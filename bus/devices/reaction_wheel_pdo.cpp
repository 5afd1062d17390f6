#include "bus/devices/reaction_wheel_pdo.hpp"

#include <cmath>
#include <limits>
#include <span>

#include "bus/devices/little_endian.hpp"

namespace hil::devices::rw {

namespace {

bool is_plain_standard(const can_frame& f) noexcept {
  return (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) == 0;
}

std::span<uint8_t, 4> word(can_frame& f, std::size_t at) noexcept {
  return std::span<uint8_t, 4>(f.data + at, 4);
}
std::span<const uint8_t, 4> word(const can_frame& f, std::size_t at) noexcept {
  return std::span<const uint8_t, 4>(f.data + at, 4);
}

can_frame blank(uint32_t id, uint8_t dlc) noexcept {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = dlc;
  return f;
}

}  // namespace

int32_t quantize(double value, double lsb) noexcept {
  const double c = std::round(value / lsb);
  if (!(c == c)) return 0;  // NaN
  if (c >= static_cast<double>(std::numeric_limits<int32_t>::max())) {
    return std::numeric_limits<int32_t>::max();
  }
  if (c <= static_cast<double>(std::numeric_limits<int32_t>::min())) {
    return std::numeric_limits<int32_t>::min();
  }
  return static_cast<int32_t>(c);
}

can_frame encode_sync(uint8_t counter) noexcept {
  can_frame f = blank(kSyncCobId, counter ? 1 : 0);
  f.data[0] = counter;
  return f;
}

std::optional<uint8_t> decode_sync(const can_frame& f) noexcept {
  if (!is_plain_standard(f) || f.can_id != kSyncCobId || f.can_dlc > 1) return std::nullopt;
  if (f.can_dlc == 0) return uint8_t{0};
  if (f.data[0] == 0 || f.data[0] > 240) return std::nullopt;
  return f.data[0];
}

can_frame encode_command(uint8_t node_id, const Command& c) noexcept {
  can_frame f = blank(rpdo1_cob_id(node_id), 8);
  store_le32s(word(f, 0), quantize(c.torque_Nm, kTorqueLsb_Nm));
  store_le32(word(f, 4), 0);
  return f;
}

std::optional<Command> decode_command(uint8_t node_id, const can_frame& f) noexcept {
  if (!is_plain_standard(f) || f.can_id != rpdo1_cob_id(node_id) || f.can_dlc != 8) {
    return std::nullopt;
  }
  if (load_le32(word(f, 4)) != 0) return std::nullopt;
  return Command{static_cast<double>(load_le32s(word(f, 0))) * kTorqueLsb_Nm};
}

can_frame encode_telemetry(uint8_t node_id, const Telemetry& t) noexcept {
  can_frame f = blank(tpdo1_cob_id(node_id), 8);
  store_le32s(word(f, 0), quantize(t.speed_rad_s, kSpeedLsb_rad_s));
  store_le32s(word(f, 4), quantize(t.torque_Nm, kTorqueLsb_Nm));
  return f;
}

std::optional<Telemetry> decode_telemetry(uint8_t node_id, const can_frame& f) noexcept {
  if (!is_plain_standard(f) || f.can_id != tpdo1_cob_id(node_id) || f.can_dlc != 8) {
    return std::nullopt;
  }
  return Telemetry{static_cast<double>(load_le32s(word(f, 0))) * kSpeedLsb_rad_s,
                   static_cast<double>(load_le32s(word(f, 4))) * kTorqueLsb_Nm};
}

}  // namespace hil::devices::rw
