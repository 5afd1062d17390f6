// hil-dynamics: the plant and the clock master. Integrates the spacecraft at the physics rate,
// publishes SimClock and TruthState once per control tick, and takes the devices' physical
// effects (WheelEffect, ThrusterEffect) as its inputs. In lockstep it waits for every driven
// actuator's effect of tick k before integrating tick k; in realtime it paces ticks on absolute
// wall-clock deadlines and uses the latest effects.
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <set>

#include "nodes/common/heap_watch.hpp"
#include "nodes/common/loop_timing.hpp"
#include "nodes/common/node_runtime.hpp"
#include "nodes/common/realtime.hpp"
#include "nodes/common/timing_report.hpp"
#include "nodes/dynamics/effect_inputs.hpp"
#include "nodes/dynamics/multibody/multibody.hpp"
#include "nodes/dynamics/run_metrics.hpp"
#include "nodes/adcs/law_factory.hpp"
#include "nodes/dynamics/tracking_metrics.hpp"

using namespace hil;

namespace {

using multibody::MultibodyModel;
using multibody::MultibodyState;
using multibody::MultibodyWorkspace;

// The plant's true state, and its attitude error against the scenario's target when it has one
// (the same angle RunMetrics reports in summary.json, so a live plot and the summary agree).
msg::TruthState make_truth(const MultibodyModel& m, const MultibodyState& s, MultibodyWorkspace& ws,
                           uint64_t tick, int64_t t_ns, const std::optional<Eigen::Quaterniond>& target) {
  msg::TruthState t{};
  t.t_ns = t_ns;
  t.tick = tick;
  t.q_BN = {s.q_BN.w(), s.q_BN.x(), s.q_BN.y(), s.q_BN.z()};
  for (int i = 0; i < 3; ++i) t.omega_BN_B[static_cast<std::size_t>(i)] = s.omega_BN_B[i];
  const Eigen::Vector3d H = multibody::angular_momentum_com_N(m, s, ws);
  for (int i = 0; i < 3; ++i) t.H_N[static_cast<std::size_t>(i)] = H[i];
  t.wheel_count = static_cast<uint8_t>(m.wheel_count);
  for (std::size_t i = 0; i < m.wheel_count; ++i) {
    t.wheel_speed_rad_s[i] = multibody::wheel_speed(m, s, i);
    t.wheel_h_Nms[i] = s.h[i];
  }
  t.joint_count = static_cast<uint8_t>(std::min(m.joint_count, msg::kMaxJoints));
  for (std::size_t j = 0; j < t.joint_count; ++j) {
    t.joint_angle_rad[j] = s.joint_angle_rad[j];
    t.joint_rate_rad_s[j] = s.joint_rate_rad_s[j];
  }
  if (target) {
    t.has_target = true;
    t.target_q_BN = {target->w(), target->x(), target->y(), target->z()};
    t.attitude_error_rad = s.q_BN.angularDistance(*target);
  }
  return t;
}

dynamics::TickSample sample_of(const MultibodyModel& m, const MultibodyState& s,
                               MultibodyWorkspace& ws, double t_s) {
  dynamics::TickSample x;
  x.t_s = t_s;
  x.q_BN = s.q_BN;
  x.omega_BN_B = s.omega_BN_B;
  x.H_N = multibody::angular_momentum_com_N(m, s, ws);
  x.H_B = s.q_BN.conjugate() * x.H_N;
  // The rotors' momentum relative to the body: what the wheels hold.
  Eigen::Vector3d wheels_B = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < m.wheel_count; ++i) {
    wheels_B += m.rotor_inertia_kg_m2[i] * multibody::wheel_speed(m, s, i) * m.wheel_axis_B[i];
  }
  x.body_H_N = x.H_N - s.q_BN * wheels_B;
  return x;
}

void sleep_until(int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = deadline_ns / 1'000'000'000;
  ts.tv_nsec = deadline_ns % 1'000'000'000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (node::stop_requested()) return;
  }
}

/// Time series of the run for plots: one row per tick, CSV with a header.
class TruthCsv {
 public:
  TruthCsv(const std::filesystem::path& out, std::size_t wheels) : wheels_(wheels) {
    if (out.empty()) return;
    f_ = std::fopen((out / "truth.csv").c_str(), "w");
    if (!f_) {
      spdlog::warn("cannot write {}/truth.csv: no time series for plots", out.string());
      return;
    }
    std::fprintf(f_, "t_s,q_w,q_x,q_y,q_z,omega_x_rad_s,omega_y_rad_s,omega_z_rad_s,rate_rad_s,"
                     "H_x_Nms,H_y_Nms,H_z_Nms,H_Nms,jet_impulse_Nms,attitude_error_deg");
    for (std::size_t i = 0; i < wheels_; ++i) std::fprintf(f_, ",wheel%zu_h_Nms,wheel%zu_speed_rad_s", i, i);
    std::fprintf(f_, "\n");
  }
  ~TruthCsv() {
    if (f_) std::fclose(f_);
  }
  TruthCsv(const TruthCsv&) = delete;
  TruthCsv& operator=(const TruthCsv&) = delete;
  void row(const dynamics::TickSample& x, const msg::TruthState& t, double jet_impulse, double att_err) {
    if (!f_) return;
    std::fprintf(f_, "%.6f,%.12g,%.12g,%.12g,%.12g,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.6e",
                 x.t_s, x.q_BN.w(), x.q_BN.x(), x.q_BN.y(), x.q_BN.z(), x.omega_BN_B.x(),
                 x.omega_BN_B.y(), x.omega_BN_B.z(), x.omega_BN_B.norm(), x.H_N.x(), x.H_N.y(),
                 x.H_N.z(), x.H_N.norm(), jet_impulse, att_err);
    for (std::size_t i = 0; i < wheels_; ++i) {
      std::fprintf(f_, ",%.9e,%.6e", t.wheel_h_Nms[i], t.wheel_speed_rad_s[i]);
    }
    std::fprintf(f_, "\n");
  }

 private:
  std::FILE* f_ = nullptr;
  std::size_t wheels_;
};

int run(node::NodeContext& ctx) {
  const auto& sc = ctx.scenario;
  const auto& craft = sc.spacecraft;
  const MultibodyModel model = multibody::make_multibody(craft);
  MultibodyWorkspace mws(model);
  spdlog::info("plant model '{}': {} wheels, {} thrusters, {} joints, {} degrees of freedom",
               craft.name, model.wheel_count, model.thruster_count, model.joint_count, model.dof_count);
  MultibodyState state;
  state.q_BN = sc.initial.q_BN;
  state.omega_BN_B = sc.initial.omega_BN_B;
  for (std::size_t i = 0; i < model.wheel_count; ++i) state.h[i] = sc.initial.wheel_h_Nms[i];
  for (std::size_t j = 0; j < model.joint_count && j < sc.initial.joint_angle_rad.size(); ++j) {
    state.joint_angle_rad[j] = sc.initial.joint_angle_rad[j];
  }

  // Actuators whose effect comes from a device; the others get no input.
  std::set<std::size_t> driven_wheels, driven_thrusters, driven_joints;
  for (const auto* d : sc.nodes_of(config::NodeType::gimbal_driver)) {
    for (int i : d->gimbal_driver.joint_indices) driven_joints.insert(static_cast<std::size_t>(i));
  }
  for (const auto* d : sc.nodes_of(config::NodeType::rw_driver)) {
    driven_wheels.insert(static_cast<std::size_t>(d->rw_driver.wheel_index));
  }
  for (const auto* d : sc.nodes_of(config::NodeType::thruster_driver)) {
    for (int i : d->thruster_driver.thruster_indices) driven_thrusters.insert(static_cast<std::size_t>(i));
  }
  // Devices with no emulator behind them (a real or foreign device on the bus): the gateway
  // publishes their effect from their telemetry.
  for (const auto* g : sc.nodes_of(config::NodeType::can_gateway)) {
    for (const auto& d : g->gateway.devices) {
      if (!d.effect_from_telemetry) continue;
      if (d.kind == config::DeviceKind::reaction_wheel) driven_wheels.insert(static_cast<std::size_t>(d.wheel_index));
      for (int i : d.thruster_indices) driven_thrusters.insert(static_cast<std::size_t>(i));
      for (int i : d.joint_indices) driven_joints.insert(static_cast<std::size_t>(i));
    }
  }
  dynamics::EffectInputs<msg::WheelEffect, msg::kMaxWheels> wheels(driven_wheels);
  dynamics::EffectInputs<msg::ThrusterEffect, msg::kMaxThrusters> jets(driven_thrusters);
  dynamics::EffectInputs<msg::GimbalEffect, msg::kMaxJoints> gimbals(driven_joints);
  const bool lockstep = sc.time.mode == config::TimeMode::lockstep;

  dds::Writer<msg::SimClock> clock(*ctx.participant);
  dds::Writer<msg::TruthState> truth(*ctx.participant);
  dds::Reader<msg::WheelEffect> wheel_effects(*ctx.participant);
  dds::Reader<msg::ThrusterEffect> jet_effects(*ctx.participant);
  dds::Reader<msg::GimbalEffect> gimbal_effects(*ctx.participant);
  dds::WaitSet ws(*ctx.participant);
  ws.attach(wheel_effects);
  ws.attach(jet_effects);
  ws.attach(gimbal_effects);

  // Start barrier: every other node must be up before tick 0.
  std::vector<std::string> others;
  for (const auto& n : sc.nodes) {
    if (n.name != ctx.opts.name) others.push_back(n.name);
  }
  others.insert(others.end(), ctx.opts.wait_for.begin(), ctx.opts.wait_for.end());
  const auto missing = node::wait_for_active(*ctx.participant, others, std::chrono::seconds(30));
  if (node::stop_requested()) return 0;
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    spdlog::error("start barrier: nodes not active after 30 s: {}", list);
    return 1;
  }
  ctx.health->publish(msg::NodeState::active, 0, "integrating");
  spdlog::info("plant running: {} ticks of {} ms, {} physics steps per tick, {} mode, {} wheels "
               "and {} thrusters driven by devices",
               sc.ticks, static_cast<double>(sc.time.control_period_ns) / 1e6,
               sc.time.steps_per_tick, lockstep ? "lockstep" : "realtime", driven_wheels.size(),
               driven_thrusters.size());

  const double dt = static_cast<double>(sc.time.physics_step_ns) * 1e-9;
  dynamics::RunMetrics metrics(sc.target_q_BN);
  metrics.start(sample_of(model, state, mws, 0.0));
  TruthCsv csv(ctx.opts.out, model.wheel_count);
  csv.row(sample_of(model, state, mws, 0.0), make_truth(model, state, mws, 0, 0, sc.target_q_BN), 0.0,
          metrics.attitude_error_deg(state.q_BN));
  // Antenna tracking against the Fig. 2 command, when the flight software flies it.
  std::unique_ptr<dynamics::TrackingMetrics> tracking;
  for (const auto* n : sc.nodes_of(config::NodeType::adcs)) {
    if (n->adcs.law != "gou_li") continue;
    std::array<int, 4> jd{craft.joint_index("alpha_x"), craft.joint_index("beta_x"),
                          craft.joint_index("alpha_z"), craft.joint_index("beta_z")};
    tracking = std::make_unique<dynamics::TrackingMetrics>(adcs::make_gou_li_command(sc, n->adcs), jd,
                                                           ctx.opts.out);
  }
  auto observe_tracking = [&](double t_s) {
    if (!tracking) return;
    const Eigen::AngleAxisd aa(state.q_BN);
    tracking->observe(t_s, aa.angle() * aa.axis(), state.joint_angle_rad.data());
  };
  observe_tracking(0.0);
  uint64_t late_ticks = 0;
  node::LoopTimer loop;
  // Live timing: the clock master's loop (real time), the wall time per tick (lockstep: how
  // long the whole stack took for one tick), and the DDS hop of each effect coming back.
  node::LatencyHistogram tick_period, wheel_hop, jet_hop, gimbal_hop;
  node::TimingReport timing(*ctx.participant, ctx.opts.name);
  if (lockstep) timing.add("tick_period", msg::TimingKind::loop_period, tick_period);
  else timing.add_loop("tick", loop);
  if (!driven_wheels.empty()) timing.add("dds_hop_WheelEffect", msg::TimingKind::dds_hop, wheel_hop);
  if (!driven_thrusters.empty()) timing.add("dds_hop_ThrusterEffect", msg::TimingKind::dds_hop, jet_hop);
  if (!driven_joints.empty()) timing.add("dds_hop_GimbalEffect", msg::TimingKind::dds_hop, gimbal_hop);
  int64_t last_tick_ns = 0;
  if (!lockstep) {
    const auto rt = node::apply_realtime({sc.time.rt_lock_memory, sc.time.rt_priority, sc.time.rt_cpu});
    spdlog::info("real time: {}", rt.summary);
    ctx.metrics.counter("rt_memory_locked", rt.memory_locked ? 1 : 0);
    ctx.metrics.counter("rt_fifo", rt.fifo ? 1 : 0);
    ctx.metrics.counter("rt_pinned", rt.pinned ? 1 : 0);
  }
  const int64_t wall0 = node::monotonic_ns();
  const double wall_period = static_cast<double>(sc.time.control_period_ns) / sc.time.time_scale;

  auto take_effects = [&](uint64_t tick) {
    msg::WheelEffect w{};
    while (wheel_effects.take(w)) {
      wheel_hop.add(wheel_effects.last_hop_ns());
      if (!wheels.offer(w.wheel, w.tick, w, lockstep, tick)) ctx.health->count_warning();
    }
    msg::ThrusterEffect j{};
    while (jet_effects.take(j)) {
      jet_hop.add(jet_effects.last_hop_ns());
      if (!jets.offer(j.thruster, j.tick, j, lockstep, tick)) ctx.health->count_warning();
    }
    msg::GimbalEffect g{};
    while (gimbal_effects.take(g)) {
      gimbal_hop.add(gimbal_effects.last_hop_ns());
      if (!gimbals.offer(g.joint, g.tick, g, lockstep, tick)) ctx.health->count_warning();
    }
  };
  msg::TruthState t_now{};

  for (uint64_t k = 0;; ++k) {
    const int64_t t_ns = static_cast<int64_t>(k) * sc.time.control_period_ns;
    const bool end = k == sc.ticks;
    if (k == 2) node::heap::watch_this_thread();  // warmed up: no heap from here on
    if (lockstep) {
      const int64_t now = node::monotonic_ns();
      if (k > 0) tick_period.add(now - last_tick_ns);
      last_tick_ns = now;
    }
    timing.poll(t_ns);
    t_now = make_truth(model, state, mws, k, t_ns, sc.target_q_BN);
    if (!clock.write({t_ns, k, end}) || !truth.write(t_now)) ctx.health->count_error();
    if (end || node::stop_requested()) break;

    if (lockstep) {
      const int64_t give_up = node::monotonic_ns() + 10'000'000'000;
      take_effects(k);
      while (!wheels.complete(k) || !jets.complete(k) || !gimbals.complete(k)) {
        if (node::stop_requested()) return 0;
        if (node::monotonic_ns() > give_up) {
          spdlog::error("lockstep stalled at tick {} after 10 s: no effect from wheel(s) [{}], "
                        "thruster(s) [{}], joint(s) [{}]", k,
                        wheels.missing(k, [&](std::size_t i) { return craft.wheels[i].name; }),
                        jets.missing(k, [&](std::size_t i) { return craft.thrusters[i].name; }),
                        gimbals.missing(k, [&](std::size_t i) { return model.joint_names[i]; }));
          return 1;
        }
        (void)ws.wait(std::chrono::milliseconds(50));
        take_effects(k);
      }
    } else {
      const auto deadline = wall0 + static_cast<int64_t>(wall_period * static_cast<double>(k + 1));
      const bool late = node::monotonic_ns() > deadline;
      if (late) ++late_ticks;
      sleep_until(deadline);
      loop.woke(deadline, node::monotonic_ns(), late);
      take_effects(k);
    }

    multibody::MultibodyInput input;
    for (std::size_t w : driven_wheels) {
      const double tau = wheels.has(w) ? wheels.value(w).torque_Nm : 0.0;
      input.wheel_torque_Nm[w] = std::isfinite(tau) ? tau : 0.0;
    }
    for (std::size_t j : driven_joints) {
      const double tau = gimbals.has(j) ? gimbals.value(j).torque_Nm : 0.0;
      input.joint_torque_Nm[j] = std::isfinite(tau) ? tau : 0.0;
    }
    // Each jet's torque about the system centre of mass this tick (it moves with the antennas).
    const Eigen::Vector3d com_B = multibody::composite_body(model, state, mws).com_B_m;
    std::array<double, msg::kMaxThrusters> jet_torque_Nm{};
    for (std::size_t i : driven_thrusters) jet_torque_Nm[i] = craft.thrusters[i].torque_B_Nm(com_B).norm();
    Eigen::Vector3d ext_impulse_N = Eigen::Vector3d::Zero();
    double jet_impulse = 0.0;
    for (int j = 0; j < sc.time.steps_per_tick; ++j) {
      // Each valve is open from the start of the tick for its on-time: in a physics step the
      // jet acts for the fraction of the step that overlaps its opening.
      const double t0 = dt * j;
      Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();
      for (std::size_t i : driven_thrusters) {
        input.thrust_N[i] = 0.0;
        if (!jets.has(i)) continue;
        const auto& e = jets.value(i);
        const double on = std::isfinite(e.on_time_s) ? e.on_time_s : 0.0;
        const double frac = std::clamp((on - t0) / dt, 0.0, 1.0);
        if (frac <= 0.0) continue;
        const double thrust = std::isfinite(e.thrust_N) ? std::max(e.thrust_N, 0.0) : 0.0;
        input.thrust_N[i] = frac * thrust;
        tau_B += craft.thrusters[i].torque_B_Nm(com_B) * (input.thrust_N[i] / craft.thrusters[i].thrust_N);
        jet_impulse += frac * dt * jet_torque_Nm[i] * thrust / craft.thrusters[i].thrust_N;
      }
      const Eigen::Quaterniond q0 = state.q_BN;
      multibody::step(model, state, input, dt, mws);
      if (tau_B.squaredNorm() > 0.0) {
        // External impulse in N over the step, attitude taken at the step's midpoint.
        ext_impulse_N += q0.slerp(0.5, state.q_BN) * tau_B * dt;
      }
    }
    auto x = sample_of(model, state, mws, static_cast<double>(t_ns + sc.time.control_period_ns) * 1e-9);
    x.ext_impulse_N = ext_impulse_N;
    x.jet_impulse_Nms = jet_impulse;
    metrics.observe(x);
    observe_tracking(x.t_s);
    csv.row(x, make_truth(model, state, mws, k + 1, 0, sc.target_q_BN), metrics.jet_impulse_Nms(),
            metrics.attitude_error_deg(state.q_BN));
    if (!lockstep) {
      loop.done(node::monotonic_ns(), wall0 + static_cast<int64_t>(wall_period * static_cast<double>(k + 2)));
    }
  }

  node::heap::unwatch_this_thread();
  timing.publish(static_cast<int64_t>(sc.ticks) * sc.time.control_period_ns);
  timing.write(ctx.metrics);
  const double wall_s = static_cast<double>(node::monotonic_ns() - wall0) * 1e-9;
  metrics.write(ctx.metrics, wall_s);
  if (tracking) tracking->write(ctx.metrics);
  ctx.metrics.counter("ticks", static_cast<double>(sc.ticks));
  ctx.metrics.counter("wall_time_s", wall_s);
  ctx.metrics.counter("stale_effects", static_cast<double>(wheels.stale() + jets.stale() + gimbals.stale()));
  if (const uint64_t u = wheels.unknown() + jets.unknown() + gimbals.unknown(); u > 0) {
    spdlog::warn("{} effect samples for actuators no device of the scenario drives were ignored", u);
  }
  ctx.metrics.counter("unknown_effects",
                      static_cast<double>(wheels.unknown() + jets.unknown() + gimbals.unknown()));
  ctx.metrics.counter("late_ticks", static_cast<double>(late_ticks));
  // The clock master's loop: wake-up latency past each deadline and work per tick.
  if (!lockstep) loop.write(ctx.metrics, "tick");
  spdlog::info("done: rate {:.3e} rad/s at the end, {:.1f} s wall", state.omega_BN_B.norm(), wall_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::dynamics, run);
}
