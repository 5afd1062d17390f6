// Thruster-valve and gimbal PDO layouts: frame-exact encodings, round trips, rejections.
#include <gtest/gtest.h>

#include <cmath>

#include "bus/devices/gimbal_pdo.hpp"
#include "bus/devices/thruster_valve_pdo.hpp"

using namespace hil::devices;

TEST(ValvePdo, CommandIsFrameExact) {
  const can_frame f = valve::encode_command(0x21, 0, {0.0123, 0.0, 0.1, 6.6});
  EXPECT_EQ(f.can_id, 0x221u);
  ASSERT_EQ(f.can_dlc, 8);
  // 123 = 0x007B, 0, 1000 = 0x03E8, saturated 65535 = 0xFFFF
  const uint8_t expect[8] = {0x7B, 0x00, 0x00, 0x00, 0xE8, 0x03, 0xFF, 0xFF};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], expect[i]) << i;
  EXPECT_EQ(valve::encode_command(0x21, 1, {}).can_id, 0x321u);
  EXPECT_EQ(valve::encode_delivered(0x21, 0, {}).can_id, 0x1A1u);
  EXPECT_EQ(valve::encode_delivered(0x21, 1, {}).can_id, 0x2A1u);
}

TEST(ValvePdo, RoundTripAndRejections) {
  const auto t = valve::decode_command(5, 0, valve::encode_command(5, 0, {0.004, 0.05, -1.0, std::nan("")}));
  ASSERT_TRUE(t);
  EXPECT_NEAR((*t)[0], 0.004, 1e-12);
  EXPECT_NEAR((*t)[1], 0.05, 1e-12);
  EXPECT_EQ((*t)[2], 0.0);  // negative on-time: no firing
  EXPECT_EQ((*t)[3], 0.0);  // NaN: no firing
  can_frame f = valve::encode_command(5, 0, {});
  f.can_dlc = 6;
  EXPECT_FALSE(valve::decode_command(5, 0, f));
  EXPECT_FALSE(valve::decode_command(5, 1, valve::encode_command(5, 0, {})));
  f = valve::encode_command(5, 0, {});
  f.can_id |= CAN_RTR_FLAG;
  EXPECT_FALSE(valve::decode_command(5, 0, f));
}

TEST(GimbalPdo, FrameExactAndRoundTrip) {
  const can_frame f = gimbal::encode_torque_command(0x31, {0.5, -0.000002});
  EXPECT_EQ(f.can_id, 0x231u);
  const uint8_t expect[8] = {0x20, 0xA1, 0x07, 0x00, 0xFE, 0xFF, 0xFF, 0xFF};  // 500000, -2
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], expect[i]) << i;
  const auto a = gimbal::decode_angles(0x31, gimbal::encode_angles(0x31, {1.234567, -0.5}));
  ASSERT_TRUE(a);
  EXPECT_NEAR((*a)[0], 1.234567, 1e-12);
  EXPECT_NEAR((*a)[1], -0.5, 1e-12);
  EXPECT_EQ(gimbal::encode_applied(0x31, {}).can_id, 0x2B1u);
  can_frame bad = gimbal::encode_angles(0x31, {});
  bad.can_dlc = 4;
  EXPECT_FALSE(gimbal::decode_angles(0x31, bad));
  EXPECT_FALSE(gimbal::decode_torque_command(0x32, f));
}
