#include "nodes/common/canopen_device.hpp"

#include "nodes/common/heap_watch.hpp"

#include <algorithm>

#include <spdlog/spdlog.h>

#include "bus/canopen/eds.hpp"
#include "bus/canopen/sync.hpp"

namespace hil::node {

namespace {
can_filter exact(uint32_t id) { return {id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}; }
constexpr uint8_t sync_counter_for_tick(uint64_t tick) noexcept {
  return static_cast<uint8_t>(tick % 240u + 1u);
}
}  // namespace

CanopenDevice::CanopenDevice(NodeContext& ctx, const canopen::Eds& eds, uint8_t node_id,
                             DeviceModel& model)
    : ctx_(ctx), model_(model) {
  canopen::NodeConfig nc;
  nc.node_id = node_id;
  nc.tx_capacity = 128;
  node_ = std::make_unique<canopen::Node>(canopen::build_object_dictionary(eds, node_id), nc, &model);
  model_.attach(*node_);
  can_ = can::open_channel(ctx.opts.can);
  if (!ctx.opts.can_redundant.empty()) {
    redundant_ = can::open_channel(ctx.opts.can_redundant);
    const can_filter none[] = {{0x7FF, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}};  // it only sends
    redundant_->set_filters(none);
  }
  // NMT, SYNC, the four RPDOs, SDO requests, and every heartbeat (the node may consume them).
  const uint32_t sync_id = node_->od().get<uint32_t>(0x1005, 0).value_or(0x80) & CAN_SFF_MASK;
  std::vector<can_filter> filters = {exact(0x000), exact(sync_id), exact(0x600u + node_id),
                                     {0x700, 0x780 | CAN_EFF_FLAG | CAN_RTR_FLAG}};
  for (uint32_t base : {0x200u, 0x300u, 0x400u, 0x500u}) filters.push_back(exact(base + node_id));
  can_->set_filters(filters);
}

CanopenDevice::~CanopenDevice() = default;

void CanopenDevice::drain() noexcept {
  can_frame f{};
  while (node_->tx().pop(f)) {
    if (can_->send(f) != can::Status::ok) {
      ctx_.health->count_error();
      if (tx_failures_++ < 10) spdlog::warn("CAN send failed for id 0x{:03x}", f.can_id);
    }
    if (redundant_ && (f.can_id & CAN_SFF_MASK) == 0x700u + node_->node_id()) {
      if (redundant_->send(f) == can::Status::ok) {
        ++redundant_heartbeats_;
      } else if (tx_failures_++ < 10) {
        spdlog::warn("heartbeat send failed on the redundant bus {}", redundant_->name());
      }
    }
  }
}

int CanopenDevice::run(const std::function<void(uint64_t)>& before_sync,
                       const std::function<void(uint64_t)>& after_sync) {
  auto& node = *node_;
  const uint32_t sync_id = node.od().get<uint32_t>(0x1005, 0).value_or(0x80) & CAN_SFF_MASK;
  node.boot(monotonic_ns());
  drain();
  spdlog::info("CANopen node {} ({}) booted on {}{}: pre-operational, heartbeat {} ms",
               node.node_id(), node.device_name(), can_->name(),
               redundant_ ? " (heartbeat also on the redundant bus " + redundant_->name() + ")" : std::string(),
               node.od().get<uint16_t>(0x1017, 0).value_or(0));

  uint64_t tick = 0, rejected = 0, mismatches = 0, rx_errors = 0, stopped_syncs = 0;
  uint64_t off_syncs = 0, off_frames = 0;
  DevicePower power(node, model_);
  int rc = 0;
  can::RxFrame rx{};
  // The supply switch (DevicePower): takes the model's power-cut request, powers up when the
  // cut is over; logs the transitions. Returns whether the device is powered.
  auto update_power = [&](int64_t now) {
    const bool was_on = power.on();
    const bool on = power.update(now);
    if (on != was_on) {
      heap::Pause pause;  // the injected fault's log, not the loop's own work
      if (on) {
        spdlog::info("CANopen node {} powered up again after a power cut: boot-up, pre-operational",
                     node.node_id());
      } else {
        spdlog::warn("CANopen node {} power cut for {} ms: silent until it powers up again",
                     node.node_id(), (power.on_at_ns() - now) / 1'000'000);
      }
    }
    return on;
  };
  // One SYNC as a tick: the plant's inputs, the physics (through the node when powered),
  // the effect.
  auto run_sync = [&](const can_frame& f, int64_t now, bool on) {
    const auto counter = canopen::decode_sync(f, sync_id);
    if (!counter) {
      // A malformed SYNC is no tick; the node counts it (and may raise 0x8240).
      ctx_.health->count_warning();
      if (rejected++ < 20) spdlog::warn("malformed SYNC dlc {}", f.can_dlc);
      if (on) (void)node.on_frame(f, now);
      return;
    }
    if (*counter != 0 && *counter != sync_counter_for_tick(tick) && mismatches++ < 10) {
      spdlog::warn("SYNC counter {} does not match tick {}", *counter, tick);
    }
    if (before_sync) before_sync(tick);
    if (on) {
      model_.begin_sync(tick);
      (void)node.on_frame(f, now);
      if (!model_.synced()) {
        ++stopped_syncs;
        model_.step(tick, false, now);
      }
      if (update_power(now)) {
        drain();
      } else {
        (void)power.discard_tx();
      }
    } else {
      ++off_syncs;
      power.sync_while_off(tick, now);
      (void)power.discard_tx();
    }
    if (after_sync) after_sync(tick);
    if (++tick == 2) heap::watch_this_thread();  // warmed up: no heap from here on
  };
  while (!stop_requested()) {
    // While the supply is cut, wake in time for the power-up.
    int timeout_ms = 5;
    if (!power.on()) {
      const int64_t left = power.on_at_ns() - monotonic_ns();
      timeout_ms = static_cast<int>(std::clamp<int64_t>((left + 999'999) / 1'000'000, 0, 5));
    }
    const can::Status st = can_->receive(rx, timeout_ms);
    const int64_t now = monotonic_ns();
    if (st == can::Status::closed) {
      spdlog::error("CAN channel {} closed", can_->name());
      rc = 1;
      break;
    }
    const bool on = power.on();
    if (st == can::Status::ok) {
      const can_frame& f = rx.frame;
      const bool is_sync = (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) == 0 &&
                           (f.can_id & CAN_SFF_MASK) == sync_id;
      if (is_sync) {
        run_sync(f, now, on);
      } else if (!on) {
        ++off_frames;  // a dead device hears nothing
      } else if (node.on_frame(f, now) == canopen::RxResult::rejected) {
        ctx_.health->count_warning();
        if (rejected++ < 20) {
          spdlog::warn("rejected malformed frame id 0x{:03x} dlc {}", f.can_id, f.can_dlc);
        }
      }
    } else if (st != can::Status::timeout) {
      ++rx_errors;
      ctx_.health->count_error();
    }
    const int64_t t = monotonic_ns();
    if (update_power(t)) {
      node.on_tick(t);
      drain();
    } else {
      (void)power.discard_tx();
    }
  }
  heap::unwatch_this_thread();
  const auto& c = node.counters();
  const auto& p = node.pdo_counters();
  const auto& s = node.sdo_counters();
  auto& m = ctx_.metrics;
  m.counter("syncs", static_cast<double>(tick));
  m.counter("syncs_while_stopped", static_cast<double>(stopped_syncs));
  m.counter("sync_counter_mismatches", static_cast<double>(mismatches));
  // The node counts every malformed frame it was given (SYNCs included); `rejected` above only
  // throttles the log.
  m.counter("rejected_frames", static_cast<double>(c.rejected));
  m.counter("rx_errors", static_cast<double>(rx_errors));
  m.counter("tx_failures", static_cast<double>(tx_failures_));
  m.counter("nmt_commands", static_cast<double>(c.nmt_commands));
  m.counter("boot_ups", static_cast<double>(c.boot_ups));
  m.counter("heartbeats_sent", static_cast<double>(c.heartbeats_sent));
  if (redundant_) m.counter("redundant_heartbeats_sent", static_cast<double>(redundant_heartbeats_));
  m.counter("rpdo_applied", static_cast<double>(p.rpdo_applied));
  m.counter("rpdo_errors", static_cast<double>(p.rpdo_short + p.rpdo_long + p.rpdo_write_errors));
  m.counter("tpdo_sent", static_cast<double>(p.tpdo_sent));
  m.counter("sdo_requests", static_cast<double>(s.requests));
  m.counter("sdo_aborts_sent", static_cast<double>(s.aborts_sent));
  m.counter("emcy_sent", static_cast<double>(node.emcy().sent()));
  m.counter("tx_queue_dropped", static_cast<double>(node.tx().dropped()));
  m.counter("power_cuts", static_cast<double>(power.cuts()));
  m.counter("power_cycles", static_cast<double>(power.cycles()));
  m.counter("syncs_while_powered_off", static_cast<double>(off_syncs));
  m.counter("frames_ignored_while_powered_off", static_cast<double>(off_frames));
  m.counter("frames_dropped_by_power_cut", static_cast<double>(power.dropped()));
  return rc;
}

}  // namespace hil::node
