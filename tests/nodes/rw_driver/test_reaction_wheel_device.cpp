// Emulated reaction-wheel device: command applied at SYNC, limits, telemetry, rejections.
#include <gtest/gtest.h>

#include "nodes/rw_driver/reaction_wheel_device.hpp"

using namespace hil;
using Kind = rw_driver::ReactionWheelDevice::FrameKind;

namespace {
rw_driver::ReactionWheelDevice make() { return rw_driver::ReactionWheelDevice({0x11, 0.1, 600.0}); }
}  // namespace

TEST(RwDevice, AppliesCommandAtSync) {
  auto d = make();
  EXPECT_EQ(d.on_frame(devices::rw::encode_command(0x11, {0.05}), nullptr), Kind::command);
  uint8_t counter = 0;
  EXPECT_EQ(d.on_frame(devices::rw::encode_sync(7), &counter), Kind::sync);
  EXPECT_EQ(counter, 7);
  EXPECT_DOUBLE_EQ(d.apply(10.0), 0.05);
  const auto t = devices::rw::decode_telemetry(0x11, d.telemetry(10.0));
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(t->speed_rad_s, 10.0);
  EXPECT_DOUBLE_EQ(t->torque_Nm, 0.05);
}

TEST(RwDevice, TorqueAndSpeedLimits) {
  auto d = make();
  (void)d.on_frame(devices::rw::encode_command(0x11, {0.5}), nullptr);
  EXPECT_DOUBLE_EQ(d.apply(0.0), 0.1);    // torque limit
  EXPECT_DOUBLE_EQ(d.apply(600.0), 0.0);  // at max speed, cannot push further
  (void)d.on_frame(devices::rw::encode_command(0x11, {-0.05}), nullptr);
  EXPECT_DOUBLE_EQ(d.apply(600.0), -0.05);  // but may slow down
  EXPECT_DOUBLE_EQ(d.apply(-600.0), 0.0);
  EXPECT_EQ(d.counters().saturations, 3u);
}

TEST(RwDevice, IgnoresOtherNodesAndRejectsMalformed) {
  auto d = make();
  EXPECT_EQ(d.on_frame(devices::rw::encode_command(0x12, {0.05}), nullptr), Kind::ignored);
  can_frame bad = devices::rw::encode_command(0x11, {0.05});
  bad.can_dlc = 3;
  EXPECT_EQ(d.on_frame(bad, nullptr), Kind::rejected);
  EXPECT_EQ(d.counters().rejected, 1u);
  EXPECT_DOUBLE_EQ(d.commanded_torque(), 0.0);  // the bad frame changed nothing
}
