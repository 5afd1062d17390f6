#include "nodes/common/canopen_device.hpp"

#include "nodes/common/heap_watch.hpp"

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "bus/can/fault_channel.hpp"
#include "bus/can/redundant_channel.hpp"
#include "bus/canopen/eds.hpp"
#include "bus/canopen/sync.hpp"
#include "bus/dds/topics.hpp"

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
  if (ctx.opts.can_redundant.empty()) {
    can_ = can::open_channel(ctx.opts.can);
  } else {
    auto pair = std::make_unique<can::RedundantChannel>(can::open_channel(ctx.opts.can),
                                                        can::open_channel(ctx.opts.can_redundant));
    pair_ = pair.get();
    can_ = std::move(pair);
  }
  // NMT, SYNC, the four RPDOs, SDO requests, and every heartbeat (the node may consume them).
  const uint32_t sync_id = node_->od().get<uint32_t>(0x1005, 0).value_or(0x80) & CAN_SFF_MASK;
  std::vector<can_filter> filters = {exact(0x000), exact(sync_id), exact(0x600u + node_id),
                                     {0x700, 0x780 | CAN_EFF_FLAG | CAN_RTR_FLAG}};
  for (uint32_t base : {0x200u, 0x300u, 0x400u, 0x500u}) filters.push_back(exact(base + node_id));
  can_->set_filters(filters);
  if (node_->od().find_object(kBusOffTestHook) != nullptr) {
    node_->od().set_write_hook(kBusOffTestHook, [this](const canopen::WriteRequest& r) {
      uint32_t v = 0;
      for (std::size_t i = 0; i < r.data.size() && i < 4; ++i) v |= static_cast<uint32_t>(r.data[i]) << (8 * i);
      if (v > 0 && r.origin == canopen::WriteOrigin::sdo) bus_off_request_us_ = v;
      return canopen::AbortCode::none;
    });
  }
  if (node_->od().find_object(kErrorFrameTestHook) != nullptr) {
    node_->od().set_write_hook(kErrorFrameTestHook, [this](const canopen::WriteRequest& r) {
      uint32_t v = 0;
      for (std::size_t i = 0; i < r.data.size() && i < 2; ++i) v |= static_cast<uint32_t>(r.data[i]) << (8 * i);
      if (v > 1000) return canopen::AbortCode::value_range;
      if (r.origin == canopen::WriteOrigin::sdo) error_rate_pm_ = static_cast<uint16_t>(v);
      return canopen::AbortCode::none;
    });
  }
}

CanopenDevice::~CanopenDevice() = default;

bool CanopenDevice::transmit_errors(const can_frame& f) noexcept {
  // ISO 11898-1 fault confinement for a transceiver that corrupts error_rate_pm_ per mille of
  // this node's transmissions: each corrupted one is destroyed by an error frame (TEC += 8) and
  // retried at once by the controller; the one that gets through lowers TEC by 1. Past 127 the
  // node is error passive (EMCY 0x8120), past 255 bus-off (the caller's bus-off, 128 x 11 bits).
  // Whether a try is hit is a pure function of the node id and the try's number.
  const uint64_t seed = 0x2FF1'0000ULL + node_->node_id();
  for (int k = 0; k < 40; ++k) {
    const uint64_t draw = can::fault_draw(seed, 1, f.can_id & CAN_SFF_MASK, tx_tries_++, 0);
    if (draw % 1000 >= error_rate_pm_) break;
    ++error_frames_;
    tec_ += 8;
    if (tec_ > 255) {
      ++error_bus_offs_;
      bus_off_request_us_ = kBusOffMinUs;
      return false;
    }
  }
  if (tec_ > 0) --tec_;
  const int64_t now = monotonic_ns();
  if (tec_ >= 128 && !error_passive_) {
    error_passive_ = true;
    ++error_passives_;
    const uint8_t mfr[5] = {static_cast<uint8_t>(tec_ > 255 ? 255 : tec_), 0, 0, 0, 0};
    (void)node_->raise_emcy(0x8120, 0x11, mfr, now);
  } else if (tec_ < 128 && error_passive_) {
    error_passive_ = false;
    (void)node_->clear_emcy(0x8120, now);
  }
  return true;
}

void CanopenDevice::drain() noexcept {
  can_frame f{};
  while (node_->tx().pop(f)) {
    if ((error_rate_pm_ > 0 || tec_ > 0) && !transmit_errors(f)) {
      node_->tx().clear();  // bus-off: this frame and the rest are lost
      return;
    }
    if (can_->send(f) != can::Status::ok) {
      ctx_.health->count_error();
      if (tx_failures_++ < 10) spdlog::warn("CAN send failed for id 0x{:03x}", f.can_id);
    }
    if (pair_ && (f.can_id & CAN_SFF_MASK) == 0x700u + node_->node_id()) {
      // The heartbeat on the other bus too: the master knows the node is reachable there.
      const uint8_t other = pair_->selected() == 0 ? 1 : 0;
      if (pair_->send_on(other, f) == can::Status::ok) {
        ++redundant_heartbeats_;
      } else if (tx_failures_++ < 10) {
        spdlog::warn("heartbeat send failed on the other bus {}", pair_->bus(other).name());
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
               node.node_id(), node.device_name(), pair_ ? pair_->bus(0).name() : can_->name(),
               pair_ ? " (redundant bus " + pair_->bus(1).name() + ": heartbeats, and the traffic after a toggle)"
                     : std::string(),
               node.od().get<uint16_t>(0x1017, 0).value_or(0));

  uint64_t tick = 0, rejected = 0, mismatches = 0, rx_errors = 0, stopped_syncs = 0;
  uint64_t off_syncs = 0, off_frames = 0;
  // Rejoining a lockstep run in progress (HIL_RESTART, set by `hil run` for a restarted node).
  // The plant waits at its newest SimClock tick for this device's effect, whose SYNC this
  // process never saw: answer it as a SYNC missed while down (model not enabled), then take
  // the tick numbering from the SYNC counter, since this process did not count from tick 0.
  bool rejoined = false;
  if (std::getenv("HIL_RESTART") != nullptr && ctx_.scenario.time.mode == config::TimeMode::lockstep) {
    dds::Reader<msg::SimClock> clock(*ctx_.participant);
    msg::SimClock c{};
    bool have = false;
    for (const int64_t until = monotonic_ns() + 2'000'000'000; !have && !stop_requested() && monotonic_ns() < until;) {
      while (clock.take(c)) have = true;
      if (!have) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (have && !c.end) {
      const int64_t now = monotonic_ns();
      if (before_sync) before_sync(c.tick);
      model_.begin_sync(c.tick);
      model_.step(c.tick, false, now);
      if (after_sync) after_sync(c.tick);
      tick = c.tick + 1;
      rejoined = true;
      spdlog::info("rejoining the run at tick {}: answered the plant for it as a SYNC missed while down", c.tick);
    }
  }
  DevicePower power(node, model_);
  // Bus-off (see the header): until bus_off_until_ns the node neither sends nor hears.
  bool bus_off = false, emcy_to_reset = false;
  int64_t bus_off_until_ns = 0;
  uint64_t bus_offs = 0, bus_off_frames = 0, bus_off_dropped = 0;
  // After a frame the node processed: a bus-off the hook asked for starts now.
  auto take_bus_off = [&](int64_t now) {
    if (bus_off_request_us_ == 0) return;
    const uint32_t us = bus_off_request_us_;
    bus_off_request_us_ = 0;
    bus_off = true;
    bus_off_until_ns = now + int64_t{us} * 1000;
    ++bus_offs;
    bus_off_dropped += node.tx().size();
    node.tx().clear();
    heap::Pause pause;  // the injected fault's log, not the loop's own work
    spdlog::warn("CANopen node {} bus-off for {:.3f} ms: silent until its controller recovers", node.node_id(),
                 static_cast<double>(us) * 1e-3);
  };
  // Recovery when the time is up; returns whether the node is on the bus.
  auto update_bus_off = [&](int64_t now) {
    if (!bus_off) return true;
    if (now < bus_off_until_ns) return false;
    bus_off = false;
    (void)node.od().set<uint32_t>(kBusOffTestHook, 0, 0);
    tec_ = 0;  // a recovered controller starts error active
    if (error_passive_) {
      error_passive_ = false;
      (void)node.clear_emcy(0x8120, now);
    }
    const uint8_t mfr[5] = {0, 0, 0, 0, 0};
    (void)node.raise_emcy(0x8140, 0x11, mfr, now);
    emcy_to_reset = true;
    heap::Pause pause;
    spdlog::info("CANopen node {} recovered from bus-off: EMCY 0x8140", node.node_id());
    return true;
  };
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
        bus_off = emcy_to_reset = false;  // a power cycle resets the controller too
        spdlog::info("CANopen node {} powered up again after a power cut: boot-up, pre-operational",
                     node.node_id());
      } else {
        spdlog::warn("CANopen node {} power cut for {} ms: silent until it powers up again",
                     node.node_id(), (power.on_at_ns() - now) / 1'000'000);
      }
    }
    return on;
  };
  // Bus redundancy (ECSS-E-ST-50-15C style; object kBusRedundancy, see the header).
  uint64_t bus_toggles = 0, standby_frames = 0, standby_syncs = 0, self_steps = 0, duplicate_syncs = 0;
  uint8_t last_answered_counter = 0;  // of the last SYNC processed on the active bus
  int64_t last_master_hb_ns = 0, redundancy_read_ns = 0, toggle_window_ns = 0;
  bool master_seen = false;
  uint8_t master_id = 0, max_toggles = 0;
  std::optional<dds::Reader<msg::SimClock>> plant_clock;  // lockstep: the tick the plant waits for
  if (pair_ && ctx_.scenario.time.mode == config::TimeMode::lockstep) plant_clock.emplace(*ctx_.participant);
  uint64_t plant_tick = 0;
  int64_t plant_tick_seen_ns = 0;
  bool plant_known = false;
  // The bus-redundancy settings the master wrote: its node id, the toggle limit, and the
  // window (the 0x1016 consumer entry for the master's heartbeat).
  auto read_redundancy = [&](int64_t now) {
    redundancy_read_ns = now;
    master_id = node.od().get<uint8_t>(kBusRedundancy, 1).value_or(0);
    max_toggles = node.od().get<uint8_t>(kBusRedundancy, 2).value_or(0);
    toggle_window_ns = 0;
    const uint8_t n = node.od().get<uint8_t>(0x1016, 0).value_or(0);
    for (uint8_t i = 1; i <= n && master_id != 0; ++i) {
      const uint32_t v = node.od().get<uint32_t>(0x1016, i).value_or(0);
      if (((v >> 16) & 0x7Fu) == master_id && (v & 0xFFFFu) != 0) toggle_window_ns = int64_t{v & 0xFFFFu} * 1'000'000;
    }
  };
  // The tick stepped as a clock, not as a frame the node received (a SYNC on the standby bus,
  // a node off the bus, a tick no SYNC asks for): the model steps with its last setpoints.
  auto clock_step = [&](int64_t now) {
    model_.begin_sync(tick);
    model_.step(tick, node.state() == canopen::NmtState::operational, now);
  };
  // One SYNC as a tick: the plant's inputs, the physics (through the node when powered),
  // the effect. clock_only: a SYNC heard on the standby bus (the model steps, no PDO).
  auto run_sync = [&](const can_frame& f, int64_t now, bool on, bool clock_only) {
    const auto counter = canopen::decode_sync(f, sync_id);
    if (!counter) {
      // A malformed SYNC is no tick; the node counts it (and may raise 0x8240).
      ctx_.health->count_warning();
      if (rejected++ < 20) spdlog::warn("malformed SYNC dlc {}", f.can_dlc);
      if (on) (void)node.on_frame(f, now);
      return;
    }
    if (clock_only && !on) return;  // a dead device hears no bus
    if (pair_ && !clock_only && *counter != 0 && *counter == last_answered_counter) {
      ++duplicate_syncs;  // the master's repeat after a bus switch of a SYNC this node answered
      return;
    }
    if (rejoined && *counter != 0 && *counter != sync_counter_for_tick(tick)) {
      // The tick the counter names (tick % 240 + 1), nearest to ours.
      const uint64_t want = (tick - tick % 240) + (*counter - 1u);
      uint64_t best = want;
      for (uint64_t c : {want + 240, want >= 240 ? want - 240 : want}) {
        const auto d = [&](uint64_t x) { return x > tick ? x - tick : tick - x; };
        if (d(c) < d(best)) best = c;
      }
      heap::Pause pause;
      spdlog::info("SYNC counter {}: tick {} (was {})", *counter, best, tick);
      tick = best;
    }
    if (*counter != 0 && *counter != sync_counter_for_tick(tick) && mismatches++ < 10) {
      spdlog::warn("SYNC counter {} does not match tick {}", *counter, tick);
    }
    if (before_sync) before_sync(tick);
    if (clock_only) {
      // A SYNC heard on the standby bus: the emulation's clock, not a frame for the node (its
      // PDOs and SDOs are on the other bus). The model steps with its last setpoints.
      clock_step(now);
    } else if (on && !update_bus_off(now)) {
      // Off the bus: the SYNC is the emulation's clock, not a frame the node received.
      clock_step(now);
      bus_off_dropped += node.tx().size();
      node.tx().clear();
    } else if (on) {
      if (emcy_to_reset) {
        emcy_to_reset = false;
        (void)node.clear_emcy(0x8140, now);
      }
      model_.begin_sync(tick);
      (void)node.on_frame(f, now);
      last_answered_counter = *counter;
      if (!model_.synced()) {
        ++stopped_syncs;
        model_.step(tick, false, now);
      }
      if (update_power(now)) {
        drain();
        take_bus_off(now);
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
  // Lockstep with the node's bus silent (no SYNC, no master heartbeat on it: a lost bus before
  // the toggle): the plant waits for this device's effect of `tick`, which no SYNC will ask
  // for. The device steps it by itself, as its own clock would, with its last setpoints.
  auto self_step = [&](int64_t now) {
    if (!plant_clock) return;
    msg::SimClock c{};
    while (plant_clock->take(c)) {
      if (!plant_known || c.tick != plant_tick) plant_tick_seen_ns = now;
      plant_tick = c.tick;
      plant_known = true;
    }
    constexpr int64_t kSilentNs = 300'000'000;
    if (!plant_known || plant_tick != tick || now - plant_tick_seen_ns < kSilentNs || !master_seen ||
        now - last_master_hb_ns < kSilentNs) {
      return;
    }
    ++self_steps;
    rejoined = true;  // the SYNC counter names the tick from here on
    plant_tick_seen_ns = now;
    if (before_sync) before_sync(tick);
    if (power.on()) {
      clock_step(now);
    } else {
      power.sync_while_off(tick, now);
      (void)power.discard_tx();
    }
    if (after_sync) after_sync(tick);
    ++tick;
  };
  // The master's heartbeat not heard on the selected bus for the window: the other bus.
  // Sooner when the master is heard on the standby bus meanwhile: it has moved there.
  auto maybe_toggle = [&](int64_t now, bool master_on_standby) {
    if (now - redundancy_read_ns > 100'000'000) read_redundancy(now);
    if (master_id == 0 || max_toggles == 0 || toggle_window_ns == 0 || !master_seen) return;
    if (now - last_master_hb_ns <= (master_on_standby ? toggle_window_ns / 4 : toggle_window_ns)) return;
    const uint8_t count = node.od().get<uint8_t>(kBusRedundancy, 3).value_or(0);
    if (count >= max_toggles) return;
    const uint8_t to = pair_->selected() == 0 ? 1 : 0;
    pair_->select(to);
    (void)node.od().set<uint8_t>(kBusRedundancy, 3, static_cast<uint8_t>(count + 1));
    (void)node.od().set<uint8_t>(kBusRedundancy, 4, to);
    ++bus_toggles;
    rejoined = true;
    const int64_t last_toggle_from_ns = last_master_hb_ns;
    last_master_hb_ns = now;  // the window starts again on the new bus
    heap::Pause pause;
    spdlog::warn("CANopen node {}: no heartbeat of the master (node {}) on its bus for {} ms{}: toggled to the {} bus "
                 "({}), toggle {} of {}", node.node_id(), master_id, (now - last_toggle_from_ns) / 1'000'000,
                 master_on_standby ? " (heard on the other)" : "", to == 0 ? "nominal" : "redundant",
                 pair_->bus(to).name(), count + 1, max_toggles);
  };
  if (pair_) read_redundancy(monotonic_ns());
  while (!stop_requested()) {
    // While the supply is cut, wake in time for the power-up.
    int timeout_ms = 5;
    if (!power.on()) {
      const int64_t left = power.on_at_ns() - monotonic_ns();
      timeout_ms = static_cast<int>(std::clamp<int64_t>((left + 999'999) / 1'000'000, 0, 5));
    } else if (bus_off) {
      const int64_t left = bus_off_until_ns - monotonic_ns();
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
      const bool standby = pair_ != nullptr && rx.bus != pair_->selected();
      if (!standby && master_id != 0 && (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_SFF_MASK)) == 0x700u + master_id) {
        last_master_hb_ns = now;
        master_seen = true;
      }
      if (standby) {
        if (master_id != 0 && (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_SFF_MASK)) == 0x700u + master_id) {
          maybe_toggle(now, true);
          ++standby_frames;
        } else if (is_sync) {
          ++standby_syncs;
          run_sync(f, now, on, true);
        } else {
          ++standby_frames;
        }
      } else if (is_sync) {
        run_sync(f, now, on, false);
      } else if (!on) {
        ++off_frames;  // a dead device hears nothing
      } else if (!update_bus_off(now)) {
        ++bus_off_frames;  // nor does a controller off the bus
      } else {
        if (node.on_frame(f, now) == canopen::RxResult::rejected) {
          ctx_.health->count_warning();
          if (rejected++ < 20) {
            spdlog::warn("rejected malformed frame id 0x{:03x} dlc {}", f.can_id, f.can_dlc);
          }
        }
        take_bus_off(now);
      }
    } else if (st != can::Status::timeout) {
      ++rx_errors;
      ctx_.health->count_error();
    }
    const int64_t t = monotonic_ns();
    if (pair_) {
      maybe_toggle(t, false);
      self_step(t);
    }
    if (!update_power(t)) {
      (void)power.discard_tx();
    } else if (update_bus_off(t)) {
      node.on_tick(t);
      drain();
      take_bus_off(t);  // the error frames may have driven it bus-off
    } else {
      bus_off_dropped += node.tx().size();
      node.tx().clear();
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
  if (pair_) {
    m.counter("redundant_heartbeats_sent", static_cast<double>(redundant_heartbeats_));
    m.counter("bus_toggles", static_cast<double>(bus_toggles));
    m.counter("active_bus_at_end", static_cast<double>(pair_->selected()));
    m.counter("frames_ignored_on_standby_bus", static_cast<double>(standby_frames));
    m.counter("syncs_heard_on_standby_bus", static_cast<double>(standby_syncs));
    m.counter("syncs_missed_self_stepped", static_cast<double>(self_steps));
    m.counter("duplicate_syncs_ignored", static_cast<double>(duplicate_syncs));
  }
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
  m.counter("bus_offs", static_cast<double>(bus_offs));
  m.counter("error_frames", static_cast<double>(error_frames_));
  m.counter("error_passive_entries", static_cast<double>(error_passives_));
  m.counter("bus_offs_by_errors", static_cast<double>(error_bus_offs_));
  m.counter("frames_ignored_while_bus_off", static_cast<double>(bus_off_frames));
  m.counter("frames_dropped_by_bus_off", static_cast<double>(bus_off_dropped));
  return rc;
}

}  // namespace hil::node
