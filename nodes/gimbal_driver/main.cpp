// hil-gimbal-driver: one emulated two-axis gimbal drive on the CAN bus (one process per node
// id), a CANopen device built from config/devices/gimbal_motor.eds with the drive physics of
// GimbalMotorModel (parameters: the device profile's `model:`, joint limits from the spacecraft
// file). CAN side: NMT, heartbeat, SDO (the gateway sets the control mode), RPDO position /
// rate / torque commands, TPDO encoder angles, rates and torques after each SYNC, EMCY. Physical
// side (DDS): joint angles and rates from the plant's truth in, the torque the drive puts on
// each joint out (GimbalEffect).
#include <spdlog/spdlog.h>

#include <cmath>

#include "nodes/common/canopen_device.hpp"
#include "nodes/common/truth_follower.hpp"
#include "nodes/gimbal_driver/gimbal_model.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& p = ctx.entry->gimbal_driver;
  const auto& sc = ctx.scenario.spacecraft;
  const bool lockstep = ctx.scenario.time.mode == config::TimeMode::lockstep;
  const int64_t period = ctx.scenario.time.control_period_ns;
  const std::size_t axes = p.joint_indices.size();

  const auto profile = config::load_device_profile(p.profile_file, config::DeviceKind::gimbal_motor, p.node_id, axes);
  auto params = gimbal_driver::load_gimbal_params(profile.model_node());
  params.axis_count = axes;
  std::vector<const config::JointSpec*> specs;
  for (const auto& a : sc.appendages) {
    for (const auto& j : a.joints) specs.push_back(&j);
  }
  for (std::size_t i = 0; i < axes; ++i) {
    const auto& j = *specs[static_cast<std::size_t>(p.joint_indices[i])];
    if (std::isfinite(j.max_torque_Nm)) params.axes[i].max_torque_Nm = j.max_torque_Nm;
    if (std::isfinite(j.min_rad)) params.axes[i].min_rad = j.min_rad;
    if (std::isfinite(j.max_rad)) params.axes[i].max_rad = j.max_rad;
  }
  gimbal_driver::GimbalMotorModel model(params, static_cast<double>(period) * 1e-9);
  node::CanopenDevice dev(ctx, profile.eds, p.node_id, model);
  model.configure();

  // Real time: a SYNC waits up to a quarter period (wall) for the plant state of its tick.
  node::TruthFollower truth(*ctx.participant, std::chrono::nanoseconds(static_cast<int64_t>(static_cast<double>(period) / 4.0 / ctx.scenario.time.time_scale)));
  dds::Writer<msg::GimbalEffect> effect(*ctx.participant);
  std::string names;
  for (const auto& n : p.joints) names += (names.empty() ? "" : ", ") + n;
  ctx.health->publish(msg::NodeState::active, 0, "joints " + names);
  spdlog::info("gimbal drive [{}] on node id 0x{:02x} ({}), profile {}", names, p.node_id, dev.channel().name(),
               p.profile_file.string());

  const int rc = dev.run(
      [&](uint64_t tick) {
        // The encoders and the stops see the plant's joints at this tick.
        const auto& t = truth.at(tick, lockstep);
        if (!truth.valid()) return;
        for (std::size_t i = 0; i < axes; ++i) {
          const auto j = static_cast<std::size_t>(p.joint_indices[i]);
          model.set_joint_state(i, t.joint_angle_rad[j], t.joint_rate_rad_s[j]);
        }
      },
      [&](uint64_t tick) {
        for (std::size_t i = 0; i < axes; ++i) {
          msg::GimbalEffect e{};
          e.joint = static_cast<uint8_t>(p.joint_indices[i]);
          e.tick = tick;
          e.t_ns = static_cast<int64_t>(tick) * period;
          e.torque_Nm = model.joint_torque_Nm(i);
          if (!effect.write(e)) ctx.health->count_error();
        }
      });
  const auto& c = model.counters();
  ctx.metrics.counter("torque_limited", static_cast<double>(c.torque_limited));
  ctx.metrics.counter("rate_cut", static_cast<double>(c.rate_cut));
  ctx.metrics.counter("at_hard_stop", static_cast<double>(c.at_hard_stop));
  ctx.metrics.counter("jammed", static_cast<double>(c.jammed));
  ctx.metrics.counter("emcy_raised", static_cast<double>(c.emcy_raised));
  ctx.metrics.counter("stale_truth", static_cast<double>(truth.stale()));
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::gimbal_driver, run);
}
