// hil-adcs: the flight software. Reads the gyro, runs the configured control law, commands the
// wheels. One command per gyro sample, stamped with the sample's tick.
#include <spdlog/spdlog.h>

#include <vector>

#include "nodes/adcs/damping_law.hpp"
#include "nodes/common/node_runtime.hpp"

using namespace hil;

namespace {

int run(node::NodeContext& ctx) {
  const auto& sc = ctx.scenario.spacecraft;
  std::vector<adcs::DampingWheel> wheels;
  for (std::size_t i = 0; i < sc.wheels.size(); ++i) {
    wheels.push_back({sc.wheels[i].axis_B, ctx.entry->adcs.damping_gain[i], sc.wheels[i].max_torque_Nm});
  }
  dds::Reader<msg::GyroSample> gyro(*ctx.participant);
  dds::Writer<msg::WheelCommand> cmd_writer(*ctx.participant);
  dds::WaitSet ws(*ctx.participant);
  ws.attach(gyro);
  ctx.health->publish(msg::NodeState::active, 0, "law " + ctx.entry->adcs.law);
  spdlog::info("flight software active: law {}, {} wheels", ctx.entry->adcs.law, wheels.size());

  uint64_t commands = 0, invalid = 0;
  msg::GyroSample g{};
  std::array<double, msg::kMaxWheels> torque{};
  while (!node::stop_requested()) {
    (void)ws.wait(std::chrono::milliseconds(100));
    while (gyro.take(g)) {
      msg::WheelCommand c{};
      c.t_ns = g.t_ns;
      c.tick = g.tick;
      c.count = static_cast<uint8_t>(wheels.size());
      if (g.valid) {
        adcs::two_wheel_damping(Eigen::Map<const Eigen::Vector3d>(g.omega_BN_B.data()), wheels,
                                std::span<double>(torque.data(), wheels.size()));
      } else {
        ++invalid;  // no rate: command zero torque rather than act on garbage
        torque.fill(0.0);
      }
      for (std::size_t i = 0; i < wheels.size(); ++i) c.torque_Nm[i] = torque[i];
      if (!cmd_writer.write(c)) ctx.health->count_error();
      ++commands;
    }
  }
  ctx.metrics.counter("commands", static_cast<double>(commands));
  ctx.metrics.counter("invalid_gyro_samples", static_cast<double>(invalid));
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return node::run_node(argc, argv, config::NodeType::adcs, run); }
