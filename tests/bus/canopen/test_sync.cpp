// SYNC: frames, producer schedule and counter, a Node producing SYNC (0x1005 bit 30), the
// SYNC length check against 0x1019, and 0x1019's write rules.
#include <gtest/gtest.h>

#include "bus/canopen/node.hpp"
#include "bus/canopen/sync.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"

using namespace hil::canopen;
using hil::canopen::test::drain;
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;

namespace {
constexpr int64_t kMs = 1'000'000;
}

TEST(Sync, FramesWithAndWithoutCounter) {
  EXPECT_TRUE(FrameIs(encode_sync(0x80, 0), 0x080, {}));
  EXPECT_TRUE(FrameIs(encode_sync(0x80, 7), 0x080, {0x07}));
  EXPECT_EQ(decode_sync(F(0x080, {}), 0x80), uint8_t{0});
  EXPECT_EQ(decode_sync(F(0x080, {240}), 0x80), uint8_t{240});
  EXPECT_FALSE(decode_sync(F(0x080, {0}), 0x80));
  EXPECT_FALSE(decode_sync(F(0x080, {241}), 0x80));
  EXPECT_FALSE(decode_sync(F(0x080, {1, 2}), 0x80));
  EXPECT_FALSE(decode_sync(F(0x081, {}), 0x80));
  EXPECT_TRUE(decode_sync(F(0x081, {}), 0x40000081));  // generation bit is not part of the id
}

TEST(Sync, ProducerPeriodAndCounterOverflow) {
  SyncProducer p;
  FrameQueue out(32);
  p.configure(0x80, 10'000, 3);  // 10 ms, counter 1..3
  p.start(0);
  EXPECT_FALSE(p.on_tick(9 * kMs, out));
  for (int k = 1; k <= 5; ++k) EXPECT_TRUE(p.on_tick(k * 10 * kMs, out));
  const auto f = drain(out);
  ASSERT_EQ(f.size(), 5u);
  const uint8_t want[5] = {1, 2, 3, 1, 2};
  for (int i = 0; i < 5; ++i)
    EXPECT_TRUE(FrameIs(f[static_cast<std::size_t>(i)], 0x080, {want[i]}));
  EXPECT_EQ(p.produced(), 5u);
  EXPECT_TRUE(p.on_tick(95 * kMs, out));  // 60 was due; 70, 80, 90 are skipped
  EXPECT_EQ(p.missed(), 3u);
  EXPECT_FALSE(p.on_tick(104 * kMs, out));
  EXPECT_TRUE(p.on_tick(105 * kMs, out));
}

TEST(Sync, ProduceOnDemandWithoutCounter) {
  SyncProducer p;
  FrameQueue out(4);
  p.configure(0x80, 0, 0);
  p.produce(out);
  p.produce(out);
  EXPECT_TRUE(FrameIs(out[0], 0x080, {}));
  EXPECT_EQ(p.last_counter(), 0);
  p.start(0);
  EXPECT_FALSE(p.on_tick(1'000 * kMs, out));  // no period: only on demand
}

namespace {
struct SyncCount : NodeApplication {
  std::vector<uint8_t> counters;
  void on_sync(uint8_t c, int64_t) noexcept override { counters.push_back(c); }
};
}  // namespace

TEST(NodeSync, NodeProducesSyncWhenGenerationBitSet) {
  SyncCount app;
  Node n(hil::canopen::test::make_test_od(5), NodeConfig{5, 32}, &app);
  n.boot(0);
  drain(n.tx());
  // 0x1019 = 2 first (allowed while the period is 0), then period 20 ms, then bit 30.
  (void)n.on_frame(F(0x605, {0x2F, 0x19, 0x10, 0x00, 0x02, 0, 0, 0}), 0);
  (void)n.on_frame(F(0x605, {0x23, 0x06, 0x10, 0x00, 0x20, 0x4E, 0x00, 0x00}), 0);
  (void)n.on_frame(F(0x605, {0x23, 0x05, 0x10, 0x00, 0x80, 0x00, 0x00, 0x40}), 0);
  EXPECT_EQ(drain(n.tx()).size(), 3u);
  n.on_tick(1 * kMs);  // starts the schedule
  n.on_tick(21 * kMs);
  n.on_tick(41 * kMs);
  n.on_tick(61 * kMs);
  const auto f = drain(n.tx());
  ASSERT_EQ(f.size(), 3u);
  EXPECT_TRUE(FrameIs(f[0], 0x080, {1}));
  EXPECT_TRUE(FrameIs(f[1], 0x080, {2}));
  EXPECT_TRUE(FrameIs(f[2], 0x080, {1}));
  EXPECT_EQ(app.counters, (std::vector<uint8_t>{1, 2, 1}));  // own SYNC processed locally
  // 0x1019 cannot change while the period is not 0.
  (void)n.on_frame(F(0x605, {0x2F, 0x19, 0x10, 0x00, 0x05, 0, 0, 0}), 70 * kMs);
  auto out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x585, {0x80, 0x19, 0x10, 0x00, 0x22, 0x00, 0x00, 0x08}));
  // Changing the SYNC id while generating is refused.
  (void)n.on_frame(F(0x605, {0x23, 0x05, 0x10, 0x00, 0x81, 0x00, 0x00, 0x40}), 70 * kMs);
  out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x585, {0x80, 0x05, 0x10, 0x00, 0x30, 0x00, 0x09, 0x06}));
}

TEST(NodeSync, LengthNotMatching1019RaisesEmcy8240) {
  SyncCount app;
  Node n(hil::canopen::test::make_test_od(5), NodeConfig{5, 32}, &app);
  n.boot(0);
  drain(n.tx());
  EXPECT_EQ(n.on_frame(F(0x080, {0x03}), 0), RxResult::rejected);  // 0x1019 = 0: expects dlc 0
  auto out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x085, {0x40, 0x82, 0x11, 0x01, 0, 0, 0, 0}));
  EXPECT_TRUE(app.counters.empty());
  EXPECT_EQ(n.counters().sync_length_errors, 1u);
  EXPECT_EQ(n.on_frame(F(0x080, {}), 0), RxResult::handled);
  out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);  // error reset on the next good SYNC
  EXPECT_TRUE(FrameIs(out[0], 0x085, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0}));
  EXPECT_EQ(app.counters, (std::vector<uint8_t>{0}));
  // Reserved overflow values.
  (void)n.on_frame(F(0x605, {0x2F, 0x19, 0x10, 0x00, 0x01, 0, 0, 0}), 0);
  out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].data[0], 0x80);
  EXPECT_TRUE(FrameIs(out[0], 0x585, {0x80, 0x19, 0x10, 0x00, 0x30, 0x00, 0x09, 0x06}));
}
