#include "bus/devices/gimbal_pdo.hpp"

#include <span>

#include "bus/devices/little_endian.hpp"
#include "bus/devices/reaction_wheel_pdo.hpp"

namespace hil::devices::gimbal {

namespace {

can_frame encode(uint32_t id, const Pair& v, double lsb) noexcept {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = 8;
  store_le32s(std::span<uint8_t, 4>(f.data, 4), rw::quantize(v[0], lsb));
  store_le32s(std::span<uint8_t, 4>(f.data + 4, 4), rw::quantize(v[1], lsb));
  return f;
}

std::optional<Pair> decode(uint32_t id, const can_frame& f, double lsb) noexcept {
  if ((f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0 || f.can_id != id ||
      f.can_dlc != 8) {
    return std::nullopt;
  }
  return Pair{load_le32s(std::span<const uint8_t, 4>(f.data, 4)) * lsb,
              load_le32s(std::span<const uint8_t, 4>(f.data + 4, 4)) * lsb};
}

}  // namespace

can_frame encode_torque_command(uint8_t node, const Pair& t) noexcept {
  return encode(rpdo1_cob_id(node), t, kTorqueLsb_Nm);
}
std::optional<Pair> decode_torque_command(uint8_t node, const can_frame& f) noexcept {
  return decode(rpdo1_cob_id(node), f, kTorqueLsb_Nm);
}
can_frame encode_angles(uint8_t node, const Pair& a) noexcept {
  return encode(tpdo1_cob_id(node), a, kAngleLsb_rad);
}
std::optional<Pair> decode_angles(uint8_t node, const can_frame& f) noexcept {
  return decode(tpdo1_cob_id(node), f, kAngleLsb_rad);
}
can_frame encode_applied(uint8_t node, const Pair& t) noexcept {
  return encode(tpdo2_cob_id(node), t, kTorqueLsb_Nm);
}
std::optional<Pair> decode_applied(uint8_t node, const can_frame& f) noexcept {
  return decode(tpdo2_cob_id(node), f, kTorqueLsb_Nm);
}

}  // namespace hil::devices::gimbal
