// hil-adcs: the flight software. Gathers the measurements of each control tick (gyro and star
// tracker of tick k, the wheel speeds the wheels last reported over CAN, gimbal encoders), runs
// the scenario's control law once per tick and commands every actuator of the spacecraft for
// that tick. In lockstep it waits (bounded) until everything the law needs for tick k is in.
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>

#include "nodes/adcs/gimbal_fdir.hpp"
#include "nodes/adcs/jet_fdir.hpp"
#include "nodes/adcs/law_factory.hpp"
#include "nodes/adcs/sensor_monitor.hpp"
#include "nodes/adcs/wheel_fdir.hpp"
#include "nodes/common/heap_watch.hpp"
#include "nodes/common/loop_timing.hpp"
#include "nodes/common/node_runtime.hpp"
#include "nodes/common/stream_watch.hpp"
#include "nodes/common/timing_report.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& sc = ctx.scenario.spacecraft;
  const bool lockstep = ctx.scenario.time.mode == config::TimeMode::lockstep;
  auto law = adcs::make_law(ctx.scenario, *ctx.entry);
  const adcs::LawNeeds needs = law->needs();
  const std::size_t n_wheels = sc.wheels.size();
  const std::size_t n_jets = std::min(sc.thrusters.size(), msg::kMaxThrusters);
  const std::size_t n_joints = std::min(sc.joint_count(), msg::kMaxJoints);
  // Wheels that report over CAN (a wheel without a device never reports a speed).
  std::vector<std::size_t> reporting;
  for (const auto* d : ctx.scenario.nodes_of(config::NodeType::rw_driver)) {
    reporting.push_back(static_cast<std::size_t>(d->rw_driver.wheel_index));
  }

  // The sensor streams and the wheel telemetry are watched (stream_watch.hpp): DDS deadline
  // (sensors, real time) and liveliness tell a silent or cut-off node.
  dds::Reader<msg::GyroSample> gyro(
      *ctx.participant, node::watched_qos(dds::TopicTraits<msg::GyroSample>::default_qos(), ctx.scenario, true));
  dds::Reader<msg::AttitudeSample> attitude(
      *ctx.participant, node::watched_qos(dds::TopicTraits<msg::AttitudeSample>::default_qos(), ctx.scenario, true));
  dds::Reader<msg::EncoderSample> encoders(*ctx.participant);
  dds::Reader<msg::GimbalTelemetry> gimbal_tm(*ctx.participant);  // the drives' own encoders (FDIR)
  dds::Reader<msg::WheelTelemetry> wheel_tm(
      *ctx.participant, node::watched_qos(dds::TopicTraits<msg::WheelTelemetry>::default_qos(), ctx.scenario, false));
  // Sim time as the clock master gives it, for stamping what the watch sees between ticks.
  dds::Reader<msg::SimClock> sim_clock(*ctx.participant);
  msg::SimClock clock_now{};
  // FDIR, detection: a wheel whose device the gateway reports unhealthy (heartbeat lost, not
  // operational) is not waited for, and its loss and return are FaultEvents.
  dds::Reader<msg::DeviceHealth> device_health(*ctx.participant);
  dds::Writer<msg::FaultEvent> fault_events(*ctx.participant);
  std::array<bool, msg::kMaxWheels> wheel_up{};
  wheel_up.fill(true);
  std::vector<std::pair<std::string, std::size_t>> wheel_devices;  // device name -> wheel index
  for (const auto* g : ctx.scenario.nodes_of(config::NodeType::can_gateway)) {
    for (const auto& d : g->gateway.devices) {
      if (d.kind == config::DeviceKind::reaction_wheel) wheel_devices.emplace_back(d.name(), static_cast<std::size_t>(d.wheel_index));
    }
  }
  uint64_t wheel_losses = 0;
  // FDIR, isolation: residuals and hardware EMCYs latch a wheel out; the law reconfigures on
  // the wheels left (law fdir). Every law is told, only fdir acts on it.
  adcs::WheelFdirParams fdir_params;
  fdir_params.wheels = n_wheels;
  for (std::size_t w = 0; w < n_wheels && w < msg::kMaxWheels; ++w) fdir_params.rotor_inertia_kg_m2[w] = sc.wheels[w].inertia_kg_m2;
  fdir_params.period_s = static_cast<double>(ctx.scenario.time.control_period_ns) * 1e-9;
  fdir_params.residual_threshold_Nm = ctx.entry->adcs.fdir_residual_threshold_Nm;
  fdir_params.residual_persistence = ctx.entry->adcs.fdir_residual_persistence;
  adcs::WheelFdir fdir(fdir_params);
  // Jet FDIR (jet_fdir.hpp): the on-time residual of every jet from its valve bank's telemetry.
  // A jet that delivers uncommanded impulse has its bank's latch valve shut (ThrusterCommand
  // isolate_mask, carried out by the gateway), which takes every jet of the bank away.
  adcs::JetFdirParams jet_fdir_params;
  jet_fdir_params.jets = n_jets;
  dds::Reader<msg::ThrusterTelemetry> jet_tm(*ctx.participant);
  std::array<std::array<double, msg::kMaxThrusters>, 8> jet_commanded{};  // on-times by tick % 8
  std::array<int64_t, 8> jet_commanded_tick{};
  jet_commanded_tick.fill(-1);
  uint8_t isolate_mask = 0;  // latches the flight software asked shut (sent with every command)
  uint64_t jets_isolated = 0;
  struct JetBank {
    std::string device;
    uint8_t mask = 0;  // its thrusters
  };
  std::vector<JetBank> jet_banks;
  for (const auto* g : ctx.scenario.nodes_of(config::NodeType::can_gateway)) {
    for (const auto& d : g->gateway.devices) {
      if (d.kind != config::DeviceKind::thruster_valve) continue;
      JetBank b{d.name(), 0};
      for (int t : d.thruster_indices) {
        if (t >= 0 && t < static_cast<int>(msg::kMaxThrusters)) b.mask = static_cast<uint8_t>(b.mask | (1u << t));
      }
      jet_banks.push_back(std::move(b));
    }
  }
  // A jet is isolable when a jet of another bank gives the same torque (jet_fdir.hpp).
  auto bank_of = [&](std::size_t j) -> const JetBank* {
    for (const auto& b : jet_banks) {
      if ((b.mask >> j) & 1u) return &b;
    }
    return nullptr;
  };
  for (std::size_t j = 0; j < n_jets; ++j) {
    bool twin = false;
    for (std::size_t o = 0; o < n_jets; ++o) {
      if (o == j || bank_of(o) == bank_of(j)) continue;
      twin = twin || sc.same_torque(j, o);
    }
    jet_fdir_params.isolable[j] = twin;
  }
  adcs::JetFdir jet_fdir(jet_fdir_params);
  uint64_t wheels_isolated = 0, fdir_mode_changes = 0;
  std::array<std::array<double, msg::kMaxWheels>, 4> commanded{};  // wheel torques by tick % 4
  std::array<int64_t, 4> commanded_tick{-1, -1, -1, -1};
  std::array<Eigen::Vector3d, 4> omega_seen{};  // body rate by tick % 4, for the residuals
  std::array<int64_t, 4> omega_seen_tick{-1, -1, -1, -1};
  auto wheel_device = [&](std::size_t w) -> std::string {
    for (const auto& [name, i] : wheel_devices) {
      if (i == w) return name;
    }
    return sc.wheels[w].name;
  };
  // An FDIR event of this node (detection or reaction), outside the loop's steady state.
  auto fdir_event = [&](msg::FaultEventKind what, int64_t t_ns, uint64_t tick, const std::string& target,
                        const char* kind, const std::string& message) {
    node::heap::Pause pause;
    if (!fault_events.write(msg::make_fault_event(what, t_ns, tick, ctx.opts.name, "", target, kind, message))) {
      ctx.health->count_error();
    }
    spdlog::warn("t = {:.1f} s: {}: {}", static_cast<double>(t_ns) * 1e-9, kind, message);
  };
  auto wheels_left = [&] {
    std::string list;
    for (std::size_t w = 0; w < n_wheels; ++w) {
      if (fdir.available(w)) list += (list.empty() ? "" : ", ") + sc.wheels[w].name;
    }
    return list.empty() ? std::string("none") : list;
  };
  const bool reconfigures = ctx.entry->adcs.law == "fdir";  // the law that acts on the isolation
  // Gimbal devices: a hardware EMCY isolates the device's joints (latched), silence takes them
  // away while it lasts. The seed-000 law then stops that antenna's tracking.
  struct GimbalUnit {
    std::string device;
    std::vector<std::size_t> joints;
    std::string joint_names;
    std::vector<std::string> names;  // of `joints`, in order
    bool isolated = false;
    bool up = true;
    uint32_t emcy_seen = 0;
  };
  std::vector<GimbalUnit> gimbals;
  for (const auto* g : ctx.scenario.nodes_of(config::NodeType::can_gateway)) {
    for (const auto& d : g->gateway.devices) {
      if (d.kind != config::DeviceKind::gimbal_motor) continue;
      GimbalUnit u;
      u.device = d.name();
      for (int j : d.joint_indices) u.joints.push_back(static_cast<std::size_t>(j));
      for (const auto& n : d.joints) u.joint_names += (u.joint_names.empty() ? "" : ", ") + n;
      u.names = d.joints;
      gimbals.push_back(std::move(u));
    }
  }
  std::array<bool, msg::kMaxJoints> joint_ok{};
  joint_ok.fill(true);
  uint64_t gimbals_isolated = 0;
  // The gimbal angle residual (commanded - measured, from the law's tracking), per joint.
  adcs::GimbalFdirParams gimbal_fdir_params;
  gimbal_fdir_params.joints = n_joints;
  gimbal_fdir_params.settle_ticks =
      static_cast<int>(std::lround(2.0e9 / static_cast<double>(ctx.scenario.time.control_period_ns)));
  adcs::GimbalFdir gimbal_fdir(gimbal_fdir_params);
  std::array<double, msg::kMaxJoints> joint_cmd{};
  constexpr std::size_t kGimbalSlots = 8;
  std::array<std::array<double, msg::kMaxJoints>, kGimbalSlots> joint_cmd_ring{}, joint_ind_ring{};
  std::array<int64_t, kGimbalSlots> joint_cmd_tick{};
  joint_cmd_tick.fill(-1);
  double joint_residual_max = 0.0;  // [rad] the largest |r_dev| that was no symptom (the margin)
  uint64_t gimbal_encoder_faults = 0, gimbal_residual_isolations = 0;
  auto wrap_pi = [](double a) { return std::remainder(a, 2.0 * M_PI); };
  // A drive's report of tick k against the command of k (gimbal_fdir.hpp).
  auto on_gimbal_report = [&](const msg::GimbalTelemetry& g) {
    if ((g.status & msg::kTelemetryStale) != 0 || g.joint >= n_joints) return;
    const std::size_t slot = static_cast<std::size_t>(g.tick % kGimbalSlots);
    if (joint_cmd_tick[slot] != static_cast<int64_t>(g.tick)) return;
    for (auto& u : gimbals) {
      for (std::size_t ji = 0; ji < u.joints.size(); ++ji) {
        if (u.joints[ji] != g.joint || u.isolated || !u.up) continue;
        const double r_dev = wrap_pi(joint_cmd_ring[slot][g.joint] - g.angle_rad);
        const double r_ind = joint_ind_ring[slot][g.joint];
        const adcs::GimbalVerdict v = gimbal_fdir.report(g.joint, static_cast<int64_t>(g.tick), r_dev, r_ind);
        if (std::abs(r_dev) <= gimbal_fdir_params.threshold_rad) joint_residual_max = std::max(joint_residual_max, std::abs(r_dev));
        if (v == adcs::GimbalVerdict::none) return;
        node::heap::Pause pause;  // an exceptional event, not the loop's steady state
        const double deg = 180.0 / M_PI;
        if (v == adcs::GimbalVerdict::not_following) {
          fdir_event(msg::FaultEventKind::detected, g.t_ns, g.tick, u.device, "gimbal_angle_residual",
                     fmt::format("joint {}: commanded - measured {:.3f} deg (antenna encoder {:.3f}) for {} ticks",
                                 u.names[ji], r_dev * deg, r_ind * deg, gimbal_fdir_params.persistence));
          u.isolated = true;
          for (std::size_t jj : u.joints) {
            if (jj < msg::kMaxJoints) joint_ok[jj] = false;
          }
          ++gimbals_isolated;
          ++gimbal_residual_isolations;
          fdir_event(msg::FaultEventKind::reaction, g.t_ns, g.tick, u.device, "gimbal_isolated",
                     fmt::format("gimbal {} isolated on its angle residual: joints {} held, antenna stops tracking",
                                 u.device, u.joint_names));
        } else {
          ++gimbal_encoder_faults;
          fdir_event(msg::FaultEventKind::detected, g.t_ns, g.tick, u.device, "gimbal_encoder_disagrees",
                     fmt::format("joint {}: drive encoder {:.3f} deg off its command, antenna encoder {:.3f}",
                                 u.names[ji], r_dev * deg, r_ind * deg));
          fdir_event(msg::FaultEventKind::reaction, g.t_ns, g.tick, u.device, "drive_encoder_distrusted",
                     fmt::format("joint {}: the antenna follows; tracking goes on on the antenna encoder",
                                 u.names[ji]));
        }
        return;
      }
    }
  };
  auto on_verdict = [&](adcs::WheelVerdict v, std::size_t w, int64_t t_ns, uint64_t tick) {
    if (v == adcs::WheelVerdict::none) return;
    node::heap::Pause pause;
    ++wheels_isolated;
    const std::string dev = wheel_device(w);
    if (v != adcs::WheelVerdict::isolated_emcy) {  // an EMCY is already the gateway's detection
      fdir_event(msg::FaultEventKind::detected, t_ns, tick, dev,
                 v == adcs::WheelVerdict::isolated_bearing ? "wheel_bearing_residual" : "wheel_drive_residual",
                 fmt::format("wheel {}: residual {:.3g} N m for {} reports", sc.wheels[w].name,
                             fdir.last_residual_Nm(w), fdir_params.residual_persistence));
    }
    fdir_event(msg::FaultEventKind::reaction, t_ns, tick, dev, "wheel_isolated",
               "wheel " + sc.wheels[w].name + " isolated; wheels left: " + wheels_left() +
                   (reconfigures ? "" : " (law " + ctx.entry->adcs.law + " does not reconfigure)"));
  };
  auto on_jet_verdict = [&](adcs::JetVerdict v, std::size_t j, int64_t t_ns, uint64_t tick) {
    if (v == adcs::JetVerdict::none) return;
    node::heap::Pause pause;
    const JetBank* bank = bank_of(j);
    const std::string dev = bank ? bank->device : sc.thrusters[j].name;
    const bool more = v == adcs::JetVerdict::more;
    const bool kept = jet_fdir.available(j);
    fdir_event(msg::FaultEventKind::detected, t_ns, tick, dev, "jet_on_time_residual",
               fmt::format("jet {}: {} {:.3f} s over {} periods{}", sc.thrusters[j].name,
                           more ? "delivered more than commanded by" : "delivered less than commanded by",
                           std::abs(jet_fdir.last_residual_s(j)), jet_fdir_params.persistence,
                           kept ? "; kept: no other bank has its torque" : ""));
    if (kept) return;
    std::string lost = sc.thrusters[j].name;
    ++jets_isolated;
    if (more && bank) {
      isolate_mask = static_cast<uint8_t>(isolate_mask | bank->mask);
      for (std::size_t o = 0; o < n_jets; ++o) {
        if (o != j && ((bank->mask >> o) & 1u) && jet_fdir.available(o)) {
          jet_fdir.isolate(o);
          ++jets_isolated;
          lost += ", " + sc.thrusters[o].name;
        }
      }
    }
    std::string left;
    for (std::size_t o = 0; o < n_jets; ++o) {
      if (jet_fdir.available(o)) left += (left.empty() ? "" : ", ") + sc.thrusters[o].name;
    }
    fdir_event(msg::FaultEventKind::reaction, t_ns, tick, dev, more && bank ? "latch_closed" : "jet_isolated",
               (more && bank ? "latch valve of " + dev + " shut; jets lost: " : "jet isolated: ") + lost +
                   "; jets left: " + (left.empty() ? std::string("none") : left));
  };
  // Send times of the last wheel commands by tick, for the end-to-end latency.
  constexpr std::size_t kE2eSlots = 64;
  std::array<int64_t, kE2eSlots> sent_tick{};
  std::array<int64_t, kE2eSlots> sent_ns{};
  sent_tick.fill(-1);
  node::LatencyHistogram e2e, gyro_hop, wheel_tm_hop, law_exec;
  node::TimingReport timing(*ctx.participant, ctx.opts.name);
  dds::Writer<msg::WheelCommand> wheel_cmd(*ctx.participant);
  dds::Writer<msg::ThrusterCommand> jet_cmd(*ctx.participant);
  dds::Writer<msg::GimbalCommand> gimbal_cmd(*ctx.participant);
  dds::WaitSet ws(*ctx.participant);
  ws.attach(gyro);
  ws.attach(attitude);
  ws.attach(encoders);
  ws.attach(wheel_tm);
  timing.add("dds_hop_GyroSample", msg::TimingKind::dds_hop, gyro_hop);
  if (!reporting.empty()) {
    timing.add("dds_hop_WheelTelemetry", msg::TimingKind::dds_hop, wheel_tm_hop);
    timing.add("e2e_command_to_telemetry", msg::TimingKind::end_to_end, e2e);
  }
  timing.add("law_exec", msg::TimingKind::loop_exec, law_exec);
  int64_t last_t_ns = 0;
  ctx.health->publish(msg::NodeState::active, 0, "law " + ctx.entry->adcs.law);
  spdlog::info("flight software active: law {}, {} wheels, {} thrusters, {} joints",
               ctx.entry->adcs.law, n_wheels, n_jets, n_joints);

  msg::AttitudeSample att{};
  bool have_att = false;
  msg::EncoderSample enc{};
  bool have_enc = false;
  std::array<double, msg::kMaxWheels> speed{}, applied{};
  std::array<int64_t, msg::kMaxWheels> speed_tick{};
  // Body rate by tick, for turning a reported relative wheel speed into rotor momentum.
  std::array<Eigen::Vector3d, 4> omega_hist{};
  std::array<int64_t, 4> omega_hist_tick{-1, -1, -1, -1};
  const double period_s = static_cast<double>(ctx.scenario.time.control_period_ns) * 1e-9;
  speed_tick.fill(-1);
  std::optional<msg::GyroSample> pending;
  uint64_t commands = 0, invalid = 0, waits_timed_out = 0, history_skipped = 0;
  uint64_t served_tick = 0;  // the newest tick served
  bool rate_lost = false;    // the gyro stream missed its deadline: actuators at rest
  uint64_t actuators_rested = 0;
  int64_t wait_since = 0;
  std::string last_mode;
  last_mode.reserve(64);  // mode names are short: no heap when the mode changes

  // Sensor FDIR, detection only (sensor_monitor.hpp): sees every gyro and attitude sample;
  // thresholds from the gyro noise the scenario declares for its sensors node.
  const auto sensor_nodes = ctx.scenario.nodes_of(config::NodeType::sensors);
  auto monitor_cfg = adcs::SensorMonitorConfig::defaults(
      sensor_nodes.empty() ? 0.0 : sensor_nodes.front()->sensors.gyro_noise_rad_s, period_s);
  if (lockstep) monitor_cfg.confirm_periods = 0.0;  // no backlog in lockstep: ticks alone decide "lost"
  adcs::SensorMonitor sensor_monitor(monitor_cfg);
  // A restarted flight software first serves the samples kept for late joiners, in a burst,
  // and each stream's history comes on its own time (the gyro's may be served while the star
  // tracker's is still on its way): no evidence of a lost sensor. The monitor judges the
  // samples from a few ticks past the plant's tick at the restart.
  constexpr uint64_t kRestartSettleTicks = 5;
  bool monitor_from_known = std::getenv("HIL_RESTART") == nullptr;
  uint64_t monitor_from_tick = 0;
  auto publish_sensor_detections = [&] {
    adcs::SensorDetection d;
    while (sensor_monitor.pop(d)) {
      node::heap::Pause pause;  // an exceptional event, not the loop's steady state
      msg::FaultEvent e{};
      e.t_ns = d.t_ns;
      e.tick = d.tick;
      e.what = msg::FaultEventKind::detected;
      msg::set_text(e.node, ctx.opts.name);
      msg::set_text(e.target, d.target);
      msg::set_text(e.kind, d.kind);
      msg::set_text(e.message, d.message.data());
      if (!fault_events.write(e)) ctx.health->count_error();
      spdlog::warn("t = {:.1f} s: {}: {}", static_cast<double>(d.t_ns) * 1e-9, d.kind, d.message.data());
    }
  };

  bool settling = lockstep && std::getenv("HIL_RESTART") != nullptr;
  int64_t last_gyro_ns = 0;
  auto take_clock = [&] {
    msg::SimClock c{};
    while (sim_clock.take(c)) {
      clock_now = c;
      if (!monitor_from_known) {  // restarted: judge the sensor streams from the first live ticks on
        monitor_from_tick = c.tick + kRestartSettleTicks;
        monitor_from_known = true;
      }
    }
  };
  auto drain = [&] {
    msg::AttitudeSample a{};
    while (attitude.take(a)) {
      att = a;
      have_att = true;
      // Not before the first tick is served, nor samples older than it: a restarted flight
      // software first drains the samples kept for late joiners, out of order.
      if (commands > 0 && a.tick >= served_tick && monitor_from_known && a.tick >= monitor_from_tick) {
        sensor_monitor.on_attitude(a, node::monotonic_ns());
        publish_sensor_detections();
      }
    }
    msg::EncoderSample e{};
    while (encoders.take(e)) {
      enc = e;
      have_enc = true;
    }
    msg::WheelTelemetry w{};
    while (wheel_tm.take(w)) {
      wheel_tm_hop.add(wheel_tm.last_hop_ns());
      // End to end: this command's tick sent -> gateway -> CAN -> device applies it at SYNC ->
      // TPDO -> gateway -> telemetry of that tick back here (first wheel to report it).
      const std::size_t slot = static_cast<std::size_t>(w.tick % kE2eSlots);
      if (sent_tick[slot] == static_cast<int64_t>(w.tick)) {
        e2e.add(node::monotonic_ns() - sent_ns[slot]);
        sent_tick[slot] = -1;
      }
      if (w.wheel < n_wheels) {
        // The residuals need the body rate and the command of the report's tick.
        const auto slot4 = static_cast<std::size_t>(w.tick % 4);
        // A stale republication (the device did not answer) carries no new measurement. In real
        // time the first second is not judged: while the processes warm up a wheel's effect can
        // miss the plant's tick, and the rotor then does not follow the torque the drive reports
        // (seen at 10x real time: a bearing residual at 0.5 s on a healthy wheel, 1 run in 6).
        constexpr int64_t kRealtimeWarmUpNs = 1'000'000'000;
        if ((lockstep || w.t_ns >= kRealtimeWarmUpNs) && (w.status & msg::kTelemetryStale) == 0 &&
            omega_seen_tick[slot4] == static_cast<int64_t>(w.tick) &&
            commanded_tick[slot4] == static_cast<int64_t>(w.tick)) {
          const auto& wheel = sc.wheels[w.wheel];
          const double h = wheel.inertia_kg_m2 * (w.speed_rad_s + wheel.axis_B.dot(omega_seen[slot4]));
          on_verdict(fdir.report(w.wheel, static_cast<int64_t>(w.tick), h, w.torque_Nm, commanded[slot4][w.wheel]),
                     w.wheel, w.t_ns, w.tick);
        }
      }
      if (w.wheel < msg::kMaxWheels) {
        speed[w.wheel] = w.speed_rad_s;
        applied[w.wheel] = w.torque_Nm;
        speed_tick[w.wheel] = static_cast<int64_t>(w.tick);
      }
    }
    msg::ThrusterTelemetry jt{};
    while (jet_tm.take(jt)) {
      const auto slot8 = static_cast<std::size_t>(jt.tick % 8);
      if (jt.thruster < n_jets && jet_commanded_tick[slot8] == static_cast<int64_t>(jt.tick)) {
        on_jet_verdict(jet_fdir.report(jt.thruster, static_cast<int64_t>(jt.tick), jt.on_time_s,
                                       jet_commanded[slot8][jt.thruster]),
                       jt.thruster, jt.t_ns, jt.tick);
      }
    }
    msg::GimbalTelemetry gt{};
    while (gimbal_tm.take(gt)) on_gimbal_report(gt);
    msg::DeviceHealth h{};
    while (device_health.take(h)) {
      if (commands == 0 && !pending) continue;  // the gateway's boot-time states: not a loss
      for (auto& u : gimbals) {
        if (u.device != h.device.data()) continue;
        u.up = h.heartbeat_ok && h.nmt_state == msg::DeviceNmtState::operational;
        const bool new_emcy = h.emcy_count > u.emcy_seen;
        u.emcy_seen = h.emcy_count;
        const bool isolate = new_emcy && !u.isolated && adcs::WheelFdir::isolating_emcy(h.last_emcy_code);
        if (isolate) u.isolated = true;
        for (std::size_t j : u.joints) {
          if (j < msg::kMaxJoints) joint_ok[j] = u.up && !u.isolated;
        }
        if (isolate) {
          node::heap::Pause pause;
          ++gimbals_isolated;
          fdir_event(msg::FaultEventKind::reaction, pending ? pending->t_ns : h.t_ns, pending ? pending->tick : 0, u.device,
                     "gimbal_isolated",
                     fmt::format("gimbal {} isolated after EMCY 0x{:04x}: joints {} held, antenna stops tracking",
                                 u.device, h.last_emcy_code, u.joint_names));
        }
      }
      for (const auto& [name, wi] : wheel_devices) {
        if (name != h.device.data()) continue;
        const bool up = h.heartbeat_ok && h.nmt_state == msg::DeviceNmtState::operational;
        on_verdict(fdir.health(wi, up, h.emcy_count, h.last_emcy_code), wi, pending ? pending->t_ns : h.t_ns,
                   pending ? pending->tick : 0);
        if (up == wheel_up[wi]) continue;
        wheel_up[wi] = up;
        node::heap::Pause pause;  // an exceptional event, not the loop's steady state
        if (!up) ++wheel_losses;
        fdir_event(msg::FaultEventKind::detected, pending ? pending->t_ns : h.t_ns, pending ? pending->tick : 0, name,
                   up ? "wheel_back" : "wheel_lost",
                   "wheel " + sc.wheels[wi].name +
                       (up ? " available again"
                           : " unavailable: its device is " + std::string(h.heartbeat_ok ? "not operational" : "silent")));
      }
    }
    msg::GyroSample g{};
    while (gyro.take(g)) {
      gyro_hop.add(gyro.last_hop_ns());
      if (settling) {
        // Restarted in lockstep: the sensors' writer hands this reader the history its dead
        // predecessor left unacknowledged (up to the stream depth), piece by piece; only the
        // newest sample is the plant's tick. Served once the stream has been quiet a while.
        if (pending) ++history_skipped;
        pending = g;
        wait_since = last_gyro_ns = node::monotonic_ns();
        continue;
      }
      if (pending && lockstep) {
        spdlog::error("gyro sample of tick {} arrived before tick {} was served", g.tick, pending->tick);
        ctx.health->count_error();
      }
      pending = g;
      wait_since = node::monotonic_ns();
      if (commands > 0 && g.tick >= served_tick && monitor_from_known && g.tick >= monitor_from_tick) {
        sensor_monitor.on_gyro(g, wait_since);
        publish_sensor_detections();
      }
    }
  };
  // Everything tick k needs: attitude and encoders of tick k, wheel speeds of tick k-1 (the
  // wheels answer SYNC k-1 with the speed they had then).
  auto ready = [&](uint64_t k) {
    if (needs.attitude && !(have_att && att.tick == k)) return false;
    if (needs.joints && !(have_enc && enc.tick == k)) return false;
    if (needs.wheel_speeds && k > 0) {
      for (std::size_t w : reporting) {
        if (wheel_up[w] && speed_tick[w] < static_cast<int64_t>(k) - 1) return false;
      }
    }
    return true;
  };

  // FDIR, detection: DDS deadline and liveliness of the inputs, targeted at the node that writes
  // them (a cut-off or hung sensors node, a silent gateway).
  node::StreamWatch stream_watch;
  const uint64_t sc_ticks = ctx.scenario.ticks;
  {
    const auto sensors_nodes = ctx.scenario.nodes_of(config::NodeType::sensors);
    const std::string sensors_name = sensors_nodes.empty() ? std::string("sensors") : sensors_nodes.front()->name;
    stream_watch.add(gyro, "GyroSample", sensors_name);
    stream_watch.add(attitude, "AttitudeSample", sensors_name);
    const auto gateways = ctx.scenario.nodes_of(config::NodeType::can_gateway);
    if (!gateways.empty() && !reporting.empty()) stream_watch.add(wheel_tm, "WheelTelemetry", gateways.front()->name);
  }
  const auto deadline_ms = node::watched_deadline(ctx.scenario).count() / 1'000'000;
  uint64_t dds_detections = 0, dds_deadlines_missed = 0, dds_liveliness_losses = 0;
  // One tick's commands out to the wheels, the valve banks and the gimbals, and what was
  // commanded kept for the residuals (wheel torque, jet on-time) and the end-to-end timing. An
  // isolated wheel gets no torque and an isolated jet stays closed, whatever the law asks (a
  // law that does not reconfigure still asks); the latches asked shut go with every command.
  auto write_commands = [&](uint64_t k, int64_t t_ns, const adcs::AdcsOutput& out) {
    if (n_wheels > 0) {
      msg::WheelCommand c{};
      c.t_ns = t_ns;
      c.tick = k;
      c.count = static_cast<uint8_t>(n_wheels);
      for (std::size_t i = 0; i < n_wheels; ++i) c.torque_Nm[i] = fdir.available(i) ? out.wheel_torque_Nm[i] : 0.0;
      for (std::size_t i = 0; i < n_wheels; ++i) commanded[k % 4][i] = c.torque_Nm[i];
      commanded_tick[k % 4] = static_cast<int64_t>(k);
      const std::size_t slot = static_cast<std::size_t>(k % kE2eSlots);
      sent_tick[slot] = static_cast<int64_t>(k);
      sent_ns[slot] = node::monotonic_ns();
      if (!wheel_cmd.write(c)) ctx.health->count_error();
    }
    if (n_jets > 0) {
      msg::ThrusterCommand c{};
      c.t_ns = t_ns;
      c.tick = k;
      c.count = static_cast<uint8_t>(n_jets);
      for (std::size_t i = 0; i < n_jets; ++i) c.on_time_s[i] = jet_fdir.available(i) ? out.jet_on_time_s[i] : 0.0;
      c.isolate_mask = isolate_mask;
      jet_commanded[k % 8] = c.on_time_s;
      jet_commanded_tick[k % 8] = static_cast<int64_t>(k);
      if (!jet_cmd.write(c)) ctx.health->count_error();
    }
    if (n_joints > 0) {
      msg::GimbalCommand c{};
      c.t_ns = t_ns;
      c.tick = k;
      c.count = static_cast<uint8_t>(n_joints);
      for (std::size_t i = 0; i < n_joints; ++i) c.torque_Nm[i] = out.joint_torque_Nm[i];
      if (!gimbal_cmd.write(c)) ctx.health->count_error();
    }
  };
  auto on_stream_change = [&](node::StreamWatch::Change c, const node::StreamWatch::Stream& st, double seconds) {
    node::heap::Pause pause;  // an exceptional event, not the loop's steady state
    using C = node::StreamWatch::Change;
    ++dds_detections;
    if (c == C::deadline_missed) ++dds_deadlines_missed;
    if (c == C::liveliness_lost) ++dds_liveliness_losses;
    std::string m;
    switch (c) {
      case C::deadline_missed:
        m = fmt::format("no {} from {} for {} ms (DDS deadline)", st.topic, st.publisher, deadline_ms);
        break;
      case C::stream_back:
        m = fmt::format("{} from {} again after {:.2f} s", st.topic, st.publisher, seconds);
        break;
      case C::liveliness_lost:
        m = fmt::format("{} writer of {} not alive (DDS liveliness, lease {} ms)", st.topic, st.publisher,
                        node::kWatchedLease.count());
        break;
      case C::liveliness_back:
        m = fmt::format("{} writer of {} alive again after {:.2f} s", st.topic, st.publisher, seconds);
        break;
    }
    fdir_event(msg::FaultEventKind::detected, std::max(clock_now.t_ns, last_t_ns), clock_now.tick, st.publisher,
               node::StreamWatch::kind(c), m);
    // Reaction: without the body rate the law's last output is a guess that grows old; every
    // actuator is commanded to rest (wheel torques and joint torques 0, jets closed) until the
    // gyro is back, and the law takes over again with its next sample.
    if (c == C::deadline_missed && st.topic == "GyroSample" && !rate_lost) {
      rate_lost = true;
      ++actuators_rested;
      const uint64_t k = std::max<uint64_t>(served_tick + 1, clock_now.tick);
      const int64_t t = std::max(clock_now.t_ns, last_t_ns);
      write_commands(k, t, adcs::AdcsOutput{});  // every torque 0, every jet closed
      fdir_event(msg::FaultEventKind::reaction, t, k, st.publisher, "actuators_rested",
                 "no body rate: wheel and joint torques 0, jets closed, until the gyro is back");
    } else if (c == C::stream_back && st.topic == "GyroSample" && rate_lost) {
      rate_lost = false;
      fdir_event(msg::FaultEventKind::reaction, std::max(clock_now.t_ns, last_t_ns), clock_now.tick, st.publisher,
                 "control_resumed", fmt::format("gyro back after {:.2f} s: the law commands again", seconds));
    }
  };

  while (!node::stop_requested()) {
    (void)ws.wait(std::chrono::milliseconds(lockstep ? 50 : 100));
    drain();
    take_clock();
    // The run's last tick served: the streams stop one by one as the stack goes down.
    if (served_tick + 1 >= sc_ticks) stream_watch.stop();
    stream_watch.poll(node::monotonic_ns(), on_stream_change);
    if (!pending) continue;
    if (settling) {
      // Lockstep waits for this node, so nothing new comes once the history is in.
      constexpr int64_t kHistoryQuietNs = 200'000'000;
      if (node::monotonic_ns() - last_gyro_ns < kHistoryQuietNs) continue;
      settling = false;
      spdlog::info("rejoining the run at tick {} ({} older samples of the sensors' history skipped)", pending->tick,
                   history_skipped);
    }
    const uint64_t k = pending->tick;
    served_tick = k;
    if (lockstep && !ready(k)) {
      if (node::monotonic_ns() - wait_since < 5'000'000'000) continue;
      ++waits_timed_out;
      spdlog::warn("tick {}: measurements incomplete after 5 s; running with what there is", k);
    }
    adcs::AdcsInput in;
    in.t_ns = pending->t_ns;
    in.tick = k;
    in.omega_BN_B = Eigen::Map<const Eigen::Vector3d>(pending->omega_BN_B.data());
    in.omega_valid = pending->valid;
    if (!pending->valid) ++invalid;
    in.q_BN = Eigen::Quaterniond(att.q_BN[0], att.q_BN[1], att.q_BN[2], att.q_BN[3]);
    in.q_valid = have_att && att.valid;
    in.wheel_speed_rad_s = speed;
    in.wheel_speed_valid = !reporting.empty();
    for (std::size_t w : reporting) in.wheel_speed_valid = in.wheel_speed_valid && speed_tick[w] >= 0;
    omega_hist[k % 4] = in.omega_BN_B;
    omega_hist_tick[k % 4] = static_cast<int64_t>(k);
    for (std::size_t w : reporting) {
      // Report of tick j: speed at j, torque applied over [j, j+1). Momentum now (tick k):
      // h(j) + torque * (k - j) T, exact for a rotor driven by a constant torque per tick.
      const int64_t j = speed_tick[w];
      if (j < 0) continue;
      const auto slot = static_cast<std::size_t>(j % 4);
      const Eigen::Vector3d omega_j = omega_hist_tick[slot] == j ? omega_hist[slot] : in.omega_BN_B;
      const auto& wheel = sc.wheels[w];
      in.wheel_h_Nms[w] = wheel.inertia_kg_m2 * (speed[w] + wheel.axis_B.dot(omega_j)) +
                          applied[w] * static_cast<double>(static_cast<int64_t>(k) - j) * period_s;
    }
    for (std::size_t w = 0; w < n_wheels && w < msg::kMaxWheels; ++w) in.wheel_available[w] = fdir.available(w);
    omega_seen[k % 4] = in.omega_BN_B;
    omega_seen_tick[k % 4] = static_cast<int64_t>(k);
    in.joint_available = joint_ok;
    for (std::size_t j = 0; j < n_jets; ++j) in.jet_available[j] = jet_fdir.available(j);
    in.joint_angle_rad = enc.angle_rad;
    in.joint_rate_rad_s = enc.rate_rad_s;
    in.joints_valid = have_enc && enc.valid;
    pending.reset();

    adcs::AdcsOutput out{};
    const int64_t law_t0 = node::monotonic_ns();
    law->step(in, out);
    if (!gimbals.empty() && law->joint_command(joint_cmd)) {
      // What the gimbal FDIR needs when the drive's report of tick k comes: the command of k
      // and the independent residual (the antenna encoder the law tracked on).
      const std::size_t slot = static_cast<std::size_t>(k % kGimbalSlots);
      joint_cmd_tick[slot] = static_cast<int64_t>(k);
      for (std::size_t j = 0; j < n_joints; ++j) {
        joint_cmd_ring[slot][j] = joint_cmd[j];
        joint_ind_ring[slot][j] = wrap_pi(joint_cmd[j] - in.joint_angle_rad[j]);
      }
    }
    law_exec.add(node::monotonic_ns() - law_t0);
    last_t_ns = in.t_ns;
    timing.poll(in.t_ns);
    if (const std::string_view m = law->mode(); m != last_mode) {
      spdlog::info("t = {:.1f} s: mode {}", static_cast<double>(in.t_ns) * 1e-9, m);
      if (!last_mode.empty() && wheels_isolated + gimbals_isolated > 0) {  // a mode change FDIR caused
        node::heap::Pause pause;
        ++fdir_mode_changes;
        fdir_event(msg::FaultEventKind::reaction, in.t_ns, k, ctx.opts.name, "mode",
                   n_wheels > 0 && wheels_isolated > 0 ? fmt::format("mode {} -> {} (wheels: {})", last_mode, m, wheels_left())
                                                       : fmt::format("mode {} -> {}", last_mode, m));
      }
      last_mode = m;
    }
    write_commands(k, in.t_ns, out);
    if (++commands == 2) node::heap::watch_this_thread();  // warmed up: no heap from here on
  }
  node::heap::unwatch_this_thread();
  timing.publish(last_t_ns);
  timing.write(ctx.metrics);
  ctx.metrics.counter("commands", static_cast<double>(commands));
  ctx.metrics.counter("wheel_losses_detected", static_cast<double>(wheel_losses));
  ctx.metrics.counter("dds_stream_detections", static_cast<double>(dds_detections));
  // Scenario metrics: input streams that missed their DDS deadline / lost their writer's liveliness.
  ctx.metrics.metric("dds_deadlines_missed", static_cast<double>(dds_deadlines_missed));
  ctx.metrics.metric("dds_liveliness_losses", static_cast<double>(dds_liveliness_losses));
  ctx.metrics.metric("actuators_rested", static_cast<double>(actuators_rested));
  // Scenario metrics of the FDIR: units isolated, and whether the law ended in safe mode.
  ctx.metrics.metric("wheels_isolated", static_cast<double>(wheels_isolated));
  ctx.metrics.metric("jets_isolated", static_cast<double>(jets_isolated));
  ctx.metrics.counter("jet_residual_symptoms", static_cast<double>(jet_fdir.symptoms()));
  ctx.metrics.metric("fdir_mode_changes", static_cast<double>(fdir_mode_changes));
  ctx.metrics.metric("gimbals_isolated", static_cast<double>(gimbals_isolated));
  if (!gimbals.empty()) {
    ctx.metrics.metric("joint_residual_max_deg", joint_residual_max * 180.0 / M_PI);
    ctx.metrics.counter("gimbal_residual_symptoms", static_cast<double>(gimbal_fdir.symptoms()));
    ctx.metrics.metric("gimbal_residual_isolations", static_cast<double>(gimbal_residual_isolations));
    ctx.metrics.metric("gimbal_encoder_faults", static_cast<double>(gimbal_encoder_faults));
  }
  ctx.metrics.metric("safe_mode", last_mode == "safe" ? 1.0 : 0.0);
  ctx.metrics.counter("wheel_residual_symptoms", static_cast<double>(fdir.symptoms()));
  // The end-to-end figures also as scenario metrics, for criteria and `hil bench`.
  if (e2e.count() > 0) node::write_latency(ctx.metrics, "e2e_command_to_telemetry", e2e);
  ctx.metrics.counter("invalid_gyro_samples", static_cast<double>(invalid));
  ctx.metrics.counter("incomplete_ticks", static_cast<double>(waits_timed_out));
  ctx.metrics.metric("history_samples_skipped", static_cast<double>(history_skipped));
  for (const auto& [key, value] : sensor_monitor.counters()) ctx.metrics.counter(key, value);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return node::run_node(argc, argv, config::NodeType::adcs, run); }
