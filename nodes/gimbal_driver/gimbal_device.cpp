#include "nodes/gimbal_driver/gimbal_device.hpp"

#include <algorithm>

#include "bus/devices/reaction_wheel_pdo.hpp"

namespace hil::gimbal_driver {

GimbalMotorDevice::FrameKind GimbalMotorDevice::on_frame(const can_frame& f,
                                                         uint8_t* sync_counter) noexcept {
  if ((f.can_id & CAN_EFF_FLAG) != 0) return FrameKind::ignored;
  const uint32_t id = f.can_id & CAN_SFF_MASK;
  if (id == devices::rw::kSyncCobId) {
    const auto c = devices::rw::decode_sync(f);
    if (!c) {
      ++counters_.rejected;
      return FrameKind::rejected;
    }
    ++counters_.syncs;
    if (sync_counter) *sync_counter = *c;
    return FrameKind::sync;
  }
  if (id == devices::gimbal::rpdo1_cob_id(p_.node_id)) {
    const auto t = devices::gimbal::decode_torque_command(p_.node_id, f);
    if (!t) {
      ++counters_.rejected;
      return FrameKind::rejected;
    }
    command_ = *t;
    ++counters_.commands;
    return FrameKind::command;
  }
  return FrameKind::ignored;
}

const std::array<double, 2>& GimbalMotorDevice::apply(const std::array<double, 2>& angle) noexcept {
  for (std::size_t i = 0; i < 2; ++i) {
    if (i >= p_.axis_count) {
      applied_[i] = 0.0;
      continue;
    }
    const Axis& a = p_.axes[i];
    double tau = std::clamp(command_[i], -a.max_torque_Nm, a.max_torque_Nm);
    if (tau != command_[i]) ++counters_.limited;
    if ((angle[i] >= a.max_rad && tau > 0.0) || (angle[i] <= a.min_rad && tau < 0.0)) {
      tau = 0.0;  // at a hard stop the motor cannot drive further into it
      ++counters_.at_stop;
    }
    applied_[i] = tau;
  }
  return applied_;
}

can_frame GimbalMotorDevice::angles_frame(const std::array<double, 2>& angle) const noexcept {
  std::array<double, 2> q{};
  for (std::size_t i = 0; i < p_.axis_count && i < 2; ++i) {
    const double lsb = p_.axes[i].encoder_lsb_rad;
    q[i] = lsb > 0.0 ? std::round(angle[i] / lsb) * lsb : angle[i];
  }
  return devices::gimbal::encode_angles(p_.node_id, q);
}

can_frame GimbalMotorDevice::applied_frame() const noexcept {
  return devices::gimbal::encode_applied(p_.node_id, applied_);
}

}  // namespace hil::gimbal_driver
