#include "bus/devices/thruster_valve_pdo.hpp"

#include <cmath>
#include <span>

#include "bus/devices/little_endian.hpp"

namespace hil::devices::valve {

namespace {

can_frame encode(uint32_t id, const OnTimes& t) noexcept {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = 8;
  for (std::size_t i = 0; i < kValvesPerPdo; ++i) {
    store_le16(std::span<uint8_t, 2>(f.data + 2 * i, 2), on_time_counts(t[i]));
  }
  return f;
}

std::optional<OnTimes> decode(uint32_t id, const can_frame& f) noexcept {
  if ((f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0 || f.can_id != id ||
      f.can_dlc != 8) {
    return std::nullopt;
  }
  OnTimes t{};
  for (std::size_t i = 0; i < kValvesPerPdo; ++i) {
    t[i] = load_le16(std::span<const uint8_t, 2>(f.data + 2 * i, 2)) * kOnTimeLsb_s;
  }
  return t;
}

}  // namespace

uint16_t on_time_counts(double on_time_s) noexcept {
  if (!(on_time_s > 0.0)) return 0;
  const double c = std::round(on_time_s / kOnTimeLsb_s);
  return c >= 65535.0 ? uint16_t{65535} : static_cast<uint16_t>(c);
}

can_frame encode_command(uint8_t node_id, int pdo, const OnTimes& t) noexcept {
  return encode(rpdo_cob_id(node_id, pdo), t);
}
std::optional<OnTimes> decode_command(uint8_t node_id, int pdo, const can_frame& f) noexcept {
  return decode(rpdo_cob_id(node_id, pdo), f);
}
can_frame encode_delivered(uint8_t node_id, int pdo, const OnTimes& t) noexcept {
  return encode(tpdo_cob_id(node_id, pdo), t);
}
std::optional<OnTimes> decode_delivered(uint8_t node_id, int pdo, const can_frame& f) noexcept {
  return decode(tpdo_cob_id(node_id, pdo), f);
}

}  // namespace hil::devices::valve
