// hil-gimbal-driver: one emulated gimbal-motor device (one or two axes) on the CAN bus. CAN
// side: RPDO1 torque commands, SYNC, TPDO1 encoder angles, TPDO2 applied torques. Physical side
// (DDS): reads the joint angles from the plant's truth, publishes the torque each motor really
// applies as GimbalEffect.
#include <spdlog/spdlog.h>

#include "bus/can/channel.hpp"
#include "bus/devices/reaction_wheel_pdo.hpp"
#include "nodes/common/device_loop.hpp"
#include "nodes/gimbal_driver/gimbal_device.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& p = ctx.entry->gimbal_driver;
  const auto& sc = ctx.scenario.spacecraft;
  const bool lockstep = ctx.scenario.time.mode == config::TimeMode::lockstep;
  const int64_t period = ctx.scenario.time.control_period_ns;

  gimbal_driver::DeviceParams dp;
  dp.node_id = p.node_id;
  dp.axis_count = p.joint_indices.size();
  std::vector<const config::JointSpec*> specs;
  for (const auto& a : sc.appendages) {
    for (const auto& j : a.joints) specs.push_back(&j);
  }
  for (std::size_t i = 0; i < dp.axis_count; ++i) {
    const auto& j = *specs[static_cast<std::size_t>(p.joint_indices[i])];
    dp.axes[i].max_torque_Nm = j.max_torque_Nm;
    dp.axes[i].min_rad = j.min_rad;
    dp.axes[i].max_rad = j.max_rad;
  }
  gimbal_driver::GimbalMotorDevice dev(dp);

  auto can = can::open_channel(ctx.opts.can);
  const can_filter filters[] = {{devices::rw::kSyncCobId, CAN_SFF_MASK | CAN_EFF_FLAG},
                                {devices::gimbal::rpdo1_cob_id(p.node_id), CAN_SFF_MASK | CAN_EFF_FLAG}};
  can->set_filters(filters);
  node::TruthFollower truth(*ctx.participant);
  dds::Writer<msg::GimbalEffect> effect(*ctx.participant);
  std::string names;
  for (const auto& n : p.joints) names += (names.empty() ? "" : ", ") + n;
  ctx.health->publish(msg::NodeState::active, 0, "joints " + names);
  spdlog::info("gimbal motor [{}] on node id {} ({})", names, p.node_id, can->name());

  uint64_t tx_fail = 0;
  const int rc = node::run_device_loop(
      ctx, *can,
      [&](const can_frame& f, uint8_t* counter) { return node::verdict_of(dev.on_frame(f, counter)); },
      [&](uint64_t tick) {
        // The joint angles at this tick (the encoders read the plant).
        const auto& t = truth.at(tick, lockstep);
        std::array<double, 2> angle{};
        for (std::size_t i = 0; i < dp.axis_count; ++i) {
          angle[i] = t.joint_angle_rad[static_cast<std::size_t>(p.joint_indices[i])];
        }
        const auto& tau = dev.apply(angle);
        for (std::size_t i = 0; i < dp.axis_count; ++i) {
          msg::GimbalEffect e{};
          e.joint = static_cast<uint8_t>(p.joint_indices[i]);
          e.tick = tick;
          e.t_ns = static_cast<int64_t>(tick) * period;
          e.torque_Nm = tau[i];
          if (!effect.write(e)) ctx.health->count_error();
        }
        if (can->send(dev.angles_frame(angle)) != can::Status::ok ||
            can->send(dev.applied_frame()) != can::Status::ok) {
          ++tx_fail;
          ctx.health->count_error();
        }
      });
  const auto& c = dev.counters();
  ctx.metrics.counter("syncs", static_cast<double>(c.syncs));
  ctx.metrics.counter("commands", static_cast<double>(c.commands));
  ctx.metrics.counter("rejected_frames", static_cast<double>(c.rejected));
  ctx.metrics.counter("torque_limited", static_cast<double>(c.limited));
  ctx.metrics.counter("at_hard_stop", static_cast<double>(c.at_stop));
  ctx.metrics.counter("stale_truth", static_cast<double>(truth.stale()));
  ctx.metrics.counter("tx_failures", static_cast<double>(tx_fail));
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::gimbal_driver, run);
}
