#include "nodes/thruster_driver/valve_device.hpp"

#include <algorithm>

#include "bus/devices/reaction_wheel_pdo.hpp"

namespace hil::thruster_driver {

namespace dv = devices::valve;

ThrusterValveDevice::FrameKind ThrusterValveDevice::on_frame(const can_frame& f,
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
  for (int pdo = 0; pdo < 2; ++pdo) {
    if (id != dv::rpdo_cob_id(p_.node_id, pdo)) continue;
    const auto t = dv::decode_command(p_.node_id, pdo, f);
    if (!t) {
      ++counters_.rejected;
      return FrameKind::rejected;
    }
    for (std::size_t i = 0; i < dv::kValvesPerPdo; ++i) {
      pending_[static_cast<std::size_t>(pdo) * dv::kValvesPerPdo + i] = (*t)[i];
    }
    ++counters_.commands;
    return FrameKind::command;
  }
  return FrameKind::ignored;
}

const std::array<double, dv::kMaxValves>& ThrusterValveDevice::fire() noexcept {
  constexpr double kG0 = 9.80665;
  for (std::size_t i = 0; i < dv::kMaxValves; ++i) {
    double t = i < p_.valve_count ? pending_[i] : 0.0;
    const Valve& v = p_.valves[i];
    if (t > 0.0 && t + 1e-12 < v.min_on_time_s) {
      ++counters_.below_min;
      t = 0.0;
    }
    if (t > p_.period_s) {
      ++counters_.clipped;
      t = p_.period_s;
    }
    delivered_[i] = t;
    if (t > 0.0) {
      ++counters_.cycles[i];
      const double impulse = v.thrust_N * t * v.nozzles;
      counters_.impulse_Ns += impulse;
      if (v.isp_s > 0.0) counters_.propellant_kg += impulse / (v.isp_s * kG0);
    }
    pending_[i] = 0.0;
  }
  return delivered_;
}

can_frame ThrusterValveDevice::telemetry(int pdo) const noexcept {
  dv::OnTimes t{};
  for (std::size_t i = 0; i < dv::kValvesPerPdo; ++i) {
    t[i] = delivered_[static_cast<std::size_t>(pdo) * dv::kValvesPerPdo + i];
  }
  return dv::encode_delivered(p_.node_id, pdo, t);
}

}  // namespace hil::thruster_driver
