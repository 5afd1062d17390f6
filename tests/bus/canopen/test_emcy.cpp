// EMCY: frame encoding and decoding, error register 0x1001, pre-defined error field 0x1003
// (order, overflow, clearing by SDO), error reset, COB-ID 0x1014, inhibit time 0x1015, and the
// NMT states in which frames are sent.
#include <gtest/gtest.h>

#include "bus/canopen/emcy.hpp"
#include "bus/canopen/node.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"

using namespace hil::canopen;
using hil::canopen::test::drain;
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;

namespace {
constexpr uint8_t kId = 5;
constexpr int64_t kMs = 1'000'000;
const uint8_t kMfr[5] = {0xA1, 0xA2, 0xA3, 0xA4, 0xA5};

class EmcyTest : public ::testing::Test {
 protected:
  EmcyTest() : od(hil::canopen::test::make_test_od(kId)), emcy(od, kId), out(16) {}
  std::vector<uint32_t> history() const {
    std::vector<uint32_t> v;
    const uint8_t n = od.get<uint8_t>(0x1003, 0).value_or(0);
    for (uint8_t i = 1; i <= n; ++i) v.push_back(od.get<uint32_t>(0x1003, i).value_or(0));
    return v;
  }
  ObjectDictionary od;
  EmcyProducer emcy;
  FrameQueue out;
};
}  // namespace

TEST(EmcyCodec, FrameLayout) {
  EXPECT_TRUE(FrameIs(encode_emcy(0x085, 0x4210, 0x09, kMfr), 0x085,
                      {0x10, 0x42, 0x09, 0xA1, 0xA2, 0xA3, 0xA4, 0xA5}));
  const auto m = decode_emcy(F(0x0A3, {0x30, 0x81, 0x11, 1, 2, 3, 4, 5}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->node_id, 0x23);
  EXPECT_EQ(m->error_code, 0x8130);
  EXPECT_EQ(m->error_register, 0x11);
  EXPECT_EQ(m->manufacturer[4], 5);
  EXPECT_FALSE(decode_emcy(F(0x085, {0x30, 0x81, 0x11})));        // dlc 3
  EXPECT_FALSE(decode_emcy(F(0x080, {0, 0, 0, 0, 0, 0, 0, 0})));  // SYNC id
  EXPECT_FALSE(decode_emcy(F(0x100, {0, 0, 0, 0, 0, 0, 0, 0})));  // beyond 0x0FF
}

TEST_F(EmcyTest, RaiseSetsRegisterHistoryAndSends) {
  EXPECT_TRUE(emcy.raise(emcy::kTemperature + 0x0010, emcy::kRegTemperature, kMfr, 0, true, out));
  auto f = drain(out);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_TRUE(FrameIs(f[0], 0x085, {0x10, 0x40, 0x09, 0xA1, 0xA2, 0xA3, 0xA4, 0xA5}));
  EXPECT_EQ(od.get<uint8_t>(0x1001, 0), 0x09);
  EXPECT_EQ(history(), (std::vector<uint32_t>{0x4010}));
  EXPECT_TRUE(emcy.raise(emcy::kCurrent, emcy::kRegCurrent, {}, 1, true, out));
  f = drain(out);
  EXPECT_TRUE(FrameIs(f[0], 0x085, {0x00, 0x20, 0x0B, 0, 0, 0, 0, 0}));
  EXPECT_EQ(history(), (std::vector<uint32_t>{0x2000, 0x4010}));  // newest first
  EXPECT_EQ(emcy.active_count(), 2u);
}

TEST_F(EmcyTest, ClearSendsErrorResetWithTheRemainingRegister) {
  (void)emcy.raise(0x4010, emcy::kRegTemperature, {}, 0, true, out);
  (void)emcy.raise(0x2000, emcy::kRegCurrent, {}, 0, true, out);
  drain(out);
  EXPECT_TRUE(emcy.clear(0x4010, 1, true, out));
  auto f = drain(out);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_TRUE(FrameIs(f[0], 0x085, {0x00, 0x00, 0x03, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(emcy.clear(0x2000, 2, true, out));
  f = drain(out);
  EXPECT_TRUE(FrameIs(f[0], 0x085, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0}));
  EXPECT_EQ(od.get<uint8_t>(0x1001, 0), 0);
  EXPECT_FALSE(emcy.clear(0x2000, 3, true, out));
  EXPECT_EQ(history().size(), 2u);  // the history keeps them
}

TEST_F(EmcyTest, HistoryKeepsTheNewestEntries) {
  for (uint16_t k = 1; k <= 6; ++k)
    (void)emcy.raise(static_cast<uint16_t>(0x1000 + k), 0, {}, 0, true, out);
  EXPECT_EQ(history(), (std::vector<uint32_t>{0x1006, 0x1005, 0x1004, 0x1003}));
}

TEST_F(EmcyTest, HistoryClearedByWritingZero) {
  (void)emcy.raise(0x1000, 0, {}, 0, true, out);
  (void)emcy.raise(0x1001, 0, {}, 0, true, out);
  const uint8_t zero[1] = {0};
  const uint8_t one[1] = {1};
  EXPECT_EQ(od.write(0x1003, 0, one, WriteOrigin::sdo), AbortCode::value_range);
  EXPECT_EQ(history().size(), 2u);
  EXPECT_EQ(od.write(0x1003, 0, zero, WriteOrigin::sdo), AbortCode::none);
  EXPECT_TRUE(history().empty());
  EXPECT_EQ(od.get<uint32_t>(0x1003, 1), 0u);
  const uint8_t four[4] = {1, 2, 3, 4};
  EXPECT_EQ(od.write(0x1003, 1, four, WriteOrigin::sdo), AbortCode::read_only);
}

TEST_F(EmcyTest, InvalidCobIdSuppressesFramesNotHistory) {
  ASSERT_EQ(od.set<uint32_t>(0x1014, 0, 0x80000085u), AbortCode::none);
  (void)emcy.raise(0x1000, 0, {}, 0, true, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(history().size(), 1u);
  EXPECT_EQ(od.get<uint8_t>(0x1001, 0), 0x01);
}

TEST_F(EmcyTest, NotAllowedStateSuppressesFrames) {
  (void)emcy.raise(0x1000, 0, {}, 0, false, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(history().size(), 1u);
}

TEST_F(EmcyTest, InhibitTimeDefersFrames) {
  ASSERT_EQ(od.set<uint16_t>(0x1015, 0, 50), AbortCode::none);  // 5 ms
  (void)emcy.raise(0x1000, 0, {}, 0, true, out);
  (void)emcy.raise(0x2000, 0, {}, 1 * kMs, true, out);
  (void)emcy.raise(0x3000, 0, {}, 2 * kMs, true, out);
  EXPECT_EQ(drain(out).size(), 1u);
  emcy.on_tick(4 * kMs, true, out);
  EXPECT_TRUE(out.empty());
  emcy.on_tick(5 * kMs, true, out);
  auto f = drain(out);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].data[1], 0x20);
  emcy.on_tick(9 * kMs, true, out);
  EXPECT_TRUE(out.empty());
  emcy.on_tick(10 * kMs, true, out);
  f = drain(out);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].data[1], 0x30);
  EXPECT_EQ(emcy.sent(), 3u);
}

TEST_F(EmcyTest, ActiveListOverflowStillReports) {
  EmcyProducer small(od, kId, 1, 4);
  EXPECT_TRUE(small.raise(0x1000, 0, {}, 0, true, out));
  EXPECT_FALSE(small.raise(0x2000, emcy::kRegCurrent, {}, 0, true, out));
  const auto f = drain(out);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[1].data[2], 0x03);  // the frame still carries the error's bits
}

TEST(EmcyNode, SentInPreOperationalAndOperationalNotStopped) {
  Node n(hil::canopen::test::make_test_od(kId), NodeConfig{kId, 16});
  n.boot(0);
  drain(n.tx());
  EXPECT_TRUE(n.raise_emcy(0x5000, emcy::kRegManufacturer, kMfr, 0));
  auto f = drain(n.tx());
  ASSERT_EQ(f.size(), 1u);
  EXPECT_TRUE(FrameIs(f[0], 0x085, {0x00, 0x50, 0x81, 0xA1, 0xA2, 0xA3, 0xA4, 0xA5}));
  (void)n.on_frame(encode_nmt(NmtCommand::stop, kId), 0);
  EXPECT_TRUE(n.clear_emcy(0x5000, 1));
  EXPECT_TRUE(drain(n.tx()).empty());
  EXPECT_EQ(n.od().get<uint8_t>(0x1001, 0), 0);
  // Reset node forgets errors and history.
  (void)n.on_frame(encode_nmt(NmtCommand::enter_pre_operational, kId), 2);
  (void)n.raise_emcy(0x5000, emcy::kRegManufacturer, {}, 3);
  (void)n.on_frame(encode_nmt(NmtCommand::reset_node, kId), 4);
  EXPECT_EQ(n.od().get<uint8_t>(0x1001, 0), 0);
  EXPECT_EQ(n.od().get<uint8_t>(0x1003, 0), 0);
  EXPECT_EQ(n.emcy().active_count(), 0u);
}

TEST(EmcyNode, ErrorRegisterSurvivesCommunicationReset) {
  Node n(hil::canopen::test::make_test_od(kId), NodeConfig{kId, 16});
  n.boot(0);
  (void)n.raise_emcy(0x4000, emcy::kRegTemperature, {}, 0);
  (void)n.on_frame(encode_nmt(NmtCommand::reset_communication, kId), 1);
  EXPECT_EQ(n.od().get<uint8_t>(0x1001, 0), 0x09);
}
