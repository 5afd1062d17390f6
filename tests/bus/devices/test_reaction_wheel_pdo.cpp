// Reaction-wheel PDO layout: frame-exact encodings, round trips, and every malformed frame rejected.
#include <gtest/gtest.h>

#include <cmath>

#include "bus/devices/reaction_wheel_pdo.hpp"

using namespace hil::devices::rw;

TEST(RwPdo, CommandIsFrameExact) {
  const can_frame f = encode_command(0x11, {0.012345});  // 12345 uN m = 0x3039
  EXPECT_EQ(f.can_id, 0x211u);
  ASSERT_EQ(f.can_dlc, 8);
  const uint8_t expect[8] = {0x39, 0x30, 0x00, 0x00, 0, 0, 0, 0};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], expect[i]) << i;
  const can_frame n = encode_command(0x11, {-0.000001});
  EXPECT_EQ(n.data[0], 0xFF);
  EXPECT_EQ(n.data[3], 0xFF);
}

TEST(RwPdo, TelemetryIsFrameExact) {
  const can_frame f = encode_telemetry(0x12, {-1.0, 0.1});  // -1000 mrad/s, 100000 uN m
  EXPECT_EQ(f.can_id, 0x192u);
  const uint8_t expect[8] = {0x18, 0xFC, 0xFF, 0xFF, 0xA0, 0x86, 0x01, 0x00};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], expect[i]) << i;
}

TEST(RwPdo, RoundTripsAtWireResolution) {
  for (double tau : {0.0, 0.1, -0.1, 0.0123456789, -2000.0}) {
    const auto c = decode_command(5, encode_command(5, {tau}));
    ASSERT_TRUE(c);
    EXPECT_NEAR(c->torque_Nm, tau, kTorqueLsb_Nm / 2 + 1e-15);
  }
  const auto t = decode_telemetry(5, encode_telemetry(5, {123.4567, -0.05}));
  ASSERT_TRUE(t);
  EXPECT_NEAR(t->speed_rad_s, 123.457, 1e-9);
  EXPECT_NEAR(t->torque_Nm, -0.05, 1e-12);
}

TEST(RwPdo, SaturatesInsteadOfWrapping) {
  EXPECT_EQ(quantize(1e30, 1e-6), INT32_MAX);
  EXPECT_EQ(quantize(-1e30, 1e-6), INT32_MIN);
  EXPECT_EQ(quantize(std::nan(""), 1e-6), 0);
}

TEST(RwPdo, SyncWithAndWithoutCounter) {
  EXPECT_EQ(encode_sync(0).can_dlc, 0);
  EXPECT_EQ(decode_sync(encode_sync(0)), uint8_t{0});
  EXPECT_EQ(decode_sync(encode_sync(240)), uint8_t{240});
  EXPECT_EQ(sync_counter_for_tick(0), 1);
  EXPECT_EQ(sync_counter_for_tick(239), 240);
  EXPECT_EQ(sync_counter_for_tick(240), 1);
}

TEST(RwPdo, MalformedFramesAreRejected) {
  can_frame f = encode_command(7, {0.01});
  f.can_dlc = 7;
  EXPECT_FALSE(decode_command(7, f));  // wrong length
  f = encode_command(7, {0.01});
  EXPECT_FALSE(decode_command(8, f));  // another node's
  f.can_id |= CAN_RTR_FLAG;
  EXPECT_FALSE(decode_command(7, f));  // remote frame
  f = encode_command(7, {0.01});
  f.can_id |= CAN_EFF_FLAG;
  EXPECT_FALSE(decode_command(7, f));  // extended id
  f = encode_command(7, {0.01});
  f.data[5] = 1;
  EXPECT_FALSE(decode_command(7, f));  // reserved bytes must be zero
  can_frame s = encode_sync(3);
  s.data[0] = 241;
  EXPECT_FALSE(decode_sync(s));  // counter out of range
  s.data[0] = 0;
  EXPECT_FALSE(decode_sync(s));  // counter byte present but zero
  s = encode_sync(0);
  s.can_dlc = 2;
  EXPECT_FALSE(decode_sync(s));
  can_frame t = encode_telemetry(3, {});
  t.can_dlc = 4;
  EXPECT_FALSE(decode_telemetry(3, t));
}
