// hil-rw-driver: one emulated reaction wheel on the CAN bus (one process per node id), a
// CANopen device built from config/devices/reaction_wheel.eds with the drive physics of
// ReactionWheelModel (parameters: the device profile's `model:`, wheel size and rotor inertia
// from the spacecraft file). CAN side: NMT, heartbeat, SDO, RPDO torque command, TPDO telemetry
// after each SYNC, EMCY, fault injection (0x2203, power cuts through the device runtime). Physical side (DDS): the rotor speed from the plant's truth in, the net torque the drive
// puts on the rotor out (WheelEffect).
#include <spdlog/spdlog.h>

#include "nodes/common/canopen_device.hpp"
#include "nodes/common/truth_follower.hpp"
#include "nodes/rw_driver/reaction_wheel_model.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& p = ctx.entry->rw_driver;
  const auto wi = static_cast<std::size_t>(p.wheel_index);
  const auto& wheel = ctx.scenario.spacecraft.wheels[wi];
  const bool lockstep = ctx.scenario.time.mode == config::TimeMode::lockstep;
  const int64_t period = ctx.scenario.time.control_period_ns;

  const auto profile = config::load_device_profile(p.profile_file, config::DeviceKind::reaction_wheel, p.node_id, 1);
  auto params = rw_driver::load_reaction_wheel_params(profile.model_node());
  params.max_torque_Nm = wheel.max_torque_Nm;
  params.max_speed_rad_s = wheel.max_speed_rad_s;
  params.rotor_inertia_kg_m2 = wheel.inertia_kg_m2;
  rw_driver::ReactionWheelModel model(params, static_cast<double>(period) * 1e-9);
  node::CanopenDevice dev(ctx, profile.eds, p.node_id, model);
  model.configure();
  if (wi < ctx.scenario.initial.wheel_h_Nms.size() && wheel.inertia_kg_m2 > 0.0) {
    // h = J (w + a . omega): the speed relative to the body, as the plant reports it.
    model.set_rotor_speed(ctx.scenario.initial.wheel_h_Nms[wi] / wheel.inertia_kg_m2 -
                          wheel.axis_B.dot(ctx.scenario.initial.omega_BN_B));
  }

  // Real time: a SYNC waits up to a quarter period (wall) for the plant state of its tick.
  node::TruthFollower truth(*ctx.participant, std::chrono::nanoseconds(static_cast<int64_t>(static_cast<double>(period) / 4.0 / ctx.scenario.time.time_scale)));
  dds::Writer<msg::WheelEffect> effect(*ctx.participant);
  ctx.health->publish(msg::NodeState::active, 0, "wheel " + p.wheel);
  spdlog::info("reaction wheel '{}' on node id 0x{:02x} ({}), limits {} N m, {} rad/s, profile {}", p.wheel,
               p.node_id, dev.channel().name(), wheel.max_torque_Nm, wheel.max_speed_rad_s,
               p.profile_file.string());

  const int rc = dev.run(
      [&](uint64_t tick) {
        // The tachometer and the bearings see the plant's rotor at this tick.
        // Before the plant's first state has come (a real-time start on a loaded machine), the
        // rotor keeps the speed it was set to: the scenario's initial one, not a standstill that
        // would look like a stall under torque (EMCY 0x7121).
        const auto& t = truth.at(tick, lockstep);
        if (truth.valid()) model.set_rotor_speed(t.wheel_speed_rad_s[wi]);
      },
      [&](uint64_t tick) {
        msg::WheelEffect e{};
        e.wheel = static_cast<uint8_t>(p.wheel_index);
        e.tick = tick;
        e.t_ns = static_cast<int64_t>(tick) * period;
        e.torque_Nm = model.rotor_torque_Nm();
        if (!effect.write(e)) ctx.health->count_error();
      });
  const auto& c = model.counters();
  ctx.metrics.counter("saturations", static_cast<double>(c.saturations));
  ctx.metrics.counter("overspeed_emcys", static_cast<double>(c.overspeed_emcys));
  ctx.metrics.counter("overcurrent_emcys", static_cast<double>(c.overcurrent_emcys));
  ctx.metrics.counter("overtemperature_emcys", static_cast<double>(c.overtemperature_emcys));
  ctx.metrics.counter("stall_emcys", static_cast<double>(c.stall_emcys));
  // Faults injected through 0x2203 (the runtime counts the power cuts and cycles themselves).
  ctx.metrics.counter("faults_injected", static_cast<double>(c.faults_injected));
  ctx.metrics.counter("fault_seized", static_cast<double>(c.fault_seized));
  ctx.metrics.counter("fault_friction", static_cast<double>(c.fault_friction));
  ctx.metrics.counter("fault_torque", static_cast<double>(c.fault_torque));
  ctx.metrics.counter("fault_tach_stuck", static_cast<double>(c.fault_tach_stuck));
  ctx.metrics.counter("fault_power_off", static_cast<double>(c.fault_power_off));
  ctx.metrics.counter("seized_syncs", static_cast<double>(c.seized_syncs));
  ctx.metrics.counter("stale_truth", static_cast<double>(truth.stale()));
  ctx.metrics.counter("final_temperature_C", model.temperature_C());
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::rw_driver, run);
}
