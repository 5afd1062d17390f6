// hil-thruster-driver: one emulated thruster-valve bank on the CAN bus (up to 8 valves behind a
// latch valve, one process per node id), a CANopen device built from
// config/devices/thruster_valve.eds with the valve and thrust physics of ThrusterValveModel
// (parameters: the device profile's `model:`, thrusters from the spacecraft file). CAN side:
// NMT, heartbeat, SDO, RPDO on-time commands, TPDO delivered on-times after each SYNC, EMCY.
// Physical side (DDS): the impulse-equivalent on-time each valve really delivered (ThrusterEffect).
#include <spdlog/spdlog.h>

#include "nodes/common/canopen_device.hpp"
#include "nodes/thruster_driver/valve_model.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& p = ctx.entry->thruster_driver;
  const auto& sc = ctx.scenario.spacecraft;
  const int64_t period = ctx.scenario.time.control_period_ns;

  const auto profile = config::load_device_profile(p.profile_file, config::DeviceKind::thruster_valve, p.node_id,
                                                   p.thruster_indices.size());
  auto params = thruster_driver::load_valve_params(profile.model_node());
  params.valve_count = p.thruster_indices.size();
  for (std::size_t i = 0; i < params.valve_count; ++i) {
    const auto& t = sc.thrusters[static_cast<std::size_t>(p.thruster_indices[i])];
    params.valves[i] = {t.thrust_N, t.nozzle_count(), t.isp_s, t.min_on_time_s};
  }
  thruster_driver::ThrusterValveModel model(params, static_cast<double>(period) * 1e-9);
  node::CanopenDevice dev(ctx, profile.eds, p.node_id, model);
  model.configure();

  dds::Writer<msg::ThrusterEffect> effect(*ctx.participant);
  std::string names;
  for (const auto& n : p.thrusters) names += (names.empty() ? "" : ", ") + n;
  ctx.health->publish(msg::NodeState::active, 0, "valves " + names);
  spdlog::info("thruster valves [{}] on node id 0x{:02x} ({}), profile {}", names, p.node_id,
               dev.channel().name(), p.profile_file.string());

  const int rc = dev.run(nullptr, [&](uint64_t tick) {
    for (std::size_t i = 0; i < params.valve_count; ++i) {
      msg::ThrusterEffect e{};
      e.thruster = static_cast<uint8_t>(p.thruster_indices[i]);
      e.tick = tick;
      e.t_ns = static_cast<int64_t>(tick) * period;
      e.on_time_s = model.delivered_on_time_s(i);
      e.thrust_N = model.thrust_N(i);
      if (!effect.write(e)) ctx.health->count_error();
    }
  });
  const auto& c = model.counters();
  ctx.metrics.counter("commands", static_cast<double>(c.commands));
  ctx.metrics.counter("below_min_on_time", static_cast<double>(c.below_min));
  ctx.metrics.counter("clipped", static_cast<double>(c.clipped));
  ctx.metrics.counter("ignored_while_stopped", static_cast<double>(c.ignored));
  ctx.metrics.counter("faults_detected", static_cast<double>(c.faults_detected));
  ctx.metrics.counter("impulse_Ns", c.impulse_Ns);
  ctx.metrics.counter("propellant_kg", c.propellant_used_kg);
  ctx.metrics.counter("propellant_left_kg", model.propellant_kg());
  double cycles = 0;
  for (auto n : c.cycles) cycles += n;
  ctx.metrics.counter("valve_cycles", cycles);
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::thruster_driver, run);
}
