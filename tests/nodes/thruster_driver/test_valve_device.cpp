// Emulated thruster-valve device: commands fire once at SYNC, minimum on-time, clipping,
// propellant accounting, telemetry, rejections.
#include <gtest/gtest.h>

#include "bus/devices/reaction_wheel_pdo.hpp"
#include "nodes/thruster_driver/valve_device.hpp"

using namespace hil;
using Kind = thruster_driver::ThrusterValveDevice::FrameKind;

namespace {
thruster_driver::ThrusterValveDevice make(std::size_t valves = 6) {
  thruster_driver::DeviceParams p;
  p.node_id = 0x21;
  p.valve_count = valves;
  p.period_s = 0.1;
  for (auto& v : p.valves) v = {0.5, 0.004, 65.0, 1};
  return thruster_driver::ThrusterValveDevice(p);
}
}  // namespace

TEST(ValveDevice, FiresOnceAtSync) {
  auto d = make();
  EXPECT_EQ(d.on_frame(devices::valve::encode_command(0x21, 0, {0.02, 0, 0, 0.05}), nullptr), Kind::command);
  EXPECT_EQ(d.on_frame(devices::rw::encode_sync(1), nullptr), Kind::sync);
  const auto on = d.fire();
  EXPECT_NEAR(on[0], 0.02, 1e-12);
  EXPECT_NEAR(on[3], 0.05, 1e-12);
  EXPECT_EQ(on[1], 0.0);
  // No new command: the next SYNC fires nothing (a command is one firing).
  EXPECT_EQ(d.fire()[0], 0.0);
  EXPECT_EQ(d.counters().cycles[0], 1u);
  EXPECT_NEAR(d.counters().impulse_Ns, 0.5 * 0.07, 1e-12);
  EXPECT_NEAR(d.counters().propellant_kg, 0.5 * 0.07 / (65.0 * 9.80665), 1e-15);
}

TEST(ValveDevice, MinimumOnTimeAndPeriodClip) {
  auto d = make();
  (void)d.on_frame(devices::valve::encode_command(0x21, 0, {0.003, 0.004, 0.2, 0}), nullptr);
  const auto on = d.fire();
  EXPECT_EQ(on[0], 0.0);            // below 4 ms: the valve cannot open
  EXPECT_NEAR(on[1], 0.004, 1e-12); // exactly the minimum fires
  EXPECT_NEAR(on[2], 0.1, 1e-12);   // cut to the SYNC period
  EXPECT_EQ(d.counters().below_min, 1u);
  EXPECT_EQ(d.counters().clipped, 1u);
}

TEST(ValveDevice, SecondPdoAndTelemetry) {
  auto d = make(6);
  EXPECT_EQ(d.pdo_count(), 2);
  (void)d.on_frame(devices::valve::encode_command(0x21, 1, {0.01, 0.02, 0.03, 0.04}), nullptr);
  const auto on = d.fire();
  EXPECT_NEAR(on[4], 0.01, 1e-12);
  EXPECT_NEAR(on[5], 0.02, 1e-12);
  EXPECT_EQ(on[6], 0.0);  // beyond the device's 6 valves
  const auto tm = devices::valve::decode_delivered(0x21, 1, d.telemetry(1));
  ASSERT_TRUE(tm);
  EXPECT_NEAR((*tm)[1], 0.02, 1e-12);
  EXPECT_EQ((*tm)[2], 0.0);
}

TEST(ValveDevice, RejectsMalformedAndIgnoresOthers) {
  auto d = make();
  can_frame f = devices::valve::encode_command(0x21, 0, {0.05, 0, 0, 0});
  f.can_dlc = 3;
  EXPECT_EQ(d.on_frame(f, nullptr), Kind::rejected);
  EXPECT_EQ(d.on_frame(devices::valve::encode_command(0x22, 0, {0.05, 0, 0, 0}), nullptr), Kind::ignored);
  EXPECT_EQ(d.fire()[0], 0.0);
  EXPECT_EQ(d.counters().rejected, 1u);
}
