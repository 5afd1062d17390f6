// hil-dynamics: the plant and the clock master. Integrates the spacecraft at the physics rate,
// publishes SimClock and TruthState once per control tick, and takes the wheels' physical
// effect (WheelEffect, from the emulated devices) as its input. In lockstep it waits for every
// driven wheel's effect of tick k before integrating tick k; in realtime it paces ticks on
// absolute wall-clock deadlines and uses the latest effects.
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <ctime>
#include <set>

#include "nodes/common/node_runtime.hpp"
#include "nodes/dynamics/gyrostat.hpp"

using namespace hil;

namespace {

msg::TruthState make_truth(const dynamics::GyrostatModel& m, const dynamics::GyrostatState& s,
                           uint64_t tick, int64_t t_ns) {
  msg::TruthState t{};
  t.t_ns = t_ns;
  t.tick = tick;
  t.q_BN = {s.q_BN.w(), s.q_BN.x(), s.q_BN.y(), s.q_BN.z()};
  for (int i = 0; i < 3; ++i) t.omega_BN_B[static_cast<std::size_t>(i)] = s.omega_BN_B[i];
  const Eigen::Vector3d H = dynamics::momentum_N(m, s);
  for (int i = 0; i < 3; ++i) t.H_N[static_cast<std::size_t>(i)] = H[i];
  t.wheel_count = static_cast<uint8_t>(m.wheel_count);
  for (std::size_t i = 0; i < m.wheel_count; ++i) {
    t.wheel_speed_rad_s[i] = dynamics::wheel_speed(m, s, i);
    t.wheel_h_Nms[i] = s.h[i];
  }
  return t;
}

void sleep_until(int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = deadline_ns / 1'000'000'000;
  ts.tv_nsec = deadline_ns % 1'000'000'000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (node::stop_requested()) return;
  }
}

int run(node::NodeContext& ctx) {
  const auto& sc = ctx.scenario;
  const auto model = dynamics::make_model(sc.spacecraft);
  dynamics::GyrostatState state;
  state.q_BN = sc.initial.q_BN;
  state.omega_BN_B = sc.initial.omega_BN_B;
  for (std::size_t i = 0; i < model.wheel_count; ++i) state.h[i] = sc.initial.wheel_h_Nms[i];

  // Wheels whose effect comes from a device; the others get no motor torque.
  std::set<std::size_t> driven;
  for (const auto* d : sc.nodes_of(config::NodeType::rw_driver)) {
    driven.insert(static_cast<std::size_t>(d->rw_driver.wheel_index));
  }
  const bool lockstep = sc.time.mode == config::TimeMode::lockstep;

  dds::Writer<msg::SimClock> clock(*ctx.participant);
  dds::Writer<msg::TruthState> truth(*ctx.participant);
  dds::Reader<msg::WheelEffect> effects(*ctx.participant);
  dds::WaitSet ws(*ctx.participant);
  ws.attach(effects);

  // Start barrier: every other node must be up before tick 0.
  std::vector<std::string> others;
  for (const auto& n : sc.nodes) {
    if (n.name != ctx.opts.name) others.push_back(n.name);
  }
  const auto missing = node::wait_for_active(*ctx.participant, others, std::chrono::seconds(30));
  if (node::stop_requested()) return 0;
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    spdlog::error("start barrier: nodes not active after 30 s: {}", list);
    return 1;
  }
  ctx.health->publish(msg::NodeState::active, 0, "integrating");
  spdlog::info("plant running: {} ticks of {} ms, {} physics steps per tick, {} mode", sc.ticks,
               static_cast<double>(sc.time.control_period_ns) / 1e6, sc.time.steps_per_tick,
               lockstep ? "lockstep" : "realtime");

  const double dt = static_cast<double>(sc.time.physics_step_ns) * 1e-9;
  const Eigen::Vector3d H0 = dynamics::momentum_N(model, state);
  const double H0n = H0.norm();
  const double rate0 = state.omega_BN_B.norm();
  const Eigen::Vector3d body0_N = state.q_BN * dynamics::body_momentum_B(model, state);
  double max_drift = 0.0;

  dynamics::GyrostatInput input;
  std::array<uint64_t, msg::kMaxWheels> effect_tick{};
  std::array<bool, msg::kMaxWheels> have_effect{};
  uint64_t stale_effects = 0, late_ticks = 0;
  const int64_t wall0 = node::monotonic_ns();
  const double wall_period = static_cast<double>(sc.time.control_period_ns) / sc.time.time_scale;

  auto take_effects = [&](uint64_t tick) {
    msg::WheelEffect e{};
    while (effects.take(e)) {
      const std::size_t w = e.wheel;
      if (w >= model.wheel_count || !driven.count(w)) {
        ctx.health->count_warning();
        continue;
      }
      if (lockstep && e.tick != tick) {
        ++stale_effects;  // an effect for another tick: never applied to this one
        continue;
      }
      input.wheel_torque_Nm[w] = std::isfinite(e.torque_Nm) ? e.torque_Nm : 0.0;
      effect_tick[w] = e.tick;
      have_effect[w] = true;
    }
  };
  auto all_effects = [&](uint64_t tick) {
    for (std::size_t w : driven) {
      if (!have_effect[w] || effect_tick[w] != tick) return false;
    }
    return true;
  };

  for (uint64_t k = 0;; ++k) {
    const int64_t t_ns = static_cast<int64_t>(k) * sc.time.control_period_ns;
    const bool end = k == sc.ticks;
    if (!clock.write({t_ns, k, end}) || !truth.write(make_truth(model, state, k, t_ns))) {
      ctx.health->count_error();
    }
    if (end || node::stop_requested()) break;

    if (lockstep) {
      const int64_t give_up = node::monotonic_ns() + 10'000'000'000;
      take_effects(k);
      while (!all_effects(k)) {
        if (node::stop_requested()) return 0;
        if (node::monotonic_ns() > give_up) {
          std::string list;
          for (std::size_t w : driven) {
            if (!have_effect[w] || effect_tick[w] != k) list += (list.empty() ? "" : ", ") + sc.spacecraft.wheels[w].name;
          }
          spdlog::error("lockstep stalled at tick {}: no WheelEffect for wheel(s) {} after 10 s", k, list);
          return 1;
        }
        (void)ws.wait(std::chrono::milliseconds(50));
        take_effects(k);
      }
    } else {
      const auto deadline = wall0 + static_cast<int64_t>(wall_period * static_cast<double>(k + 1));
      if (node::monotonic_ns() > deadline) ++late_ticks;
      sleep_until(deadline);
      take_effects(k);
    }
    for (int j = 0; j < sc.time.steps_per_tick; ++j) dynamics::step(model, state, input, dt);
    max_drift = std::max(max_drift, (dynamics::momentum_N(model, state) - H0).norm() / H0n);
  }

  const double wall_s = static_cast<double>(node::monotonic_ns() - wall0) * 1e-9;
  const double rate1 = state.omega_BN_B.norm();
  const Eigen::Vector3d body1_N = state.q_BN * dynamics::body_momentum_B(model, state);
  const Eigen::Vector3d wheels0_N = H0 - body0_N;
  const Eigen::Vector3d wheels1_N = dynamics::momentum_N(model, state) - body1_N;
  const Eigen::Vector3d d_body = body1_N - body0_N, d_wheels = wheels1_N - wheels0_N;

  auto& m = ctx.metrics;
  m.metric("initial_rate_rad_s", rate0);
  m.metric("final_rate_rad_s", rate1);
  m.metric("rate_reduction", rate1 > 0.0 ? rate0 / rate1 : std::numeric_limits<double>::max());
  m.metric("momentum_drift_rel", max_drift);
  m.metric("total_momentum_Nms", H0n);
  m.metric("body_momentum_lost_Nms", body0_N.norm() - body1_N.norm());
  m.metric("wheel_momentum_gained_Nms", wheels1_N.norm() - wheels0_N.norm());
  m.metric("momentum_transfer_error_rel",
           d_body.norm() > 0.0 ? (d_body + d_wheels).norm() / d_body.norm() : 0.0);
  m.metric("sim_time_s", static_cast<double>(sc.duration_ns) * 1e-9);
  m.metric("realtime_factor", wall_s > 0.0 ? static_cast<double>(sc.duration_ns) * 1e-9 / wall_s : 0.0);
  m.counter("ticks", static_cast<double>(sc.ticks));
  m.counter("wall_time_s", wall_s);
  m.counter("stale_effects", static_cast<double>(stale_effects));
  m.counter("late_ticks", static_cast<double>(late_ticks));
  spdlog::info("done: rate {:.3e} -> {:.3e} rad/s, momentum drift {:.2e}, {:.1f} s wall", rate0,
               rate1, max_drift, wall_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return node::run_node(argc, argv, config::NodeType::dynamics, run);
}
