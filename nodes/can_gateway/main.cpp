// hil-can-gateway: the CANopen master of the bus and its bridge to DDS.
//
// Boot (CiA 302 style, every device in the scenario): NMT reset communication -> boot-up
// message -> identity 0x1018 checked against the device's profile -> the profile's SDO
// configuration -> NMT start -> heartbeat says operational. Any device that does not answer in
// its profile's boot timeout, or answers with another identity, fails the run with its name,
// node id and what differed. Then, per control tick: the tick's DDS commands -> each device's
// RPDOs (mapping from its profile and EDS), then one SYNC. TPDO telemetry -> DDS telemetry
// topics. Heartbeats and EMCYs -> the DeviceHealth topic and the log. Two threads: CAN -> DDS
// (receiver) and DDS -> CAN (this one).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <ctime>
#include <mutex>
#include <thread>

#include "bus/can/channel.hpp"
#include "bus/can/fault_channel.hpp"
#include "bus/can/metered_channel.hpp"
#include "bus/can/redundant_channel.hpp"
#include "bus/canopen/sync.hpp"
#include "nodes/can_gateway/answer_lateness.hpp"
#include "nodes/can_gateway/device_bridge.hpp"
#include "nodes/can_gateway/master_link.hpp"
#include "nodes/common/faults.hpp"
#include "nodes/common/heap_watch.hpp"
#include "nodes/common/node_runtime.hpp"
#include "nodes/common/stream_watch.hpp"
#include "nodes/common/timing_report.hpp"

using namespace hil;
using config::DeviceKind;

namespace {

msg::DeviceNmtState to_msg(canopen::NmtState s) {
  switch (s) {
    case canopen::NmtState::initialising: return msg::DeviceNmtState::booting;
    case canopen::NmtState::pre_operational: return msg::DeviceNmtState::pre_operational;
    case canopen::NmtState::operational: return msg::DeviceNmtState::operational;
    case canopen::NmtState::stopped: return msg::DeviceNmtState::stopped;
  }
  return msg::DeviceNmtState::unknown;
}

uint32_t le_u32(const std::vector<uint8_t>& d) {
  uint32_t v = 0;
  for (std::size_t i = 0; i < d.size() && i < 4; ++i) v |= static_cast<uint32_t>(d[i]) << (8 * i);
  return v;
}

std::vector<uint8_t> value_bytes(const config::SdoWrite& w) {
  // The value's little-endian bytes as the object's type (the PDO entry encoder does exactly
  // that; the range was checked against the EDS type when the profile was loaded).
  can_frame f{};
  canopen::PdoEntry e;
  e.type = w.type;
  e.bytes = static_cast<uint8_t>(canopen::type_size(w.type));
  (void)canopen::encode_entry(e, w.value, std::span<uint8_t, 8>(f.data, 8));
  return {f.data, f.data + e.bytes};
}

// WheelTelemetry / GimbalTelemetry status bit the gateway sets (above the device's 16-bit status
// word) when it publishes a tick whose answer never arrived: the values are the last received.
using msg::kTelemetryStale;
// Lockstep: how long (wall) a device may take to answer the n-th SYNC before its answer counts
// as lost. Normally the answer is in within a millisecond; 400 ms rides through a loaded
// two-core machine running several benches at once (seen: over 250 ms, once, while the flight
// software restarted beside a full test suite), and the first SYNCs,
// which find every process still warming up, get 2 s. On a slower machine (the vcan tier's
// emulated VM: ticks of 35 ms, the slowest 400 ms) the window is 4 times the slowest recent
// tick period, `slow_tick_ns` (a maximum decaying by 1 % per tick).
constexpr int64_t lockstep_answer_window_ns(uint64_t n, int64_t slow_tick_ns) {
  return std::max<int64_t>(n < 2 ? 2'000'000'000 : 400'000'000, 4 * slow_tick_ns);
}
// Detections the gateway makes itself (besides the master's heartbeat and EMCY events):
// Bus redundancy: the gateway's own node id and heartbeat (on the selected bus only), and what
// it configures in every device (object 0x2F10, kBusRedundancy): toggle after this long without
// the gateway's heartbeat on the device's bus, at most so many times. The window is twice the
// gateway's own detection time (a device's 500 ms heartbeat consumer), so the gateway moves
// first and the devices follow it, never the other way round.
constexpr uint8_t kMasterNodeId = 0x01;
constexpr uint16_t kMasterHeartbeatMs = 100;
constexpr uint16_t kDeviceToggleWindowMs = 1000;
constexpr uint8_t kDeviceMaxToggles = 4;
constexpr int64_t kLateHopNs = 50'000'000;   // telemetry_late: a set this far behind the fastest
                                             // other device's answer to its SYNC (answer_lateness.hpp) ...
constexpr int kLateSetsInARow = 3;           // ... so many times in a row
constexpr uint64_t kRejectedPerWindow = 2;   // frames_rejected: malformed frames of a device per window
constexpr uint64_t kForeignPerWindow = 20;   // babbling: frames of ids 0x001..0x07F per window
constexpr int64_t kDetectWindowNs = 1'000'000'000;

// FNV-1a of a fault's name: the seed of its frame-fault stream (same name, same frames hit).
uint64_t name_seed(const std::string& n) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (char c : n) h = (h ^ static_cast<uint8_t>(c)) * 0x100000001b3ULL;
  return h;
}

struct DeviceState {
  msg::DeviceHealth health{};
  bool dirty = true;
};

int run(node::NodeContext& ctx) {
  const auto& devices = ctx.entry->gateway.devices;
  const auto& sc = ctx.scenario.spacecraft;
  // Frame faults (can_frame_drop / delay / corrupt) act in this decorator, on both directions of
  // the gateway's traffic, whatever the backend (fault_channel.hpp).
  // With a redundant bus both buses sit under it (bus 0 the nominal, bus 1 the redundant), and
  // the gateway talks on the selected one (bus switching below).
  // Each bus metered right on its channel (BusStats: its load as the gateway sees it).
  can::RedundantChannel* pair = nullptr;
  std::vector<can::MeteredChannel*> meters;
  auto metered = [&](const std::string& spec) {
    auto m = std::make_unique<can::MeteredChannel>(can::open_channel(spec));
    meters.push_back(m.get());
    return m;
  };
  std::unique_ptr<can::Channel> wire = metered(ctx.opts.can);
  if (!ctx.opts.can_redundant.empty()) {
    auto p = std::make_unique<can::RedundantChannel>(std::move(wire), metered(ctx.opts.can_redundant));
    pair = p.get();
    wire = std::move(p);
  }
  auto can = std::make_unique<can::FaultChannel>(std::move(wire));
  // The buses by their scenario letters: bus 0 is the nominal one.
  const char nominal_letter = ctx.scenario.can.nominal;
  auto bus_letter = [&](uint8_t i) { return i == 0 ? nominal_letter : (nominal_letter == 'A' ? 'B' : 'A'); };
  auto bus_target = [&](uint8_t i) { return std::string("bus_") + static_cast<char>(bus_letter(i) - 'A' + 'a'); };

  std::vector<can_gateway::DeviceBridge> bridges;
  bridges.reserve(devices.size());
  std::vector<can_filter> filters = {{0x700, 0x780 | CAN_EFF_FLAG | CAN_RTR_FLAG},   // heartbeats
                                     {0x080, 0x780 | CAN_EFF_FLAG | CAN_RTR_FLAG},   // EMCY
                                     // 0x000..0x07F: only the master sends NMT; the rest no node
                                     // sends, so anything heard there is a babbling node.
                                     {0x000, 0x780 | CAN_EFF_FLAG | CAN_RTR_FLAG}};
  for (const auto& d : devices) {
    bridges.emplace_back(d);
    filters.push_back({0x580u + d.node_id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    for (uint32_t id : bridges.back().tpdo_ids()) filters.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  can->set_filters(filters);
  // On the standby bus only the devices' heartbeats count: heard there, a device is reachable
  // on both buses; heard there and not on the selected one, the selected bus is lost.
  std::vector<std::atomic<int64_t>> redundant_seen_ns(devices.size());
  std::vector<std::atomic<int>> standby_beats(devices.size());  // since the last one on the selected bus
  for (auto& t : redundant_seen_ns) t = 0;
  for (auto& b : standby_beats) b = 0;
  std::atomic<uint64_t> redundant_rx{0};

  canopen::MasterConfig mc;
  mc.max_slaves = std::max<std::size_t>(devices.size(), 1);
  if (pair) {
    // Its heartbeat, on the selected bus only, is what the devices toggle by (kBusRedundancy).
    mc.node_id = kMasterNodeId;
    mc.heartbeat_ms = kMasterHeartbeatMs;
  }
  canopen::Master master(mc);
  for (const auto& d : devices) master.add_slave(d.node_id, d.profile.heartbeat_consumer_ms);
  // The gateway services the master every 5 ms; a gap of 100 ms means the gateway itself did not
  // run (a frozen emulated machine, a starved host), not that the devices fell silent: the
  // heartbeat deadlines move by the span it did not watch (counted: heartbeat_stalls).
  master.set_heartbeat_stall_guard(100'000'000);
  std::atomic<bool> receiving{true};
  can_gateway::MasterLink link(*can, master, [](int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); });

  dds::Reader<msg::WheelCommand> commands(*ctx.participant);
  dds::Reader<msg::ThrusterCommand> thruster_commands(*ctx.participant);
  dds::Reader<msg::GimbalCommand> gimbal_commands(*ctx.participant);
  // Liveliness watched by the flight software (stream_watch.hpp); no deadline: the telemetry
  // answers the flight software's own commands.
  dds::Writer<msg::WheelTelemetry> telemetry(
      *ctx.participant, node::watched_qos(dds::TopicTraits<msg::WheelTelemetry>::default_qos(), ctx.scenario, false));
  dds::Writer<msg::ThrusterTelemetry> thruster_telemetry(*ctx.participant);
  dds::Writer<msg::GimbalTelemetry> gimbal_telemetry(*ctx.participant);
  dds::Writer<msg::WheelEffect> wheel_effect(*ctx.participant);
  dds::Writer<msg::ThrusterEffect> thruster_effect(*ctx.participant);
  dds::Writer<msg::GimbalEffect> gimbal_effect(*ctx.participant);
  dds::Writer<msg::DeviceHealth> device_health(*ctx.participant);
  dds::Writer<msg::BusStats> bus_stats(*ctx.participant);
  dds::WaitSet ws(*ctx.participant);
  ws.attach(commands);
  ws.attach(thruster_commands);
  ws.attach(gimbal_commands);

  std::atomic<uint64_t> frames_rx{0}, samples_in{0}, samples_out{0}, rejected{0}, sync_tx{0};
  std::atomic<uint64_t> last_tick{0};
  std::atomic<int64_t> last_t_ns{0};
  std::atomic<bool> can_closed{false};
  std::mutex tel_mutex;  // bridges' telemetry state and sync_ticks
  // (tick, t_ns) of every SYNC sent, in order: the n-th telemetry set of a device answers the
  // n-th of them. Sized for the whole run at start.
  std::vector<std::pair<uint64_t, int64_t>> sync_ticks;
  sync_ticks.reserve(ctx.scenario.ticks + 16);
  // When each SYNC went out [monotonic ns], for the CAN hop: SYNC sent -> the device's
  // telemetry set for it complete here (through the bus, the device, and back).
  std::vector<int64_t> sync_sent_ns;
  sync_sent_ns.reserve(ctx.scenario.ticks + 16);
  // Live timing (guarded by tel_mutex: the CAN hops are measured on the receive thread).
  std::vector<node::LatencyHistogram> can_hop(bridges.size());
  node::LatencyHistogram wheel_cmd_hop, jet_cmd_hop, gimbal_cmd_hop;
  node::TimingReport timing(*ctx.participant, ctx.opts.name);
  for (std::size_t i = 0; i < bridges.size(); ++i) {
    timing.add("can_sync_to_telemetry_" + bridges[i].device().name(), msg::TimingKind::can_hop, can_hop[i]);
  }
  uint64_t unattributed = 0;
  // The gateway's own detectors' inputs, from the receive thread.
  std::vector<std::atomic<uint64_t>> rejected_by(devices.size());  // malformed frames per device
  for (auto& r : rejected_by) r = 0;
  std::atomic<uint64_t> foreign_rx{0};  // frames of ids 0x001..0x07F
  std::atomic<int64_t> slow_tick_ns{0};  // decaying maximum of the wall time between SYNCs
  std::atomic<int64_t> usual_tick_ns{0};  // lockstep: average wall time between SYNCs (1/64 per tick)
  const bool lockstep_run = ctx.scenario.time.mode == config::TimeMode::lockstep;
  // Real time: sets counted for the wrong SYNC after a lost one (answer_lateness.hpp).
  constexpr int kShiftedSetsInARow = 3;
  // ... recognised only with a control period of at least 50 ms (wall), answered within
  // min(a quarter period, 10 ms) of the newer SYNC. With shorter periods (10x real time: 10 ms)
  // answers later than a period are common while the processes warm up, and three of them in
  // a row were taken for a lost set; the count then stays as it is.
  const int64_t period_wall_ns = static_cast<int64_t>(static_cast<double>(ctx.scenario.time.control_period_ns) /
                                                      ctx.scenario.time.time_scale);
  const int64_t shift_window_ns = period_wall_ns >= 50'000'000 ? std::min<int64_t>(period_wall_ns / 4, 10'000'000) : 0;
  can_gateway::ShiftJudge shifts(bridges.size(), kShiftedSetsInARow);  // tel_mutex
  std::vector<std::atomic<uint64_t>> shifted_pending(bridges.size());  // the count it was moved to (0: none)
  for (auto& p : shifted_pending) p = 0;
  uint64_t sets_skipped = 0;  // tel_mutex
  can_gateway::LatenessJudge lateness(bridges.size(), ctx.scenario.ticks + 16, kLateHopNs, kLateSetsInARow);  // tel_mutex
  struct LateRun {
    std::atomic<int64_t> hop_ns{0}, behind_ns{0};  // [ns] the set that made the run (0: none pending)
  };
  std::vector<LateRun> late_pending(bridges.size());
  auto device_of_id = [&](uint32_t id) -> int {
    for (std::size_t i = 0; i < devices.size(); ++i) {
      if (devices[i].node_id == (id & 0x7Fu)) return static_cast<int>(i);
    }
    return -1;
  };

  auto publish_telemetry = [&](can_gateway::DeviceBridge& b, uint64_t tick, int64_t t_ns, bool stale = false) {
    using TF = can_gateway::TelemetryField;
    const auto& d = b.device();
    const auto& t = b.telemetry();
    if (d.kind == DeviceKind::reaction_wheel) {
      msg::WheelTelemetry w{};
      w.wheel = static_cast<uint8_t>(d.wheel_index);
      w.tick = tick;
      w.t_ns = t_ns;
      w.speed_rad_s = t.get(TF::speed_rad_s, 0);
      w.torque_Nm = t.get(TF::torque_Nm, 0);
      w.status = static_cast<uint32_t>(t.get(TF::status, 0)) | (stale ? kTelemetryStale : 0u);
      if (telemetry.write(w)) ++samples_out;
      if (d.effect_from_telemetry) {
        msg::WheelEffect e{};
        e.wheel = w.wheel;
        e.tick = tick;
        e.t_ns = t_ns;
        e.torque_Nm = w.torque_Nm;
        if (wheel_effect.write(e)) ++samples_out;
      }
    } else if (d.kind == DeviceKind::thruster_valve) {
      for (std::size_t v = 0; v < d.thruster_indices.size(); ++v) {
        msg::ThrusterTelemetry tt{};
        tt.thruster = static_cast<uint8_t>(d.thruster_indices[v]);
        tt.tick = tick;
        tt.t_ns = t_ns;
        tt.on_time_s = t.get(TF::on_time_s, v);
        tt.cycles = static_cast<uint32_t>(t.get(TF::cycles, v));
        if (thruster_telemetry.write(tt)) ++samples_out;
        if (d.effect_from_telemetry) {
          msg::ThrusterEffect e{};
          e.thruster = tt.thruster;
          e.tick = tick;
          e.t_ns = t_ns;
          e.on_time_s = tt.on_time_s;
          e.thrust_N = sc.thrusters[static_cast<std::size_t>(d.thruster_indices[v])].thrust_N;
          if (thruster_effect.write(e)) ++samples_out;
        }
      }
    } else {
      for (std::size_t a = 0; a < d.joint_indices.size(); ++a) {
        msg::GimbalTelemetry g{};
        g.joint = static_cast<uint8_t>(d.joint_indices[a]);
        g.tick = tick;
        g.t_ns = t_ns;
        g.angle_rad = t.get(TF::angle_rad, a);
        g.rate_rad_s = t.get(TF::rate_rad_s, a);
        g.torque_Nm = t.get(TF::torque_Nm, a);
        g.status = static_cast<uint32_t>(t.get(TF::status, a)) | (stale ? kTelemetryStale : 0u);
        if (gimbal_telemetry.write(g)) ++samples_out;
        if (d.effect_from_telemetry) {
          msg::GimbalEffect e{};
          e.joint = g.joint;
          e.tick = tick;
          e.t_ns = t_ns;
          e.torque_Nm = g.torque_Nm;
          if (gimbal_effect.write(e)) ++samples_out;
        }
      }
    }
  };

  // CAN -> DDS and -> the master.
  std::thread rx_thread([&] {
    can::RxFrame rx{};
    while (receiving && !node::stop_requested() && !can_closed) {
      const can::Status st = can->receive(rx, 20);
      if (st == can::Status::timeout) continue;
      if (st == can::Status::closed) {
        can_closed = true;
        break;
      }
      if (st != can::Status::ok) continue;
      const uint32_t id = rx.frame.can_id & CAN_SFF_MASK;
      if (pair) {
        const bool hb = (rx.frame.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) == 0 && (id & 0x780u) == 0x700u;
        const int di = hb ? device_of_id(id) : -1;
        if (rx.bus != pair->selected()) {
          ++redundant_rx;
          if (di >= 0) {
            redundant_seen_ns[static_cast<std::size_t>(di)] = node::monotonic_ns();
            ++standby_beats[static_cast<std::size_t>(di)];
          }
          continue;
        }
        if (di >= 0) standby_beats[static_cast<std::size_t>(di)] = 0;
      }
      ++frames_rx;
      if (id > 0x000 && id < 0x080) {
        ++foreign_rx;
        continue;
      }
      bool pdo = false;
      {
        std::lock_guard lock(tel_mutex);
        for (auto& b : bridges) {
          if (!b.owns(id)) continue;
          pdo = true;
          const auto bi = static_cast<std::size_t>(&b - bridges.data());
          if (!b.on_tpdo(rx.frame)) {
            ++rejected_by[bi];
            if (rejected++ < 10) spdlog::warn("malformed TPDO 0x{:03x} from node {} (dlc {})", id, b.node_id(), rx.frame.can_dlc);
          } else if (b.tick_complete()) {
            // The n-th complete set answers the n-th SYNC sent ...
            uint64_t n = b.sets();
            // ... unless, in real time, sets were lost: the count then lags the SYNCs by as many.
            // A set is taken for the answer to a newer SYNC only when it came promptly after that
            // SYNC, as a device that answers every SYNC does (a late answer to its own SYNC lands
            // anywhere in the period); and only with periods long against answer times.
            const uint64_t lag = sync_sent_ns.size() > n + 1 ? sync_sent_ns.size() - 1 - n : 0;
            const bool shift_candidate =
                lag > 0 && shift_window_ns > 0 && node::monotonic_ns() - sync_sent_ns.back() <= shift_window_ns;
            bool lagging = false;
            if (!lockstep_run) {
              const uint64_t skip = shifts.on_set(bi, shift_candidate ? lag : 0);
              lagging = shift_candidate && skip == 0;
              if (skip > 0) {
                for (uint64_t k = n; k < n + skip && k < sync_ticks.size(); ++k) {
                  publish_telemetry(b, sync_ticks[k].first, sync_ticks[k].second, true);
                }
                shifted_pending[bi] = n + skip;
                sets_skipped += skip;
                n += skip;
              }
            }
            if (n < sync_sent_ns.size() && !lagging) {  // a lagging set's hop is not its own
              const int64_t hop = node::monotonic_ns() - sync_sent_ns[n];
              can_hop[bi].add(hop);
              const int64_t absolute_ns = std::max<int64_t>(kLateHopNs, 2 * slow_tick_ns.load(std::memory_order_relaxed));
              // Lockstep: behind by less than two usual tick periods is the machine's own jitter.
              const int64_t pace_ns = lockstep_run ? 2 * usual_tick_ns.load(std::memory_order_relaxed) : 0;
              if (const auto v = lateness.on_answer(bi, n, hop, absolute_ns, pace_ns); v.detection) {
                late_pending[bi].behind_ns = v.behind_ns;
                late_pending[bi].hop_ns = hop;
              }
            }
            if (n < sync_ticks.size()) {
              publish_telemetry(b, sync_ticks[n].first, sync_ticks[n].second);
              b.resync(n + 1);
            } else {
              // Counted past the SYNCs sent (a lag that was lateness after all): dropped, and
              // the count stays, so the answer to the next SYNC is counted for it.
              b.resync(n);
              if (unattributed++ < 10) spdlog::warn("telemetry set {} of node {} answers no SYNC sent", n, b.node_id());
            }
            if (n == 2) node::heap::watch_this_thread();  // this thread is warmed up too
          }
          break;
        }
      }
      if (pdo) continue;
      if (link.feed(rx.frame, node::monotonic_ns()) == canopen::RxResult::rejected) {
        if (const int di = device_of_id(id); di >= 0) ++rejected_by[static_cast<std::size_t>(di)];
        if (rejected++ < 10) spdlog::warn("malformed frame 0x{:03x} dlc {}", id, rx.frame.can_dlc);
      }
    }
  });
  auto stop_rx = [&] {
    receiving = false;
    rx_thread.join();
  };

  // --- Boot every device -------------------------------------------------------------------
  // What every device gets at configuration (and again after a reboot): its profile's writes,
  // and with a redundant bus the gateway's heartbeat to toggle by.
  std::vector<std::vector<config::SdoWrite>> configure(devices.size());
  for (std::size_t i = 0; i < devices.size(); ++i) {
    configure[i] = devices[i].profile.configure;
    if (!pair) continue;
    using DT = canopen::DataType;
    configure[i].push_back({0x1016, 1, static_cast<double>((uint32_t{kMasterNodeId} << 16) | kDeviceToggleWindowMs), DT::unsigned32});
    configure[i].push_back({config::kBusRedundancyObject, 1, static_cast<double>(kMasterNodeId), DT::unsigned8});
    configure[i].push_back({config::kBusRedundancyObject, 2, static_cast<double>(kDeviceMaxToggles), DT::unsigned8});
  }
  std::vector<DeviceState> state(devices.size());
  for (std::size_t i = 0; i < devices.size(); ++i) {
    auto& h = state[i].health;
    msg::set_text(h.device, devices[i].name());
    h.node_id = devices[i].node_id;
    h.wheel = devices[i].kind == DeviceKind::reaction_wheel ? static_cast<int16_t>(devices[i].wheel_index) : int16_t{-1};
  }
  auto index_of = [&](uint8_t node_id) -> int {
    for (std::size_t i = 0; i < devices.size(); ++i) {
      if (devices[i].node_id == node_id) return static_cast<int>(i);
    }
    return -1;
  };
  uint64_t hb_timeouts = 0, emcy_rx = 0;
  std::vector<bool> booted(devices.size(), false);
  // Faults: every injection, clearing and detection goes out as a FaultEvent.
  dds::Writer<msg::FaultEvent> fault_events(*ctx.participant);
  uint64_t fault_events_sent = 0, restarts = 0;
  std::vector<bool> needs_restart(devices.size(), false);
  std::vector<bool> telemetry_lost(devices.size(), false);
  std::vector<uint64_t> resynced_at(devices.size(), 0);  // lockstep: SYNCs sent when its missed sets were given up
  // Lockstep: device i's answers to the SYNCs before `upto` are given up: they go out stale (the
  // last values, kTelemetryStale), and its next set answers SYNC `upto`. Caller holds tel_mutex.
  uint64_t sets_given_up = 0;
  auto give_up_sets = [&](std::size_t i, uint64_t upto) -> uint64_t {
    auto& b = bridges[i];
    uint64_t given_up = 0;
    for (uint64_t n = b.sets(); n < upto && n < sync_ticks.size(); ++n, ++given_up) {
      publish_telemetry(b, sync_ticks[n].first, sync_ticks[n].second, true);
    }
    b.resync(upto);
    resynced_at[i] = upto;
    return given_up;
  };
  auto fault_event = [&](msg::FaultEventKind what, const std::string& fault, const std::string& target,
                         const std::string& kind, const std::string& message) {
    if (fault_events.write(msg::make_fault_event(what, last_t_ns, last_tick, ctx.opts.name, fault, target, kind, message))) {
      ++fault_events_sent;
    }
    else ctx.health->count_error();
  };
  // Bus switching (ECSS-E-ST-50-15C style): the selected bus is lost when a device's heartbeat
  // times out on it while the device goes on beating on the standby bus. The gateway then talks
  // on the other bus (its own heartbeat with it, which the devices toggle by), once per loss:
  // the other devices' timeouts on the lost bus are part of it.
  uint64_t bus_switches = 0, bus_timeouts_absorbed = 0, syncs_repeated = 0;
  int64_t last_switch_ns = 0;
  can_frame last_sync{};  // the last SYNC sent (flush), repeated on the new bus after a switch
  bool any_sync = false;
  auto switch_bus = [&](const config::GatewayDevice& d, int64_t late_ns) {
    const int64_t now = node::monotonic_ns();
    ++bus_timeouts_absorbed;
    const uint8_t from = pair->selected();
    if (bus_switches > 0 && now - last_switch_ns < 2 * int64_t{d.profile.heartbeat_consumer_ms} * 1'000'000) {
      spdlog::info("device {} (node {}): heartbeat missed on the bus just left, {}", d.name(), d.node_id,
                   pair->bus(from == 0 ? 1 : 0).name());
      return;
    }
    const uint8_t to = from == 0 ? 1 : 0;
    pair->select(to);
    ++bus_switches;
    last_switch_ns = now;
    const std::string lost = bus_target(from), taken = bus_target(to);
    // At once on the new bus: the gateway's heartbeat (the devices toggle on hearing it there
    // while their bus is silent), then the last SYNC again, for it may have gone out on the lost
    // bus. A device that did answer it ignores the repeat (same counter); one that missed it
    // answers it now, and steps the tick the plant waits for. Always: an answer the gateway gave
    // up on (published stale) does not mean the device ever saw that SYNC (seen: a run stalled
    // when the give-up came 1 ms before the switch), and a late answer to the repeat is
    // dropped, not counted for the next SYNC.
    can_frame hb{};
    hb.can_id = 0x700u + kMasterNodeId;
    hb.can_dlc = 1;
    hb.data[0] = static_cast<uint8_t>(canopen::NmtState::operational);
    (void)can->send(hb);
    if (any_sync) {
      (void)can->send(last_sync);
      ++syncs_repeated;
    }
    spdlog::warn("bus {} ({}) lost: device {} (node {}) silent on it for {} ms ({:.1f} ms late) but heard on bus {}; "
                 "switched to bus {} ({})", bus_letter(from), pair->bus(from).name(), d.name(), d.node_id,
                 d.profile.heartbeat_consumer_ms, static_cast<double>(late_ns) * 1e-6, bus_letter(to), bus_letter(to),
                 pair->bus(to).name());
    fault_event(msg::FaultEventKind::detected, "", lost, "bus_lost",
                fmt::format("bus {}: node {} silent {} ms on it, heard on bus {}", bus_letter(from), d.node_id,
                            d.profile.heartbeat_consumer_ms, bus_letter(to)));
    fault_event(msg::FaultEventKind::reaction, "", lost, "bus_switched",
                fmt::format("traffic and master heartbeat moved to bus {} ({})", bus_letter(to), taken));
  };
  auto handle_events = [&](bool log_boot) {
    canopen::MasterEvent e;
    while (link.pop_event(e)) {
      const int i = index_of(e.node_id);
      if (i < 0) continue;
      auto& h = state[static_cast<std::size_t>(i)].health;
      state[static_cast<std::size_t>(i)].dirty = true;
      const auto& d = devices[static_cast<std::size_t>(i)];
      // The master reports changes only (a boot-up, a state change, a missed or resumed
      // heartbeat, an EMCY): logging and reporting one may use the heap, which the loop's own
      // steady state may not (heap_watch.hpp).
      node::heap::Pause pause;
      if (e.kind == canopen::MasterEventKind::heartbeat) {
        using K = canopen::HeartbeatEventKind;
        h.nmt_state = to_msg(e.heartbeat.state);
        switch (e.heartbeat.kind) {
          case K::boot_up:
            booted[static_cast<std::size_t>(i)] = true;
            h.heartbeat_ok = true;
            if (log_boot) spdlog::info("device {} (node {}) boot-up", d.name(), d.node_id);
            else {
              spdlog::warn("device {} (node {}) rebooted during the run: configuring and starting it again",
                           d.name(), d.node_id);
              needs_restart[static_cast<std::size_t>(i)] = true;
              {
                std::lock_guard lock(tel_mutex);
                bridges[static_cast<std::size_t>(i)].resync(sync_sent_ns.size());  // its next set answers the next SYNC
              }
              fault_event(msg::FaultEventKind::detected, "", d.name(), "device_rebooted",
                          fmt::format("node {} sent a boot-up during the run", d.node_id));
            }
            break;
          case K::timeout:
            if (!log_boot && pair && standby_beats[static_cast<std::size_t>(i)] >= 2) {
              // Heard on the standby bus since, and not on this one: the bus, not the device.
              switch_bus(d, e.heartbeat.late_ns);
              break;
            }
            ++hb_timeouts;
            h.heartbeat_ok = false;
            ++h.heartbeat_timeouts;
            h.last_timeout_latency_ns = e.heartbeat.late_ns;
            ctx.health->count_warning();
            spdlog::warn("device {} (node {}): heartbeat missed ({} ms consumer time, {:.1f} ms late)",
                         d.name(), d.node_id, d.profile.heartbeat_consumer_ms, static_cast<double>(e.heartbeat.late_ns) * 1e-6);
            if (!log_boot) {
              fault_event(msg::FaultEventKind::detected, "", d.name(), "heartbeat_lost",
                          fmt::format("node {}: no heartbeat for {} ms", d.node_id, d.profile.heartbeat_consumer_ms));
            }
            break;
          case K::resumed:
            h.heartbeat_ok = true;
            spdlog::info("device {} (node {}): heartbeat back ({:.1f} ms after the deadline)", d.name(),
                         d.node_id, static_cast<double>(e.heartbeat.late_ns) * 1e-6);
            break;
          default:
            h.heartbeat_ok = true;
            break;
        }
      } else if (e.kind == canopen::MasterEventKind::emcy) {
        ++emcy_rx;
        ++h.emcy_count;
        h.last_emcy_code = e.emcy.error_code;
        h.error_register = e.emcy.error_register;
        if (e.emcy.error_code == 0) {
          spdlog::info("device {} (node {}): EMCY error reset, register 0x{:02x}", d.name(), d.node_id,
                       e.emcy.error_register);
        } else {
          ctx.health->count_warning();
          if (!log_boot) {
            fault_event(msg::FaultEventKind::detected, "", d.name(), "emcy",
                        fmt::format("node {}: EMCY 0x{:04x}, register 0x{:02x}", d.node_id, e.emcy.error_code,
                                    e.emcy.error_register));
          }
          spdlog::warn("device {} (node {}): EMCY 0x{:04x}, register 0x{:02x}, data {:02x} {:02x} {:02x} {:02x} {:02x}",
                       d.name(), d.node_id, e.emcy.error_code, e.emcy.error_register, e.emcy.manufacturer[0],
                       e.emcy.manufacturer[1], e.emcy.manufacturer[2], e.emcy.manufacturer[3],
                       e.emcy.manufacturer[4]);
        }
      }
    }
  };
  constexpr int64_t kHealthRefreshNs = 500'000'000, kBusStatsNs = 1'000'000'000;
  int64_t next_health_refresh_ns = 0, next_bus_stats_ns = 0, bus_snap_ns = 0;
  std::vector<can::MeteredChannel::Snapshot> bus_snaps(meters.size());
  auto publish_health = [&] {
    if (pair) {
      const int64_t now = node::monotonic_ns();
      for (std::size_t i = 0; i < devices.size(); ++i) {
        const int64_t seen = redundant_seen_ns[i];
        const bool ok = seen != 0 && now - seen < int64_t{devices[i].profile.heartbeat_consumer_ms} * 1'000'000;
        if (ok != state[i].health.redundant_bus_ok) {
          state[i].health.redundant_bus_ok = ok;
          state[i].dirty = true;
          if (!ok && seen != 0) {
            ctx.health->count_warning();
            spdlog::warn("device {} (node {}): heartbeat lost on the standby bus {}", devices[i].name(),
                         devices[i].node_id, pair->bus(pair->selected() == 0 ? 1 : 0).name());
          }
        }
      }
    }
    // Twice a second every device again, with its heartbeat's age (a state topic otherwise
    // changes only with an event: a reader could not tell a quiet device from a stale report).
    const int64_t now = node::monotonic_ns();
    const bool refresh = now >= next_health_refresh_ns;
    if (refresh) next_health_refresh_ns = now + kHealthRefreshNs;
    for (std::size_t i = 0; i < state.size(); ++i) {
      auto& s = state[i];
      if (!s.dirty && !refresh) continue;
      const auto heard = link.last_heard_ns(devices[i].node_id);
      s.health.heartbeat_age_ms =
          heard ? static_cast<uint32_t>(std::clamp<int64_t>((now - *heard) / 1'000'000, 0, msg::kNoHeartbeatYet - 1))
                : msg::kNoHeartbeatYet;
      s.health.t_ns = last_t_ns;
      if (!device_health.write(s.health)) ctx.health->count_error();
      s.dirty = false;
    }
    // Once a second each bus's traffic (as this gateway sees it: what it sends and receives).
    if (now >= next_bus_stats_ns) {
      const bool first = next_bus_stats_ns == 0;
      next_bus_stats_ns = now + kBusStatsNs;
      for (std::size_t b = 0; b < meters.size(); ++b) {
        const auto snap = meters[b]->snapshot();
        msg::BusStats st{};
        st.bus[0] = bus_letter(static_cast<uint8_t>(b));
        msg::set_text(st.channel, meters[b]->name());
        st.t_ns = last_t_ns;
        st.load_pct = first ? 0.0 : 100.0 * can::MeteredChannel::load_between(bus_snaps[b], snap, now - bus_snap_ns);
        st.peak_pct = 100.0 * snap.peak_window_load;
        st.frames = snap.frames;
        st.error_frames = snap.error_frames;
        st.selected = pair == nullptr || pair->selected() == b;
        bus_snaps[b] = snap;
        if (!bus_stats.write(st)) ctx.health->count_error();
      }
      bus_snap_ns = now;
    }
  };
  auto fail = [&](const std::string& why) {
    spdlog::error("{}", why);
    ctx.health->publish(msg::NodeState::error, 0, why);
    publish_health();
    stop_rx();
    return 2;
  };

  const int64_t boot_start = node::monotonic_ns();
  master.start(boot_start);
  for (const auto& d : devices) link.send_nmt(canopen::NmtCommand::reset_communication, d.node_id, boot_start);
  for (std::size_t i = 0; i < devices.size(); ++i) {
    const auto& d = devices[i];
    const int64_t deadline = node::monotonic_ns() + d.profile.boot_timeout_ms * 1'000'000;
    while (!booted[i] && !node::stop_requested() && !can_closed) {
      link.service(node::monotonic_ns());
      handle_events(true);
      if (node::monotonic_ns() > deadline) {
        return fail("device " + d.name() + " (node " + std::to_string(d.node_id) + ") sent no boot-up within " +
                    std::to_string(d.profile.boot_timeout_ms) + " ms of NMT reset communication: is it on " +
                    can->name() + "?");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (node::stop_requested() || can_closed) break;
    const int to = static_cast<int>(d.profile.boot_timeout_ms);
    uint32_t got[3] = {0, 0, 0};
    const int subs = d.profile.revision ? 3 : 2;
    for (int s = 0; s < subs; ++s) {
      const auto r = link.upload(d.node_id, 0x1018, static_cast<uint8_t>(s + 1), to);
      if (!r.ok) {
        return fail("device " + d.name() + " (node " + std::to_string(d.node_id) + "): reading identity 0x1018sub" +
                    std::to_string(s + 1) + ": " + r.error);
      }
      got[s] = le_u32(r.data);
    }
    const bool id_ok = got[0] == d.profile.vendor_id && got[1] == d.profile.product_code &&
                       (!d.profile.revision || got[2] == *d.profile.revision);
    state[i].health.identity_ok = id_ok;
    state[i].dirty = true;
    if (!id_ok) {
      return fail(fmt::format("device {} (node {}): identity 0x1018 vendor 0x{:08x} product 0x{:08x}{} does not "
                              "match its profile {} (vendor 0x{:08x} product 0x{:08x}{})",
                              d.name(), d.node_id, got[0], got[1],
                              d.profile.revision ? fmt::format(" revision 0x{:08x}", got[2]) : "",
                              d.profile.file.string(), d.profile.vendor_id, d.profile.product_code,
                              d.profile.revision ? fmt::format(" revision 0x{:08x}", *d.profile.revision) : ""));
    }
    for (const auto& w : configure[i]) {
      const auto r = link.download(d.node_id, w.index, w.sub, value_bytes(w), to);
      if (!r.ok) {
        const bool ours = w.index == 0x1016 || w.index == config::kBusRedundancyObject;
        return fail(fmt::format("device {} (node {}): configuring 0x{:04x}sub{} = {} {}: {}", d.name(), d.node_id,
                                w.index, w.sub, w.value,
                                ours ? "for bus redundancy (can.redundant: the device needs 0x1016 and 0x2F10)"
                                     : "from " + d.profile.file.string(),
                                r.error));
      }
    }
    link.send_nmt(canopen::NmtCommand::start, d.node_id, node::monotonic_ns());
  }
  for (std::size_t i = 0; i < devices.size() && !node::stop_requested() && !can_closed; ++i) {
    const auto& d = devices[i];
    const int64_t deadline = node::monotonic_ns() + d.profile.boot_timeout_ms * 1'000'000;
    while (link.state(d.node_id) != canopen::NmtState::operational && !node::stop_requested()) {
      link.service(node::monotonic_ns());
      handle_events(true);
      if (node::monotonic_ns() > deadline) {
        return fail("device " + d.name() + " (node " + std::to_string(d.node_id) +
                    ") did not report operational after NMT start");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  handle_events(true);
  const double boot_ms = static_cast<double>(node::monotonic_ns() - boot_start) * 1e-6;
  publish_health();

  ctx.health->publish(msg::NodeState::active, 0, std::to_string(devices.size()) + " devices operational");
  spdlog::info("gateway active on {}{}: {} CANopen devices operational after {:.0f} ms", can->name(),
               pair ? fmt::format(" (bus {} nominal, bus {} redundant: {})", bus_letter(0), bus_letter(1), pair->bus(1).name())
                    : std::string(),
               devices.size(), boot_ms);

  bool have_wheels = false, have_valves = false, have_gimbals = false;
  for (const auto& d : devices) {
    have_wheels |= d.kind == DeviceKind::reaction_wheel;
    have_valves |= d.kind == DeviceKind::thruster_valve;
    have_gimbals |= d.kind == DeviceKind::gimbal_motor;
  }
  if (have_wheels) timing.add("dds_hop_WheelCommand", msg::TimingKind::dds_hop, wheel_cmd_hop);
  if (have_valves) timing.add("dds_hop_ThrusterCommand", msg::TimingKind::dds_hop, jet_cmd_hop);
  if (have_gimbals) timing.add("dds_hop_GimbalCommand", msg::TimingKind::dds_hop, gimbal_cmd_hop);
  uint64_t tx_errors = 0, frames_tx = 0;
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
  uint64_t dropped_commands = 0, stale_commands = 0;
  // The scenario's device faults, injected by SDO at their tick before its SYNC goes out (so a
  // lockstep run injects at the same tick every time), cleared at until_tick.
  // Live ones (`hil fault inject`, FaultCommand) are appended as they come.
  // Only the device and CAN families are the gateway's; sensor and process faults have their
  // own owners (faults.hpp, FaultOwner).
  std::vector<config::FaultSpec> faults;
  for (const auto& f : ctx.scenario.faults) {
    if (f.owner == config::FaultOwner::can_gateway) faults.push_back(f);
  }
  faults.reserve(faults.size() + 64);
  std::vector<uint8_t> fault_state(faults.size(), 0);  // 0 pending, 1 injected, 2 done
  fault_state.reserve(faults.capacity());
  dds::Reader<msg::FaultCommand> fault_commands(*ctx.participant);
  ws.attach(fault_commands);
  uint64_t fault_commands_rejected = 0;
  auto take_fault_commands = [&] {
    msg::FaultCommand c{};
    while (fault_commands.take(c)) {
      node::heap::Pause pause;  // an operator's command, not the loop's steady state
      const std::string name = c.name.data(), target = c.target.data(), kind = c.kind.data();
      // Another owner's kind is not ours to answer; an unknown kind is refused here.
      if (const auto owner = config::fault_owner(kind); owner && *owner != config::FaultOwner::can_gateway) continue;
      bool mine = false;
      for (const auto& d : devices) {
        mine |= d.name() == target || std::find(d.thrusters.begin(), d.thrusters.end(), target) != d.thrusters.end() ||
                std::find(d.joints.begin(), d.joints.end(), target) != d.joints.end();
      }
      if (!mine && ctx.scenario.nodes_of(config::NodeType::can_gateway).size() > 1) continue;  // another gateway's
      std::string why;
      for (const auto& f : faults) {
        if (f.name == name) why = "fault name '" + name + "' already used in this run";
      }
      if (why.empty()) {
        try {
          const double period_s = static_cast<double>(ctx.scenario.time.control_period_ns) * 1e-9;
          const double now_s = static_cast<double>(last_t_ns) * 1e-9 + period_s;  // the next tick
          auto spec = config::parse_fault_command(ctx.scenario, name, target, kind, c.params.data(), now_s, c.for_s);
          spdlog::info("fault command {} from {}: {} {} at the next tick", name, c.sender.data(), kind, target);
          faults.push_back(std::move(spec));
          fault_state.push_back(0);
        } catch (const config::ConfigError& e) {
          why = e.what();
        }
      }
      if (!why.empty()) {
        ++fault_commands_rejected;
        spdlog::warn("fault command {} from {} rejected: {}", name, c.sender.data(), why);
        fault_event(msg::FaultEventKind::rejected, name, target, kind, why);
      }
    }
  };
  uint64_t faults_injected = 0, fault_writes_failed = 0;
  // FDIR isolation asked by the flight software (ThrusterCommand::isolate_mask): the latch valve
  // of each valve bank feeding an isolated thruster is shut by SDO (0x2201 = 0, before the
  // SYNC, so the bank stops at that tick), once; a bistable latch keeps its position.
  std::vector<bool> latch_shut(devices.size(), false);
  uint64_t latches_shut = 0;
  uint8_t latch_mask_done = 0;  // the isolate_mask bits already acted on
  auto shut_latches = [&](uint8_t mask) {
    if ((mask & ~latch_mask_done) == 0) return;  // nothing new asked: no walk
    latch_mask_done = static_cast<uint8_t>(latch_mask_done | mask);
    for (std::size_t i = 0; i < devices.size(); ++i) {
      const auto& d = devices[i];
      if (d.kind != DeviceKind::thruster_valve || latch_shut[i]) continue;
      bool feeds = false;
      std::string names;
      for (std::size_t v = 0; v < d.thruster_indices.size(); ++v) {
        const int t = d.thruster_indices[v];
        if (t >= 0 && t < 8 && ((mask >> t) & 1u)) feeds = true;
      }
      if (!feeds) continue;
      node::heap::Pause pause;  // the FDIR acting, not the loop
      latch_shut[i] = true;     // asked once: a refusal is reported, not retried every tick
      for (const auto& n : d.thrusters) names += (names.empty() ? "" : ", ") + n;
      const auto r = link.download(d.node_id, 0x2201, 0, {0x00}, 200);
      if (r.ok) {
        ++latches_shut;
        spdlog::warn("device {} (node {}): latch valve shut on the flight software's request (thrusters {})", d.name(),
                     d.node_id, names);
        fault_event(msg::FaultEventKind::reaction, "", d.name(), "latch_shut",
                    fmt::format("node {}: latch valve shut (0x2201 = 0): thrusters {} unfed", d.node_id, names));
      } else {
        ctx.health->count_error();
        spdlog::error("device {} (node {}): shutting the latch valve failed: {}", d.name(), d.node_id, r.error);
        fault_event(msg::FaultEventKind::reaction, "", d.name(), "latch_shut",
                    fmt::format("node {}: shutting the latch valve failed: {}", d.node_id, r.error));
      }
    }
  };
  // CAN faults: frame faults are rules of the fault channel (slot per fault), a babbling node
  // is a channel of its own on the same bus, flooding from a thread (one at a time).
  std::vector<int> can_slot;
  struct Babbler {
    std::unique_ptr<can::Channel> ch;
    std::atomic<bool> stop{false};
    std::atomic<uint64_t> sent{0};
    std::thread th;
    std::size_t fault = 0;
    ~Babbler() {
      stop = true;
      if (th.joinable()) th.join();
    }
  };
  std::unique_ptr<Babbler> babbler;
  uint64_t babbled = 0;
  auto is_can_kind = [](const std::string& k) { return k.rfind("can_frame_", 0) == 0 || k == "can_babbling"; };
  auto inject_can = [&](std::size_t i) -> std::string {
    const auto& f = faults[i];
    if (can_slot.size() < faults.size()) can_slot.resize(faults.size(), -1);
    if (f.kind == "can_babbling") {
      if (babbler) return "a babbling node (" + faults[babbler->fault].name + ") is already on the bus";
      auto b = std::make_unique<Babbler>();
      b->ch = can::open_channel(ctx.opts.can);
      b->fault = i;
      const auto id = static_cast<canid_t>(f.num.at("id"));
      const auto period_ns = static_cast<int64_t>(1e9 / f.num.at("rate_hz"));
      b->th = std::thread([bb = b.get(), id, period_ns] {
        can_frame fr{};
        fr.can_id = id;
        fr.can_dlc = 8;
        std::fill(std::begin(fr.data), std::end(fr.data), uint8_t{0xFF});
        timespec next{};
        ::clock_gettime(CLOCK_MONOTONIC, &next);
        while (!bb->stop) {
          if (bb->ch->send(fr) == can::Status::ok) ++bb->sent;
          next.tv_nsec += period_ns;
          while (next.tv_nsec >= 1'000'000'000) {
            next.tv_nsec -= 1'000'000'000;
            ++next.tv_sec;
          }
          ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
        }
      });
      babbler = std::move(b);
      return {};
    }
    can::FrameFaultRule r;
    r.kind = f.kind == "can_frame_drop"    ? can::FrameFaultKind::drop
             : f.kind == "can_frame_delay" ? can::FrameFaultKind::delay
                                           : can::FrameFaultKind::corrupt;
    r.fraction = f.num.at("fraction");
    if (const auto d = f.num.find("delay_ms"); d != f.num.end()) r.delay_ns = static_cast<int64_t>(d->second * 1e6);
    if (const auto b = f.num.find("bits"); b != f.num.end()) r.bits = static_cast<uint8_t>(b->second);
    r.directions = static_cast<uint8_t>(f.num.at("direction"));
    r.seed = name_seed(f.name);
    for (uint32_t id : f.ids) {
      if (r.id_count < r.ids.size()) r.ids[r.id_count++] = id;
    }
    r.invert_ids = f.num.count("ids_inverted") != 0;
    can_slot[i] = can->add_rule(r);
    return can_slot[i] < 0 ? std::string("all ") + std::to_string(can::kMaxFaultRules) + " frame-fault slots are in use"
                           : std::string();
  };
  auto clear_can = [&](std::size_t i) -> std::string {
    if (faults[i].kind == "can_babbling") {
      if (babbler && babbler->fault == i) {
        babbled += babbler->sent;
        babbler.reset();
      }
      return {};
    }
    if (i < can_slot.size()) can->remove_rule(can_slot[i]);
    return {};
  };
  auto write_all = [&](const config::FaultSpec& f, const std::vector<config::FaultWrite>& writes, bool answers) {
    for (const auto& w : writes) {
      std::vector<uint8_t> bytes(w.size);
      for (std::size_t b = 0; b < w.size; ++b) bytes[b] = static_cast<uint8_t>(w.value >> (8 * b));
      const auto r = link.download(f.node_id, w.index, w.sub, bytes, answers ? 200 : 20);
      if (!r.ok && answers) return fmt::format("0x{:04x}sub{}: {}", w.index, w.sub, r.error);
    }
    return std::string();
  };
  auto apply_faults = [&](uint64_t tick) {
    for (std::size_t i = 0; i < faults.size(); ++i) {
      const auto& f = faults[i];
      if (fault_state[i] == 0 && tick >= f.at_tick) {
        node::heap::Pause pause;  // the bench acting, not the loop
        const std::string err = is_can_kind(f.kind) ? inject_can(i) : write_all(f, f.inject, f.device_answers_inject);
        fault_state[i] = f.until_tick ? 1 : 2;
        if (err.empty()) {
          ++faults_injected;
          spdlog::info("fault {} injected at tick {}: {} {} ({})", f.name, tick, f.kind, f.target, f.describe);
          fault_event(msg::FaultEventKind::injected, f.name, f.device, f.kind, f.describe);
        } else {
          ++fault_writes_failed;
          ctx.health->count_error();
          spdlog::error("fault {}: {} refused the injection: {}", f.name, f.device, err);
          fault_event(msg::FaultEventKind::rejected, f.name, f.device, f.kind,
                      (is_can_kind(f.kind) ? "refused: " : "device refused: ") + err);
          fault_state[i] = 2;
        }
      } else if (fault_state[i] == 1 && f.until_tick && tick >= *f.until_tick) {
        node::heap::Pause pause;
        const std::string err = is_can_kind(f.kind) ? clear_can(i) : write_all(f, f.clear, true);
        fault_state[i] = 2;
        if (err.empty()) {
          spdlog::info("fault {} cleared at tick {}", f.name, tick);
          fault_event(msg::FaultEventKind::cleared, f.name, f.device, f.kind,
                      is_can_kind(f.kind) ? "CAN fault removed" : "healthy values written back");
        } else {
          ++fault_writes_failed;
          spdlog::error("fault {}: clearing on device {} failed: {}", f.name, f.device, err);
          fault_event(msg::FaultEventKind::rejected, f.name, f.device, f.kind, "clearing failed: " + err);
        }
      }
    }
  };
  // A device that rebooted during the run (power cycle) gets its profile's configuration and
  // NMT start again, as at boot.
  auto restart_rebooted = [&] {
    for (std::size_t i = 0; i < devices.size(); ++i) {
      if (!needs_restart[i]) continue;
      needs_restart[i] = false;
      node::heap::Pause pause;
      const auto& d = devices[i];
      std::string err;
      for (const auto& w : configure[i]) {
        const auto r = link.download(d.node_id, w.index, w.sub, value_bytes(w), static_cast<int>(d.profile.boot_timeout_ms));
        if (!r.ok) err = fmt::format("configuring 0x{:04x}sub{}: {}", w.index, w.sub, r.error);
      }
      link.send_nmt(canopen::NmtCommand::start, d.node_id, node::monotonic_ns());
      ++restarts;
      if (err.empty()) spdlog::info("device {} (node {}) configured and started again", d.name(), d.node_id);
      else spdlog::error("device {} (node {}) after its reboot: {}", d.name(), d.node_id, err);
      fault_event(msg::FaultEventKind::detected, "", d.name(), "device_restarted",
                  err.empty() ? std::string("configured and started again") : err);
    }
  };
  auto flush = [&] {
    int64_t answer_wait_ns = 0;  // [ns] spent below waiting for answers that never came
    if ((have_wheels && !have_wc) || (have_valves && !have_tc) || (have_gimbals && !have_gc)) return;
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
    // A tick at or before the last one sent is history, not a command: a restarted flight
    // software is served its sensors' unacknowledged history first (the writers keep it for the
    // dead reader until its lease runs out) and may command those past ticks. A SYNC for one
    // would step every device a tick the plant has left (seen: rw_x 9 ticks ahead, its answers
    // counted for the wrong SYNCs).
    if (any_sync && newest <= last_tick) {
      ++stale_commands;
      node::heap::Pause pause;
      if (stale_commands <= 10) {
        spdlog::warn("command for tick {} dropped: tick {} went out already", newest, last_tick.load());
      }
      have_wc = have_tc = have_gc = false;
      return;
    }
    {
      std::lock_guard lock(tel_mutex);
      last_tick = newest;
      last_t_ns = have_wheels ? wc.t_ns : have_valves ? tc.t_ns : gc.t_ns;
      sync_ticks.emplace_back(newest, last_t_ns);
    }
    // Device events first, each tick (not only on the 5 ms service timer): a lockstep run
    // then sees a device's EMCY at the same tick every time.
    handle_events(false);
    restart_rebooted();
    // Telemetry lost: in lockstep every device's answer to the previous SYNC must be in before
    // the next SYNC goes out (CAN follows the tick; the wait is bounded and normally nil, the
    // answer arrives long before the next tick's commands); a device that has not answered
    // within lockstep_answer_window_ns() is lost at this tick. In real time a device is lost once it has
    // answered none of the last kTelemetryLostSyncs SYNCs and the oldest of them went out
    // kTelemetryLostSyncs - 0.5 control periods of wall time ago: SYNCs sent in a burst (a
    // restarted flight software catching up on the ticks it missed) do not count as silence.
    constexpr uint64_t kTelemetryLostSyncs = 3;
    const bool lockstep = ctx.scenario.time.mode == config::TimeMode::lockstep;
    const auto silent_ns = static_cast<int64_t>((static_cast<double>(kTelemetryLostSyncs) - 0.5) *
                                                static_cast<double>(ctx.scenario.time.control_period_ns) /
                                                ctx.scenario.time.time_scale);
    auto unanswered_for = [&](const auto& b) {
      std::lock_guard lock(tel_mutex);
      const uint64_t n = b.sets();
      return n < sync_sent_ns.size() ? node::monotonic_ns() - sync_sent_ns[n] : int64_t{0};
    };
    for (std::size_t i = 0; i < bridges.size(); ++i) {
      auto& b = bridges[i];
      if (!b.has_synchronous_telemetry()) continue;
      auto behind = [&] {
        std::lock_guard lock(tel_mutex);
        return sync_sent_ns.size() - std::min<uint64_t>(b.sets(), sync_sent_ns.size());
      };
      uint64_t late = behind();
      if (lockstep && late > 0 && !telemetry_lost[i]) {
        const int64_t wait_start = node::monotonic_ns();
        const int64_t give_up = wait_start + lockstep_answer_window_ns(b.sets(), slow_tick_ns.load());
        while ((late = behind()) > 0 && node::monotonic_ns() < give_up && !node::stop_requested()) {
          std::this_thread::sleep_for(std::chrono::microseconds(50));
        }
        if (late > 0) answer_wait_ns += node::monotonic_ns() - wait_start;  // waited in vain
      }
      if (lockstep && late > 0 && state[i].health.heartbeat_ok) {
        // Given up before the next SYNC leaves: the sets it missed go out stale now, and its next
        // set answers the next SYNC. Left to detect() (on the service timer) the answer to that
        // next SYNC could arrive first and be counted against the SYNC it missed.
        std::lock_guard lock(tel_mutex);
        sets_given_up += give_up_sets(i, sync_sent_ns.size());
      }
      const bool lost = lockstep ? late > 0 : late >= kTelemetryLostSyncs && unanswered_for(b) > silent_ns;
      if (lost && !telemetry_lost[i]) {
        telemetry_lost[i] = true;
        node::heap::Pause pause;
        fault_event(msg::FaultEventKind::detected, "", b.device().name(), "telemetry_lost",
                    fmt::format("node {}: no answer to the last {} SYNC(s)", b.device().node_id, late));
        spdlog::warn("device {} (node {}): no answer to the last {} SYNC(s)", b.device().name(), b.device().node_id, late);
      } else if (late == 0 && telemetry_lost[i] && b.sets() > resynced_at[i]) {  // answered again
        telemetry_lost[i] = false;
      }
    }
    apply_faults(newest);
    if (have_valves && tc.isolate_mask != 0) shut_latches(tc.isolate_mask);
    for (auto& b : bridges) {
      const auto& d = b.device();
      can_gateway::ChannelCommands cmd{};
      if (d.kind == DeviceKind::reaction_wheel) {
        const auto i = static_cast<std::size_t>(d.wheel_index);
        cmd.torque_Nm[0] = i < wc.count ? wc.torque_Nm[i] : 0.0;
      } else if (d.kind == DeviceKind::thruster_valve) {
        for (std::size_t v = 0; v < d.thruster_indices.size() && v < can_gateway::kMaxChannels; ++v) {
          const auto i = static_cast<std::size_t>(d.thruster_indices[v]);
          cmd.on_time_s[v] = i < tc.count ? tc.on_time_s[i] : 0.0;
        }
      } else {
        for (std::size_t a = 0; a < d.joint_indices.size() && a < can_gateway::kMaxChannels; ++a) {
          const auto i = static_cast<std::size_t>(d.joint_indices[a]);
          cmd.torque_Nm[a] = i < gc.count ? gc.torque_Nm[i] : 0.0;
        }
      }
      for (const auto& f : b.encode_commands(cmd)) send(f);
    }
    {
      std::lock_guard lock(tel_mutex);
      const int64_t now = node::monotonic_ns();
      if (!sync_sent_ns.empty()) {
        const int64_t slow = slow_tick_ns.load(std::memory_order_relaxed);
        // The machine's pace, not the gateway's own waits for lost answers (counted in, a lost
        // answer would widen the next window 4 times over, and so on).
        const int64_t period = now - sync_sent_ns.back() - answer_wait_ns;
        slow_tick_ns.store(std::max(period, slow - slow / 100), std::memory_order_relaxed);
        // The usual period: not from the first SYNCs (every process still warming up), then an
        // average over the first 16 periods, then a running one with weight 1/64.
        if (const std::size_t k = sync_sent_ns.size(); k >= 3) {
          const int64_t usual = usual_tick_ns.load(std::memory_order_relaxed);
          const int64_t w = std::min<int64_t>(static_cast<int64_t>(k) - 2, 64);
          usual_tick_ns.store(usual + (period - usual) / w, std::memory_order_relaxed);
        }
      }
      sync_sent_ns.push_back(now);
      lateness.on_sync();
    }
    last_sync = canopen::encode_sync(canopen::kSyncCobIdDefault, static_cast<uint8_t>(newest % 240u + 1u));
    any_sync = true;
    send(last_sync);
    if (++sync_tx == 2) node::heap::watch_this_thread();  // warmed up: no heap from here on
    have_wc = have_tc = have_gc = false;
  };
  // The gateway's own detectors, on the main thread (events carry the current tick):
  //  - lockstep: a device whose answer to a SYNC is not in lockstep_answer_window_ns() after it while its
  //    heartbeat is fine lost that answer (a frame fault): the tick's telemetry goes out with the
  //    last values, flagged kTelemetryStale, so the flight software does not wait for it, and the
  //    device's next set answers the next SYNC (telemetry_lost);
  //  - telemetry_late: kLateSetsInARow sets in a row more than kLateHopNs behind the other devices';
  //  - frames_rejected: kRejectedPerWindow malformed frames of one device within a window;
  //  - babbling: kForeignPerWindow frames within a window on ids 0x001..0x07F, which no node sends.
  uint64_t detections_rejected = 0, detections_babbling = 0, detections_late = 0;
  std::vector<uint64_t> rejected_mark(devices.size(), 0);
  std::vector<bool> rejected_alarm(devices.size(), false);
  uint64_t foreign_mark = 0;
  bool babbling_alarm = false;
  int64_t window_end = 0;
  auto detect = [&] {
    const int64_t now = node::monotonic_ns();
    if (lockstep_run) {
      for (std::size_t i = 0; i < bridges.size(); ++i) {
        auto& b = bridges[i];
        if (!b.has_synchronous_telemetry() || !state[i].health.heartbeat_ok) continue;
        uint64_t n = 0;
        bool gave_up = false;
        {
          std::lock_guard lock(tel_mutex);
          n = b.sets();
          if (n < sync_sent_ns.size() && n < sync_ticks.size() && now - sync_sent_ns[n] > lockstep_answer_window_ns(n, slow_tick_ns.load())) {
            sets_given_up += give_up_sets(i, n + 1);
            gave_up = true;
          }
        }
        if (!gave_up) continue;
        if (telemetry_lost[i]) continue;
        telemetry_lost[i] = true;
        node::heap::Pause pause;
        fault_event(msg::FaultEventKind::detected, "", b.device().name(), "telemetry_lost",
                    fmt::format("node {}: no answer to SYNC {} within {} ms: its last values published, flagged stale",
                                b.device().node_id, n, lockstep_answer_window_ns(n, slow_tick_ns.load()) / 1'000'000));
        spdlog::warn("device {} (node {}): no answer to SYNC {} (heartbeat fine): telemetry published stale",
                     b.device().name(), b.device().node_id, n);
      }
    }
    for (std::size_t i = 0; i < bridges.size(); ++i) {  // real time: sets counted for the wrong SYNC
      const uint64_t moved_to = shifted_pending[i].exchange(0);
      if (moved_to == 0) continue;
      resynced_at[i] = moved_to;
      if (telemetry_lost[i]) continue;
      telemetry_lost[i] = true;
      node::heap::Pause pause;
      fault_event(msg::FaultEventKind::detected, "", bridges[i].device().name(), "telemetry_lost",
                  fmt::format("node {}: its last {} sets came a SYNC late each: a set was lost, the later ones answer "
                              "the SYNC after; counted from SYNC {} on, the skipped one(s) published stale",
                              bridges[i].device().node_id, kShiftedSetsInARow, moved_to));
      spdlog::warn("device {} (node {}): a telemetry set was lost (the count lagged the SYNCs): counted from SYNC {} on",
                   bridges[i].device().name(), bridges[i].device().node_id, moved_to);
    }
    for (std::size_t i = 0; i < bridges.size(); ++i) {
      const int64_t behind = late_pending[i].behind_ns.load();
      const int64_t hop = late_pending[i].hop_ns.exchange(0);
      if (hop == 0) continue;
      ++detections_late;
      node::heap::Pause pause;
      fault_event(msg::FaultEventKind::detected, "", bridges[i].device().name(), "telemetry_late",
                  fmt::format("node {}: {} telemetry sets in a row more than {} ms behind the other devices' "
                              "(last {:.1f} ms after its SYNC, {:.1f} ms behind)",
                              bridges[i].device().node_id, kLateSetsInARow, kLateHopNs / 1'000'000,
                              static_cast<double>(hop) * 1e-6, static_cast<double>(behind) * 1e-6));
      spdlog::warn("device {}: telemetry late ({:.1f} ms after its SYNC, {:.1f} ms behind the other devices')",
                   bridges[i].device().name(), static_cast<double>(hop) * 1e-6, static_cast<double>(behind) * 1e-6);
    }
    for (std::size_t i = 0; i < devices.size(); ++i) {
      const uint64_t got = rejected_by[i] - rejected_mark[i];
      if (got >= kRejectedPerWindow && !rejected_alarm[i]) {
        rejected_alarm[i] = true;
        ++detections_rejected;
        node::heap::Pause pause;
        fault_event(msg::FaultEventKind::detected, "", devices[i].name(), "frames_rejected",
                    fmt::format("node {}: {} malformed frames within {} s", devices[i].node_id, got,
                                kDetectWindowNs / 1'000'000'000));
        spdlog::warn("device {} (node {}): {} malformed frames within a second", devices[i].name(), devices[i].node_id, got);
      }
    }
    const uint64_t foreign = foreign_rx - foreign_mark;
    if (foreign >= kForeignPerWindow && !babbling_alarm) {
      babbling_alarm = true;
      ++detections_babbling;
      node::heap::Pause pause;
      fault_event(msg::FaultEventKind::detected, "", "bus", "babbling",
                  fmt::format("{} frames within {} s on ids 0x001..0x07F, which no node sends", foreign,
                              kDetectWindowNs / 1'000'000'000));
      spdlog::warn("CAN bus: {} frames on ids no node sends: a babbling node", foreign);
    }
    if (now >= window_end) {  // a new window; an alarm re-arms after a quiet one
      for (std::size_t i = 0; i < devices.size(); ++i) {
        if (rejected_by[i] == rejected_mark[i]) rejected_alarm[i] = false;
        rejected_mark[i] = rejected_by[i];
      }
      if (foreign_rx == foreign_mark) babbling_alarm = false;
      foreign_mark = foreign_rx;
      window_end = now + kDetectWindowNs;
    }
  };
  int64_t next_service = 0;
  while (!node::stop_requested() && !can_closed) {
    (void)ws.wait(std::chrono::milliseconds(10));
    take_fault_commands();
    for (;;) {
      bool progressed = false;
      if (!have_wc && commands.take(wc)) {
        wheel_cmd_hop.add(commands.last_hop_ns());
        ++samples_in;
        have_wc = progressed = true;
      }
      if (!have_tc && thruster_commands.take(tc)) {
        jet_cmd_hop.add(thruster_commands.last_hop_ns());
        ++samples_in;
        have_tc = progressed = true;
      }
      if (!have_gc && gimbal_commands.take(gc)) {
        gimbal_cmd_hop.add(gimbal_commands.last_hop_ns());
        ++samples_in;
        have_gc = progressed = true;
      }
      if (!have_wheels) have_wc = false;
      if (!have_valves) have_tc = false;
      if (!have_gimbals) have_gc = false;
      flush();
      if (!progressed) break;
    }
    detect();
    const int64_t now = node::monotonic_ns();
    if (now >= next_service) {
      link.service(now);
      handle_events(false);
      restart_rebooted();
      publish_health();
      next_service = now + 5'000'000;
      std::lock_guard lock(tel_mutex);
      timing.poll(last_t_ns);
    }
  }
  node::heap::unwatch_this_thread();
  if (babbler) {
    babbled += babbler->sent;
    babbler.reset();
  }
  stop_rx();
  timing.publish(last_t_ns);
  timing.write(ctx.metrics);
  if (can_closed) spdlog::error("CAN channel {} closed", can->name());

  uint64_t saturated = 0, incomplete = 0;
  for (const auto& b : bridges) {
    saturated += b.saturated();
    incomplete += b.incomplete_sets();
  }
  ctx.metrics.counter("telemetry_sets_incomplete", static_cast<double>(incomplete));
  ctx.metrics.counter("telemetry_sets_unattributed", static_cast<double>(unattributed));
  frames_tx += link.frames_sent();
  ctx.metrics.metric("can_frames", static_cast<double>(frames_tx + frames_rx));
  ctx.metrics.metric("dds_samples", static_cast<double>(samples_in + samples_out));
  ctx.metrics.metric("device_boot_ms", boot_ms);
  ctx.metrics.counter("can_frames_tx", static_cast<double>(frames_tx));
  ctx.metrics.counter("can_frames_rx", static_cast<double>(frames_rx));
  ctx.metrics.counter("can_tx_errors", static_cast<double>(tx_errors + link.send_failures()));
  ctx.metrics.counter("can_rejected", static_cast<double>(rejected));
  ctx.metrics.counter("syncs_sent", static_cast<double>(sync_tx));
  ctx.metrics.counter("heartbeat_timeouts", static_cast<double>(hb_timeouts));
  ctx.metrics.counter("heartbeat_stalls", static_cast<double>(master.heartbeat_stalls()));
  ctx.metrics.counter("emcy_received", static_cast<double>(emcy_rx));
  if (pair) {
    ctx.metrics.counter("redundant_heartbeats_rx", static_cast<double>(redundant_rx));
    ctx.metrics.metric("can_bus_switches", static_cast<double>(bus_switches));
    ctx.metrics.counter("bus_timeouts_absorbed", static_cast<double>(bus_timeouts_absorbed));
    ctx.metrics.counter("syncs_repeated_after_switch", static_cast<double>(syncs_repeated));
    ctx.metrics.counter("active_bus_at_end", static_cast<double>(pair->selected()));
    uint64_t reachable = 0;
    for (const auto& st : state) reachable += st.health.redundant_bus_ok ? 1 : 0;
    ctx.metrics.counter("devices_on_redundant_bus", static_cast<double>(reachable));
  }
  ctx.metrics.counter("command_saturations", static_cast<double>(saturated));
  ctx.metrics.counter("dds_commands_in", static_cast<double>(samples_in));
  ctx.metrics.counter("dds_telemetry_out", static_cast<double>(samples_out));
  ctx.metrics.counter("dropped_commands", static_cast<double>(dropped_commands));
  ctx.metrics.metric("stale_commands_dropped", static_cast<double>(stale_commands));
  ctx.metrics.counter("faults_injected", static_cast<double>(faults_injected));
  ctx.metrics.metric("latches_shut", static_cast<double>(latches_shut));
  ctx.metrics.counter("fault_writes_failed", static_cast<double>(fault_writes_failed));
  ctx.metrics.counter("fault_events", static_cast<double>(fault_events_sent));
  ctx.metrics.counter("fault_commands_rejected", static_cast<double>(fault_commands_rejected));
  ctx.metrics.counter("device_restarts", static_cast<double>(restarts));
  const auto fs = can->fault_stats();
  ctx.metrics.counter("can_fault_frames_dropped", static_cast<double>(fs.dropped));
  ctx.metrics.counter("can_fault_frames_delayed", static_cast<double>(fs.delayed));
  ctx.metrics.counter("can_fault_frames_corrupted", static_cast<double>(fs.corrupted));
  ctx.metrics.counter("can_fault_delay_overflows", static_cast<double>(fs.overflowed));
  ctx.metrics.counter("can_babbling_frames_sent", static_cast<double>(babbled));
  ctx.metrics.counter("can_foreign_frames_rx", static_cast<double>(foreign_rx));
  ctx.metrics.counter("telemetry_sets_given_up", static_cast<double>(sets_given_up));
  {
    std::lock_guard lock(tel_mutex);
    ctx.metrics.counter("telemetry_sets_skipped", static_cast<double>(sets_skipped));
  }
  ctx.metrics.counter("detections_telemetry_late", static_cast<double>(detections_late));
  ctx.metrics.counter("detections_frames_rejected", static_cast<double>(detections_rejected));
  ctx.metrics.counter("detections_babbling", static_cast<double>(detections_babbling));
  return can_closed ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::can_gateway, run);
}
