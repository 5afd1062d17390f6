// hil-sensors: sensor models from truth. Now: a rate gyro (truth rate plus optional seeded
// white noise), one sample per truth sample, same tick.
#include <spdlog/spdlog.h>

#include <random>

#include "nodes/common/node_runtime.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& p = ctx.entry->sensors;
  dds::Reader<msg::TruthState> truth(*ctx.participant);
  dds::Writer<msg::GyroSample> gyro(*ctx.participant);
  dds::WaitSet ws(*ctx.participant);
  ws.attach(truth);
  std::mt19937_64 rng(p.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  ctx.health->publish(msg::NodeState::active, 0, "gyro");
  spdlog::info("sensors active: gyro noise {} rad/s (seed {})", p.gyro_noise_rad_s, p.seed);

  uint64_t samples = 0;
  msg::TruthState t{};
  while (!node::stop_requested()) {
    (void)ws.wait(std::chrono::milliseconds(100));
    while (truth.take(t)) {
      msg::GyroSample g{};
      g.t_ns = t.t_ns;
      g.tick = t.tick;
      for (std::size_t i = 0; i < 3; ++i) {
        g.omega_BN_B[i] = t.omega_BN_B[i] + (p.gyro_noise_rad_s > 0.0 ? p.gyro_noise_rad_s * noise(rng) : 0.0);
      }
      g.valid = true;
      if (!gyro.write(g)) ctx.health->count_error();
      ++samples;
    }
  }
  ctx.metrics.counter("gyro_samples", static_cast<double>(samples));
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return node::run_node(argc, argv, config::NodeType::sensors, run); }
