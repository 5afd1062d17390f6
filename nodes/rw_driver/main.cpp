// hil-rw-driver: one emulated reaction-wheel device on the CAN bus (one process per node id).
// CAN side: RPDO1 commands, SYNC, TPDO1 telemetry. Physical side (DDS): reads the rotor speed
// from the plant's truth, publishes the torque it really applies as WheelEffect.
#include <spdlog/spdlog.h>

#include "bus/can/channel.hpp"
#include "nodes/common/node_runtime.hpp"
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

  dds::Reader<msg::TruthState> truth(*ctx.participant);
  dds::Writer<msg::WheelEffect> effect(*ctx.participant);
  dds::WaitSet truth_ws(*ctx.participant);
  truth_ws.attach(truth);
  ctx.health->publish(msg::NodeState::active, 0, "wheel " + p.wheel);
  spdlog::info("reaction wheel '{}' on node id {} ({}), limits {} N m, {} rad/s", p.wheel,
               p.node_id, can->name(), wheel.max_torque_Nm, wheel.max_speed_rad_s);

  msg::TruthState latest{};
  bool have_truth = false;
  auto drain = [&] {
    msg::TruthState t{};
    while (truth.take(t)) {
      latest = t;
      have_truth = true;
    }
  };
  uint64_t tick = 0, counter_mismatch = 0, stale_truth = 0, tx_fail = 0;
  can::RxFrame rx{};
  while (!node::stop_requested()) {
    const can::Status st = can->receive(rx, 100);
    if (st == can::Status::timeout) continue;
    if (st == can::Status::closed) {
      spdlog::error("CAN channel {} closed", can->name());
      return 1;
    }
    if (st != can::Status::ok) {
      ctx.health->count_error();
      continue;
    }
    uint8_t counter = 0;
    const auto kind = dev.on_frame(rx.frame, &counter);
    if (kind == rw_driver::ReactionWheelDevice::FrameKind::rejected) {
      ctx.health->count_warning();
      spdlog::warn("rejected malformed frame id 0x{:03x} dlc {}", rx.frame.can_id, rx.frame.can_dlc);
      continue;
    }
    if (kind != rw_driver::ReactionWheelDevice::FrameKind::sync) continue;

    if (counter != 0 && counter != devices::rw::sync_counter_for_tick(tick)) {
      if (counter_mismatch++ < 10) {
        spdlog::warn("SYNC counter {} does not match tick {}", counter, tick);
      }
    }
    // The rotor speed at this tick: in lockstep wait (bounded) for the plant's state of tick k.
    drain();
    const auto give_up = node::monotonic_ns() + 5'000'000'000;
    while (lockstep && (!have_truth || latest.tick < tick) && !node::stop_requested() &&
           node::monotonic_ns() < give_up) {
      (void)truth_ws.wait(std::chrono::milliseconds(20));
      drain();
    }
    if (!have_truth || latest.tick != tick) ++stale_truth;
    const double speed = have_truth ? latest.wheel_speed_rad_s[static_cast<std::size_t>(p.wheel_index)] : 0.0;
    const double tau = dev.apply(speed);

    msg::WheelEffect e{};
    e.wheel = static_cast<uint8_t>(p.wheel_index);
    e.tick = tick;
    e.t_ns = static_cast<int64_t>(tick) * period;
    e.torque_Nm = tau;
    if (!effect.write(e)) ctx.health->count_error();
    if (can->send(dev.telemetry(speed)) != can::Status::ok) {
      ++tx_fail;
      ctx.health->count_error();
    }
    ++tick;
  }
  const auto& c = dev.counters();
  ctx.metrics.counter("syncs", static_cast<double>(c.syncs));
  ctx.metrics.counter("commands", static_cast<double>(c.commands));
  ctx.metrics.counter("rejected_frames", static_cast<double>(c.rejected));
  ctx.metrics.counter("saturations", static_cast<double>(c.saturations));
  ctx.metrics.counter("sync_counter_mismatches", static_cast<double>(counter_mismatch));
  ctx.metrics.counter("stale_truth", static_cast<double>(stale_truth));
  ctx.metrics.counter("tx_failures", static_cast<double>(tx_fail));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::rw_driver, run);
}
