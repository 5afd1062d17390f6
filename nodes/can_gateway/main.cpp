// hil-can-gateway: bridges DDS and the CAN bus. DDS WheelCommand -> one RPDO1 per configured
// device, then a SYNC (the control tick on CAN); TPDO1 telemetry from the devices -> DDS
// WheelTelemetry. Two threads: DDS -> CAN (this one) and CAN -> DDS.
#include <spdlog/spdlog.h>

#include <atomic>
#include <thread>

#include "bus/can/channel.hpp"
#include "bus/devices/reaction_wheel_pdo.hpp"
#include "nodes/common/node_runtime.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& devices = ctx.entry->gateway.devices;
  auto can = can::open_channel(ctx.opts.can);
  std::vector<can_filter> filters;
  for (const auto& d : devices) {
    filters.push_back({devices::rw::tpdo1_cob_id(d.node_id), CAN_SFF_MASK | CAN_EFF_FLAG});
  }
  can->set_filters(filters);

  dds::Reader<msg::WheelCommand> commands(*ctx.participant);
  dds::Writer<msg::WheelTelemetry> telemetry(*ctx.participant);
  dds::WaitSet ws(*ctx.participant);
  ws.attach(commands);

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
  msg::WheelCommand c{};
  while (!node::stop_requested() && !can_closed) {
    (void)ws.wait(std::chrono::milliseconds(100));
    while (commands.take(c)) {
      ++samples_in;
      last_tick = c.tick;
      last_t_ns = c.t_ns;
      for (const auto& d : devices) {
        const auto i = static_cast<std::size_t>(d.wheel_index);
        const double tau = i < c.count ? c.torque_Nm[i] : 0.0;
        send(devices::rw::encode_command(d.node_id, {tau}));
      }
      send(devices::rw::encode_sync(devices::rw::sync_counter_for_tick(c.tick)));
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
  return can_closed ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::can_gateway, run);
}
