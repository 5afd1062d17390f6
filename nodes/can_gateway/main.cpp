// hil-can-gateway: bridges DDS and the CAN bus. For each control tick: the DDS WheelCommand and
// ThrusterCommand of that tick -> the RPDOs of every configured device, then one SYNC (the
// control tick on CAN). TPDO telemetry from the devices -> DDS WheelTelemetry and
// ThrusterTelemetry. Two threads: DDS -> CAN (this one) and CAN -> DDS.
#include <spdlog/spdlog.h>

#include <atomic>
#include <thread>

#include "bus/can/channel.hpp"
#include "bus/devices/gimbal_pdo.hpp"
#include "bus/devices/reaction_wheel_pdo.hpp"
#include "bus/devices/thruster_valve_pdo.hpp"
#include "nodes/common/node_runtime.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  using config::DeviceKind;
  namespace dv = devices::valve;
  const auto& devices = ctx.entry->gateway.devices;
  bool have_wheels = false, have_valves = false, have_gimbals = false;
  auto can = can::open_channel(ctx.opts.can);
  std::vector<can_filter> filters;
  for (const auto& d : devices) {
    if (d.kind == DeviceKind::reaction_wheel) {
      have_wheels = true;
      filters.push_back({devices::rw::tpdo1_cob_id(d.node_id), CAN_SFF_MASK | CAN_EFF_FLAG});
    } else if (d.kind == DeviceKind::thruster_valve) {
      have_valves = true;
      filters.push_back({dv::tpdo_cob_id(d.node_id, 0), CAN_SFF_MASK | CAN_EFF_FLAG});
      filters.push_back({dv::tpdo_cob_id(d.node_id, 1), CAN_SFF_MASK | CAN_EFF_FLAG});
    } else {
      have_gimbals = true;
      filters.push_back({devices::gimbal::tpdo1_cob_id(d.node_id), CAN_SFF_MASK | CAN_EFF_FLAG});
      filters.push_back({devices::gimbal::tpdo2_cob_id(d.node_id), CAN_SFF_MASK | CAN_EFF_FLAG});
    }
  }
  can->set_filters(filters);

  dds::Reader<msg::WheelCommand> commands(*ctx.participant);
  dds::Reader<msg::ThrusterCommand> thruster_commands(*ctx.participant);
  dds::Reader<msg::GimbalCommand> gimbal_commands(*ctx.participant);
  dds::Writer<msg::WheelTelemetry> telemetry(*ctx.participant);
  dds::Writer<msg::ThrusterTelemetry> thruster_telemetry(*ctx.participant);
  dds::WaitSet ws(*ctx.participant);
  ws.attach(commands);
  ws.attach(thruster_commands);
  ws.attach(gimbal_commands);

  std::atomic<uint64_t> frames_tx{0}, frames_rx{0}, samples_in{0}, samples_out{0};
  std::atomic<uint64_t> rejected{0}, tx_errors{0};
  std::atomic<uint64_t> last_tick{0};
  std::atomic<int64_t> last_t_ns{0};
  std::atomic<bool> can_closed{false};

  // CAN -> DDS.
  std::thread rx_thread([&] {
    can::RxFrame rx{};
    while (!node::stop_requested() && !can_closed) {
      const can::Status st = can->receive(rx, 100);
      if (st == can::Status::timeout) continue;
      if (st == can::Status::closed) {
        can_closed = true;
        break;
      }
      if (st != can::Status::ok) continue;
      ++frames_rx;
      bool known = false;
      for (const auto& d : devices) {
        if (d.kind == DeviceKind::gimbal_motor) {
          const uint32_t id = rx.frame.can_id & CAN_EFF_MASK;
          if (id == devices::gimbal::tpdo1_cob_id(d.node_id) ||
              id == devices::gimbal::tpdo2_cob_id(d.node_id)) {
            known = true;
            const bool ok = id == devices::gimbal::tpdo1_cob_id(d.node_id)
                                ? devices::gimbal::decode_angles(d.node_id, rx.frame).has_value()
                                : devices::gimbal::decode_applied(d.node_id, rx.frame).has_value();
            if (!ok && rejected++ < 10) spdlog::warn("malformed gimbal TPDO from node {}", d.node_id);
            break;
          }
          continue;
        }
        if (d.kind == DeviceKind::thruster_valve) {
          for (int pdo = 0; pdo < 2 && !known; ++pdo) {
            if ((rx.frame.can_id & CAN_EFF_MASK) != dv::tpdo_cob_id(d.node_id, pdo)) continue;
            known = true;
            const auto t = dv::decode_delivered(d.node_id, pdo, rx.frame);
            if (!t) {
              if (rejected++ < 10) spdlog::warn("malformed valve TPDO from node {}", d.node_id);
              break;
            }
            for (std::size_t i = 0; i < dv::kValvesPerPdo; ++i) {
              const std::size_t v = static_cast<std::size_t>(pdo) * dv::kValvesPerPdo + i;
              if (v >= d.thruster_indices.size()) break;
              msg::ThrusterTelemetry tt{};
              tt.thruster = static_cast<uint8_t>(d.thruster_indices[v]);
              tt.tick = last_tick;
              tt.t_ns = last_t_ns;
              tt.on_time_s = (*t)[i];
              if (thruster_telemetry.write(tt)) ++samples_out;
            }
          }
          if (known) break;
          continue;
        }
        if ((rx.frame.can_id & CAN_EFF_MASK) != devices::rw::tpdo1_cob_id(d.node_id)) continue;
        known = true;
        const auto t = devices::rw::decode_telemetry(d.node_id, rx.frame);
        if (!t) {
          if (rejected++ < 10) spdlog::warn("malformed TPDO1 from node {}", d.node_id);
          break;
        }
        msg::WheelTelemetry w{};
        w.wheel = static_cast<uint8_t>(d.wheel_index);
        w.tick = last_tick;
        w.t_ns = last_t_ns;
        w.speed_rad_s = t->speed_rad_s;
        w.torque_Nm = t->torque_Nm;
        if (telemetry.write(w)) ++samples_out;
        break;
      }
      if (!known) ++rejected;
    }
  });

  ctx.health->publish(msg::NodeState::active, 0, std::to_string(devices.size()) + " devices");
  spdlog::info("gateway active on {}: {} wheel devices", can->name(), devices.size());

  auto send = [&](const can_frame& f) {
    if (can->send(f) == can::Status::ok) {
      ++frames_tx;
    } else if (tx_errors++ < 10) {
      spdlog::warn("CAN send failed for id 0x{:03x}", f.can_id);
    }
  };
  // A tick goes out on CAN once every command stream the devices need has delivered it.
  msg::WheelCommand wc{};
  msg::ThrusterCommand tc{};
  msg::GimbalCommand gc{};
  bool have_wc = false, have_tc = false, have_gc = false;
  uint64_t dropped_commands = 0;
  auto flush = [&] {
    if ((have_wheels && !have_wc) || (have_valves && !have_tc) || (have_gimbals && !have_gc)) return;
    // Streams out of step (a sample was lost): drop the oldest and wait for the others.
    uint64_t newest = 0;
    if (have_wheels) newest = std::max(newest, wc.tick);
    if (have_valves) newest = std::max(newest, tc.tick);
    if (have_gimbals) newest = std::max(newest, gc.tick);
    bool in_step = true;
    if (have_wheels && wc.tick < newest) in_step = have_wc = false;
    if (have_valves && tc.tick < newest) in_step = have_tc = false;
    if (have_gimbals && gc.tick < newest) in_step = have_gc = false;
    if (!in_step) {
      ++dropped_commands;
      return;
    }
    const uint64_t tick = newest;
    last_tick = tick;
    last_t_ns = have_wheels ? wc.t_ns : have_valves ? tc.t_ns : gc.t_ns;
    for (const auto& d : devices) {
      if (d.kind == DeviceKind::gimbal_motor) {
        devices::gimbal::Pair tau{};
        for (std::size_t a = 0; a < d.joint_indices.size() && a < 2; ++a) {
          const auto i = static_cast<std::size_t>(d.joint_indices[a]);
          tau[a] = i < gc.count ? gc.torque_Nm[i] : 0.0;
        }
        send(devices::gimbal::encode_torque_command(d.node_id, tau));
        continue;
      }
      if (d.kind == DeviceKind::reaction_wheel) {
        const auto i = static_cast<std::size_t>(d.wheel_index);
        const double tau = i < wc.count ? wc.torque_Nm[i] : 0.0;
        send(devices::rw::encode_command(d.node_id, {tau}));
        continue;
      }
      std::array<double, dv::kMaxValves> on{};
      for (std::size_t v = 0; v < d.thruster_indices.size(); ++v) {
        const auto i = static_cast<std::size_t>(d.thruster_indices[v]);
        on[v] = i < tc.count ? tc.on_time_s[i] : 0.0;
      }
      send(dv::encode_command(d.node_id, 0, {on[0], on[1], on[2], on[3]}));
      if (d.thruster_indices.size() > dv::kValvesPerPdo) {
        send(dv::encode_command(d.node_id, 1, {on[4], on[5], on[6], on[7]}));
      }
    }
    send(devices::rw::encode_sync(devices::rw::sync_counter_for_tick(tick)));
    have_wc = have_tc = have_gc = false;
  };
  while (!node::stop_requested() && !can_closed) {
    (void)ws.wait(std::chrono::milliseconds(100));
    for (;;) {
      bool progressed = false;
      if (!have_wc && commands.take(wc)) {
        ++samples_in;
        have_wc = progressed = true;
      }
      if (!have_tc && thruster_commands.take(tc)) {
        ++samples_in;
        have_tc = progressed = true;
      }
      if (!have_gc && gimbal_commands.take(gc)) {
        ++samples_in;
        have_gc = progressed = true;
      }
      if (!have_wheels) have_wc = false;
      if (!have_valves) have_tc = false;
      if (!have_gimbals) have_gc = false;
      flush();
      if (!progressed) break;
    }
  }
  rx_thread.join();
  if (can_closed) spdlog::error("CAN channel {} closed", can->name());

  ctx.metrics.metric("can_frames", static_cast<double>(frames_tx + frames_rx));
  ctx.metrics.metric("dds_samples", static_cast<double>(samples_in + samples_out));
  ctx.metrics.counter("can_frames_tx", static_cast<double>(frames_tx));
  ctx.metrics.counter("can_frames_rx", static_cast<double>(frames_rx));
  ctx.metrics.counter("can_tx_errors", static_cast<double>(tx_errors));
  ctx.metrics.counter("can_rejected", static_cast<double>(rejected));
  ctx.metrics.counter("dds_commands_in", static_cast<double>(samples_in));
  ctx.metrics.counter("dds_telemetry_out", static_cast<double>(samples_out));
  ctx.metrics.counter("dropped_commands", static_cast<double>(dropped_commands));
  return can_closed ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::can_gateway, run);
}
