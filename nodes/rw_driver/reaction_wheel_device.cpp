#include "nodes/rw_driver/reaction_wheel_device.hpp"

#include <algorithm>

namespace hil::rw_driver {

ReactionWheelDevice::FrameKind ReactionWheelDevice::on_frame(const can_frame& f,
                                                             uint8_t* sync_counter) noexcept {
  const uint32_t id = f.can_id & CAN_EFF_MASK;
  if (id == devices::rw::kSyncCobId && (f.can_id & CAN_EFF_FLAG) == 0) {
    const auto c = devices::rw::decode_sync(f);
    if (!c) {
      ++counters_.rejected;
      return FrameKind::rejected;
    }
    ++counters_.syncs;
    if (sync_counter) *sync_counter = *c;
    return FrameKind::sync;
  }
  if (id == devices::rw::rpdo1_cob_id(p_.node_id) && (f.can_id & CAN_EFF_FLAG) == 0) {
    const auto c = devices::rw::decode_command(p_.node_id, f);
    if (!c) {
      ++counters_.rejected;
      return FrameKind::rejected;
    }
    ++counters_.commands;
    command_Nm_ = c->torque_Nm;
    return FrameKind::command;
  }
  return FrameKind::ignored;
}

double ReactionWheelDevice::apply(double speed_rad_s) noexcept {
  double tau = std::clamp(command_Nm_, -p_.max_torque_Nm, p_.max_torque_Nm);
  // At the speed limit the controller cannot push the rotor further.
  if ((speed_rad_s >= p_.max_speed_rad_s && tau > 0.0) ||
      (speed_rad_s <= -p_.max_speed_rad_s && tau < 0.0)) {
    tau = 0.0;
  }
  if (tau != command_Nm_) ++counters_.saturations;
  applied_Nm_ = tau;
  return tau;
}

can_frame ReactionWheelDevice::telemetry(double speed_rad_s) const noexcept {
  return devices::rw::encode_telemetry(p_.node_id, {speed_rad_s, applied_Nm_});
}

}  // namespace hil::rw_driver
