// hil-sensors: sensor models from truth, one sample of each per truth sample (same tick):
// a rate gyro (truth rate plus optional seeded white noise), a star tracker (truth attitude),
// and gimbal encoders when the spacecraft has joints. It also injects the sensor faults
// (faults_sensor.cpp) of the scenario and of live fault commands into those samples.
#include <spdlog/spdlog.h>

#include <random>

#include "nodes/common/faults.hpp"
#include "nodes/common/heap_watch.hpp"
#include "nodes/common/node_runtime.hpp"
#include "nodes/common/stream_watch.hpp"
#include "nodes/common/timing_report.hpp"
#include "nodes/sensors/sensor_faults.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& p = ctx.entry->sensors;
  const std::size_t joints = ctx.scenario.spacecraft.joint_count();
  const double period_s = static_cast<double>(ctx.scenario.time.control_period_ns) * 1e-9;
  dds::Reader<msg::TruthState> truth(*ctx.participant);
  // Watched by the flight software (stream_watch.hpp): a deadline in real time, a liveliness lease.
  dds::Writer<msg::GyroSample> gyro(
      *ctx.participant, node::watched_qos(dds::TopicTraits<msg::GyroSample>::default_qos(), ctx.scenario, true));
  dds::Writer<msg::AttitudeSample> star_tracker(
      *ctx.participant, node::watched_qos(dds::TopicTraits<msg::AttitudeSample>::default_qos(), ctx.scenario, true));
  std::unique_ptr<dds::Writer<msg::EncoderSample>> encoders;
  if (joints > 0) encoders = std::make_unique<dds::Writer<msg::EncoderSample>>(*ctx.participant);
  dds::WaitSet ws(*ctx.participant);
  ws.attach(truth);
  std::mt19937_64 rng(p.seed);
  std::normal_distribution<double> noise(0.0, 1.0);

  // Sensor faults: the scenario's, and live ones (`hil fault inject`) of the sensor kinds.
  // Every injection, clearing and refusal is a FaultEvent.
  std::vector<config::FaultSpec> scenario_faults;
  for (const auto& f : ctx.scenario.faults) {
    if (f.owner == config::FaultOwner::sensors) scenario_faults.push_back(f);
  }
  sensors::SensorFaults faults(std::move(scenario_faults), p.seed);
  dds::Writer<msg::FaultEvent> fault_events(*ctx.participant);
  dds::Reader<msg::FaultCommand> fault_commands(*ctx.participant);
  ws.attach(fault_commands);
  uint64_t faults_injected = 0, faults_cleared = 0, commands_rejected = 0, events_sent = 0;
  uint64_t gyro_invalid = 0, attitude_invalid = 0;
  int64_t last_t_ns = 0;
  uint64_t last_tick = 0;
  auto fault_event = [&](int64_t t_ns, uint64_t tick, msg::FaultEventKind what, const std::string& fault,
                         const std::string& target, const std::string& kind, const std::string& message) {
    if (fault_events.write(msg::make_fault_event(what, t_ns, tick, ctx.opts.name, fault, target, kind, message))) ++events_sent;
    else ctx.health->count_error();
  };
  auto take_fault_commands = [&] {
    msg::FaultCommand c{};
    while (fault_commands.take(c)) {
      node::heap::Pause pause;  // an operator's command, not the loop's steady state
      const std::string name = c.name.data(), target = c.target.data(), kind = c.kind.data();
      // Only the sensor kinds are ours; the CAN gateway and the launcher answer the others.
      if (config::fault_owner(kind) != config::FaultOwner::sensors) continue;
      std::string why;
      if (faults.has(name)) why = "fault name '" + name + "' already used in this run";
      if (why.empty()) {
        try {
          const double now_s = static_cast<double>(last_t_ns) * 1e-9 + period_s;  // the next tick
          auto spec = config::parse_fault_command(ctx.scenario, name, target, kind, c.params.data(), now_s, c.for_s);
          spdlog::info("fault command {} from {}: {} {} at the next tick", name, c.sender.data(), kind, target);
          faults.add(std::move(spec));
        } catch (const config::ConfigError& e) {
          why = e.what();
        }
      }
      if (!why.empty()) {
        ++commands_rejected;
        spdlog::warn("fault command {} from {} rejected: {}", name, c.sender.data(), why);
        fault_event(last_t_ns, last_tick, msg::FaultEventKind::rejected, name, target, kind, why);
      }
    }
  };

  ctx.health->publish(msg::NodeState::active, 0, joints ? "gyro, star tracker, encoders" : "gyro, star tracker");
  spdlog::info("sensors active: gyro noise {} rad/s (seed {}), star tracker, {} encoders, {} sensor faults",
               p.gyro_noise_rad_s, p.seed, joints, faults.size());

  node::LatencyHistogram truth_hop;
  node::TimingReport timing(*ctx.participant, ctx.opts.name);
  timing.add("dds_hop_TruthState", msg::TimingKind::dds_hop, truth_hop);

  uint64_t samples = 0;
  msg::TruthState t{};
  while (!node::stop_requested()) {
    (void)ws.wait(std::chrono::milliseconds(100));
    take_fault_commands();
    while (truth.take(t)) {
      truth_hop.add(truth.last_hop_ns());
      last_t_ns = t.t_ns;
      last_tick = t.tick;
      (void)faults.update(t.tick, [&](const config::FaultSpec& f, sensors::SensorFaults::Change c) {
        node::heap::Pause pause;  // the bench acting, not the loop
        const bool injected = c == sensors::SensorFaults::Change::injected;
        ++(injected ? faults_injected : faults_cleared);
        spdlog::info("fault {} {} at tick {}: {} {} ({})", f.name, injected ? "injected" : "cleared", t.tick, f.kind,
                     f.target, f.describe);
        fault_event(t.t_ns, t.tick, injected ? msg::FaultEventKind::injected : msg::FaultEventKind::cleared, f.name,
                    f.device, f.kind, injected ? f.describe : std::string("sensor healthy again"));
      });
      msg::GyroSample g{};
      g.t_ns = t.t_ns;
      g.tick = t.tick;
      for (std::size_t i = 0; i < 3; ++i) {
        g.omega_BN_B[i] = t.omega_BN_B[i] + (p.gyro_noise_rad_s > 0.0 ? p.gyro_noise_rad_s * noise(rng) : 0.0);
      }
      g.valid = true;
      msg::AttitudeSample a{};
      a.t_ns = t.t_ns;
      a.tick = t.tick;
      a.q_BN = t.q_BN;
      a.valid = true;
      faults.apply(g, a);
      gyro_invalid += g.valid ? 0 : 1;
      attitude_invalid += a.valid ? 0 : 1;
      if (!star_tracker.write(a) || !gyro.write(g)) ctx.health->count_error();
      if (encoders) {
        msg::EncoderSample e{};
        e.t_ns = t.t_ns;
        e.tick = t.tick;
        e.count = t.joint_count;
        e.angle_rad = t.joint_angle_rad;
        e.rate_rad_s = t.joint_rate_rad_s;
        e.valid = true;
        if (!encoders->write(e)) ctx.health->count_error();
      }
      // Warmed up after two samples: from here on the loop may not touch the heap.
      if (++samples == 2) node::heap::watch_this_thread();
    }
    timing.poll(t.t_ns);
  }
  node::heap::unwatch_this_thread();
  timing.publish(t.t_ns);
  timing.write(ctx.metrics);
  ctx.metrics.counter("gyro_samples", static_cast<double>(samples));
  ctx.metrics.counter("sensor_faults_injected", static_cast<double>(faults_injected));
  ctx.metrics.counter("sensor_faults_cleared", static_cast<double>(faults_cleared));
  ctx.metrics.counter("sensor_fault_commands_rejected", static_cast<double>(commands_rejected));
  ctx.metrics.counter("fault_events", static_cast<double>(events_sent));
  ctx.metrics.counter("gyro_samples_invalid", static_cast<double>(gyro_invalid));
  ctx.metrics.counter("attitude_samples_invalid", static_cast<double>(attitude_invalid));
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return node::run_node(argc, argv, config::NodeType::sensors, run); }
