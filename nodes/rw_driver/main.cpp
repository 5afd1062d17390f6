// hil-rw-driver: one emulated reaction-wheel device on the CAN bus (one process per node id).
// CAN side: RPDO1 commands, SYNC, TPDO1 telemetry. Physical side (DDS): reads the rotor speed
// from the plant's truth, publishes the torque it really applies as WheelEffect.
#include <spdlog/spdlog.h>

#include "bus/can/channel.hpp"
#include "nodes/common/device_loop.hpp"
#include "nodes/rw_driver/reaction_wheel_device.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& p = ctx.entry->rw_driver;
  const auto& wheel = ctx.scenario.spacecraft.wheels[static_cast<std::size_t>(p.wheel_index)];
  const bool lockstep = ctx.scenario.time.mode == config::TimeMode::lockstep;
  const int64_t period = ctx.scenario.time.control_period_ns;

  rw_driver::ReactionWheelDevice dev({p.node_id, wheel.max_torque_Nm, wheel.max_speed_rad_s});
  auto can = can::open_channel(ctx.opts.can);
  const can_filter filters[] = {{devices::rw::kSyncCobId, CAN_SFF_MASK | CAN_EFF_FLAG},
                                {devices::rw::rpdo1_cob_id(p.node_id), CAN_SFF_MASK | CAN_EFF_FLAG}};
  can->set_filters(filters);

  node::TruthFollower truth(*ctx.participant);
  dds::Writer<msg::WheelEffect> effect(*ctx.participant);
  ctx.health->publish(msg::NodeState::active, 0, "wheel " + p.wheel);
  spdlog::info("reaction wheel '{}' on node id {} ({}), limits {} N m, {} rad/s", p.wheel,
               p.node_id, can->name(), wheel.max_torque_Nm, wheel.max_speed_rad_s);

  uint64_t tx_fail = 0;
  const int rc = node::run_device_loop(
      ctx, *can,
      [&](const can_frame& f, uint8_t* counter) { return node::verdict_of(dev.on_frame(f, counter)); },
      [&](uint64_t tick) {
        // The rotor speed at this tick (the tachometer reads the plant).
        const auto& t = truth.at(tick, lockstep);
        const double speed = truth.valid() ? t.wheel_speed_rad_s[static_cast<std::size_t>(p.wheel_index)] : 0.0;
        msg::WheelEffect e{};
        e.wheel = static_cast<uint8_t>(p.wheel_index);
        e.tick = tick;
        e.t_ns = static_cast<int64_t>(tick) * period;
        e.torque_Nm = dev.apply(speed);
        if (!effect.write(e)) ctx.health->count_error();
        if (can->send(dev.telemetry(speed)) != can::Status::ok) {
          ++tx_fail;
          ctx.health->count_error();
        }
      });
  const auto& c = dev.counters();
  ctx.metrics.counter("syncs", static_cast<double>(c.syncs));
  ctx.metrics.counter("commands", static_cast<double>(c.commands));
  ctx.metrics.counter("rejected_frames", static_cast<double>(c.rejected));
  ctx.metrics.counter("saturations", static_cast<double>(c.saturations));
  ctx.metrics.counter("stale_truth", static_cast<double>(truth.stale()));
  ctx.metrics.counter("tx_failures", static_cast<double>(tx_fail));
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::rw_driver, run);
}
