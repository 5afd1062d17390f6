// hil-thruster-driver: one emulated thruster-valve device on the CAN bus driving several
// valves. CAN side: RPDO on-time commands, SYNC, TPDO delivered on-times. Physical side (DDS):
// one ThrusterEffect per valve and SYNC — the firing the plant integrates.
#include <spdlog/spdlog.h>

#include "bus/can/channel.hpp"
#include "bus/devices/reaction_wheel_pdo.hpp"
#include "nodes/common/device_loop.hpp"
#include "nodes/thruster_driver/valve_device.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& p = ctx.entry->thruster_driver;
  const auto& sc = ctx.scenario.spacecraft;
  const int64_t period = ctx.scenario.time.control_period_ns;

  thruster_driver::DeviceParams dp;
  dp.node_id = p.node_id;
  dp.valve_count = p.thruster_indices.size();
  dp.period_s = static_cast<double>(period) * 1e-9;
  for (std::size_t i = 0; i < dp.valve_count; ++i) {
    const auto& t = sc.thrusters[static_cast<std::size_t>(p.thruster_indices[i])];
    dp.valves[i] = {t.thrust_N, t.min_on_time_s, t.isp_s, t.nozzle_count()};
  }
  thruster_driver::ThrusterValveDevice dev(dp);

  auto can = can::open_channel(ctx.opts.can);
  std::vector<can_filter> filters{{devices::rw::kSyncCobId, CAN_SFF_MASK | CAN_EFF_FLAG}};
  for (int pdo = 0; pdo < dev.pdo_count(); ++pdo) {
    filters.push_back({devices::valve::rpdo_cob_id(p.node_id, pdo), CAN_SFF_MASK | CAN_EFF_FLAG});
  }
  can->set_filters(filters);
  dds::Writer<msg::ThrusterEffect> effect(*ctx.participant);

  std::string names;
  for (const auto& n : p.thrusters) names += (names.empty() ? "" : ", ") + n;
  ctx.health->publish(msg::NodeState::active, 0, "valves " + names);
  spdlog::info("thruster valves [{}] on node id {} ({})", names, p.node_id, can->name());

  uint64_t tx_fail = 0;
  const int rc = node::run_device_loop(
      ctx, *can,
      [&](const can_frame& f, uint8_t* counter) { return node::verdict_of(dev.on_frame(f, counter)); },
      [&](uint64_t tick) {
        const auto& delivered = dev.fire();
        for (std::size_t i = 0; i < dp.valve_count; ++i) {
          msg::ThrusterEffect e{};
          e.thruster = static_cast<uint8_t>(p.thruster_indices[i]);
          e.tick = tick;
          e.t_ns = static_cast<int64_t>(tick) * period;
          e.on_time_s = delivered[i];
          e.thrust_N = dp.valves[i].thrust_N;
          if (!effect.write(e)) ctx.health->count_error();
        }
        for (int pdo = 0; pdo < dev.pdo_count(); ++pdo) {
          if (can->send(dev.telemetry(pdo)) != can::Status::ok) {
            ++tx_fail;
            ctx.health->count_error();
          }
        }
      });
  const auto& c = dev.counters();
  ctx.metrics.counter("syncs", static_cast<double>(c.syncs));
  ctx.metrics.counter("commands", static_cast<double>(c.commands));
  ctx.metrics.counter("rejected_frames", static_cast<double>(c.rejected));
  ctx.metrics.counter("below_min_on_time", static_cast<double>(c.below_min));
  ctx.metrics.counter("clipped", static_cast<double>(c.clipped));
  ctx.metrics.counter("impulse_Ns", c.impulse_Ns);
  ctx.metrics.counter("propellant_kg", c.propellant_kg);
  double cycles = 0;
  for (auto n : c.cycles) cycles += n;
  ctx.metrics.counter("valve_cycles", cycles);
  ctx.metrics.counter("tx_failures", static_cast<double>(tx_fail));
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::thruster_driver, run);
}
