// hil-sensors: sensor models from truth, one sample of each per truth sample (same tick):
// a rate gyro (truth rate plus optional seeded white noise), a star tracker (truth attitude),
// and gimbal encoders when the spacecraft has joints.
#include <spdlog/spdlog.h>

#include <random>

#include "nodes/common/heap_watch.hpp"
#include "nodes/common/node_runtime.hpp"
#include "nodes/common/timing_report.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& p = ctx.entry->sensors;
  const std::size_t joints = ctx.scenario.spacecraft.joint_count();
  dds::Reader<msg::TruthState> truth(*ctx.participant);
  dds::Writer<msg::GyroSample> gyro(*ctx.participant);
  dds::Writer<msg::AttitudeSample> star_tracker(*ctx.participant);
  std::unique_ptr<dds::Writer<msg::EncoderSample>> encoders;
  if (joints > 0) encoders = std::make_unique<dds::Writer<msg::EncoderSample>>(*ctx.participant);
  dds::WaitSet ws(*ctx.participant);
  ws.attach(truth);
  std::mt19937_64 rng(p.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  ctx.health->publish(msg::NodeState::active, 0, joints ? "gyro, star tracker, encoders" : "gyro, star tracker");
  spdlog::info("sensors active: gyro noise {} rad/s (seed {}), star tracker, {} encoders",
               p.gyro_noise_rad_s, p.seed, joints);

  node::LatencyHistogram truth_hop;
  node::TimingReport timing(*ctx.participant, ctx.opts.name);
  timing.add("dds_hop_TruthState", msg::TimingKind::dds_hop, truth_hop);

  uint64_t samples = 0;
  msg::TruthState t{};
  while (!node::stop_requested()) {
    (void)ws.wait(std::chrono::milliseconds(100));
    while (truth.take(t)) {
      truth_hop.add(truth.last_hop_ns());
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
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return node::run_node(argc, argv, config::NodeType::sensors, run); }
