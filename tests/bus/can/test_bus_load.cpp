// Wire length of classic CAN frames, arbitration priority and the load accumulator
// (bus/can/bus_load.hpp), against independent truths: the published worst-case figures
// (can-utils CFL_WORSTCASE: 55 + 10n / 80 + 10n bits) and an arbitration field spelt out bit by
// bit in transmission order.

#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "bus/can/bus_load.hpp"
#include "bus/can/frame.hpp"

namespace hil::can {
namespace {

// --- frame length ----------------------------------------------------------------------------

static_assert(frame_bits(false, 0) == 55);
static_assert(frame_bits(false, 8) == 135);
static_assert(frame_bits(true, 0) == 80);
static_assert(frame_bits(true, 8) == 160);

struct BitsCase {
  bool extended;
  std::size_t dlc;
  std::uint32_t bits;  // can-utils canframelen.h, CFL_WORSTCASE
};

class FrameBits : public ::testing::TestWithParam<BitsCase> {};

TEST_P(FrameBits, MatchesPublishedWorstCase) {
  const BitsCase c = GetParam();
  EXPECT_EQ(frame_bits(c.extended, c.dlc), c.bits);
  // The standard formula written out, as a second spelling of the same truth.
  const std::uint32_t n = static_cast<std::uint32_t>(c.dlc);
  const std::uint32_t literal =
      c.extended ? 8 * n + 67 + (54 + 8 * n - 1) / 4 : 8 * n + 47 + (34 + 8 * n - 1) / 4;
  EXPECT_EQ(frame_bits(c.extended, c.dlc), literal);
}

std::vector<BitsCase> bits_cases() {
  std::vector<BitsCase> v;
  for (std::uint32_t n = 0; n <= 8; ++n) {
    v.push_back({false, n, 55 + 10 * n});
    v.push_back({true, n, 80 + 10 * n});
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(AllDlc, FrameBits, ::testing::ValuesIn(bits_cases()));

TEST(FrameBitsOfFrame, DataRemoteAndErrorFrames) {
  EXPECT_EQ(frame_bits(make_frame(0x123, {0xCA, 0xFE})), 75u);
  EXPECT_EQ(frame_bits(make_frame(CAN_EFF_FLAG | 0x1234567, {1, 2, 3, 4, 5, 6, 7, 8})), 160u);
  can_frame rtr = make_frame(CAN_RTR_FLAG | 0x123, {});
  rtr.can_dlc = 4;  // a remote frame asks for 4 bytes but carries none
  EXPECT_EQ(frame_bits(rtr), 55u);
  rtr.can_id |= CAN_EFF_FLAG;
  EXPECT_EQ(frame_bits(rtr), 80u);
  EXPECT_EQ(frame_bits(make_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0})), 0u);
  can_frame big = make_frame(0x10, {});
  big.can_dlc = 15;  // not a valid classic frame; counted as the longest one
  EXPECT_EQ(frame_bits(big), 135u);
}

TEST(FrameTime, AtSeveralBitRates) {
  const can_frame eight = make_frame(0x211, {1, 2, 3, 4, 5, 6, 7, 8});
  EXPECT_EQ(frame_time_ns(eight, 1'000'000), 135'000);
  EXPECT_EQ(frame_time_ns(eight, 500'000), 270'000);
  EXPECT_EQ(frame_time_ns(make_frame(0x080, {1}), 1'000'000), 65'000);
  EXPECT_EQ(frame_time_ns(make_frame(0x080, {}), 125'000), 440'000);
  EXPECT_EQ(bits_time_ns(1, 3), 333'333'334);  // rounded up to whole ns
  EXPECT_EQ(bits_time_ns(0, 1'000'000), 0);
}

// --- arbitration -----------------------------------------------------------------------------

// The arbitration field as transmitted, '0' dominant: 11-bit frames send ID[10:0], RTR, IDE=0;
// 29-bit frames send ID[28:18], SRR=1, IDE=1, ID[17:0], RTR. On the wire the first differing
// bit decides and dominant wins; a standard frame's arbitration ends at its IDE, which is where
// it always differs from an extended frame with the same base identifier.
std::string arbitration_bits(const can_frame& f) {
  std::string s;
  auto put = [&](std::uint32_t v, int width) {
    for (int i = width - 1; i >= 0; --i) s += ((v >> i) & 1U) != 0 ? '1' : '0';
  };
  const bool rtr = (f.can_id & CAN_RTR_FLAG) != 0;
  if ((f.can_id & CAN_EFF_FLAG) == 0) {
    put(f.can_id & CAN_SFF_MASK, 11);
    put(rtr ? 1 : 0, 1);
    put(0, 1);
  } else {
    const std::uint32_t id = f.can_id & CAN_EFF_MASK;
    put(id >> 18, 11);
    put(1, 1);
    put(1, 1);
    put(id & 0x3FFFF, 18);
    put(rtr ? 1 : 0, 1);
  }
  return s;
}

// Winner by the bus rule: compare up to the shorter field; a tie there means a standard frame
// against an extended one whose fields are equal so far, which cannot happen (IDE differs).
bool wins(const can_frame& a, const can_frame& b) {
  const std::string x = arbitration_bits(a);
  const std::string y = arbitration_bits(b);
  const std::size_t n = std::min(x.size(), y.size());
  return x.compare(0, n, y, 0, n) < 0;
}

TEST(Arbitration, NamedCases) {
  auto key = [](canid_t id) { return arbitration_key(make_frame(id, {})); };
  EXPECT_LT(key(0x080), key(0x191));  // SYNC beats the PDOs
  EXPECT_LT(key(0x191), key(0x192));
  EXPECT_LT(key(0x192), key(0x211));
  EXPECT_LT(key(0x100), key(CAN_EFF_FLAG | (0x100u << 18)));            // IDE: standard first
  EXPECT_LT(key(CAN_EFF_FLAG | (0x0FFu << 18) | 0x3FFFF), key(0x100));  // base id first
  EXPECT_LT(key(0x123), key(CAN_RTR_FLAG | 0x123));                     // data beats remote
  EXPECT_LT(key(CAN_EFF_FLAG | 0x1), key(CAN_EFF_FLAG | 0x2));
  EXPECT_LT(key(CAN_EFF_FLAG | 0x5), key(CAN_EFF_FLAG | CAN_RTR_FLAG | 0x5));
  // SRR is recessive: a standard remote frame beats an extended frame with the same base id.
  EXPECT_LT(key(CAN_RTR_FLAG | 0x100), key(CAN_EFF_FLAG | (0x100u << 18)));
}

TEST(Arbitration, KeyOrderIsTheBusOrderForRandomFrames) {
  std::mt19937 rng(20240611);  // fixed seed
  std::uniform_int_distribution<std::uint32_t> sff(0, CAN_SFF_MASK);
  std::uniform_int_distribution<std::uint32_t> eff(0, CAN_EFF_MASK);
  std::uniform_int_distribution<int> kind(0, 3);
  std::vector<can_frame> frames;
  for (int i = 0; i < 400; ++i) {
    const int k = kind(rng);
    canid_t id = (k & 1) != 0 ? (CAN_EFF_FLAG | eff(rng)) : sff(rng);
    if ((k & 2) != 0) id |= CAN_RTR_FLAG;
    frames.push_back(make_frame(id, {}));
  }
  // A few near collisions: same base identifier, standard against extended.
  for (std::uint32_t base : {0x000u, 0x080u, 0x7FFu}) {
    frames.push_back(make_frame(base, {}));
    frames.push_back(make_frame(CAN_RTR_FLAG | base, {}));
    frames.push_back(make_frame(CAN_EFF_FLAG | (base << 18), {}));
    frames.push_back(make_frame(CAN_EFF_FLAG | (base << 18) | 0x3FFFF, {}));
  }
  for (const can_frame& a : frames) {
    for (const can_frame& b : frames) {
      if (arbitration_bits(a) == arbitration_bits(b)) continue;
      ASSERT_EQ(arbitration_key(a) < arbitration_key(b), wins(a, b))
          << frame_to_string(a) << " vs " << frame_to_string(b);
    }
  }
}

// --- load ------------------------------------------------------------------------------------

TEST(BusLoadMeter, CountsBusyTimeSpanAndAverage) {
  BusLoadMeter m(1'000'000, 1'000'000);  // 1 Mbit/s, 1 ms windows
  EXPECT_EQ(m.frames(), 0u);
  EXPECT_EQ(m.average_load(), 0.0);
  EXPECT_EQ(m.span_ns(), 0);
  const can_frame pdo = make_frame(0x191, {1, 2, 3, 4, 5, 6, 7, 8});  // 135 us
  const can_frame sync = make_frame(0x080, {1});                      // 65 us
  EXPECT_EQ(m.add(sync, 10'000'000), 65'000);
  EXPECT_EQ(m.add(pdo, 10'065'000), 135'000);
  EXPECT_EQ(m.add(pdo, 10'200'000), 135'000);
  EXPECT_EQ(m.frames(), 3u);
  EXPECT_EQ(m.bits(), 65u + 135u + 135u);
  EXPECT_EQ(m.busy_ns(), 335'000);
  EXPECT_EQ(m.span_ns(), 335'000);  // back to back
  EXPECT_DOUBLE_EQ(m.average_load(), 1.0);
  // 10 ms later, one more frame: the span grows, the average falls.
  (void)m.add(sync, 20'335'000 - 65'000);
  EXPECT_EQ(m.span_ns(), 10'335'000);
  EXPECT_DOUBLE_EQ(m.average_load(), 400'000.0 / 10'335'000.0);
  EXPECT_DOUBLE_EQ(m.load_over(100'000'000), 400'000.0 / 100'000'000.0);
  EXPECT_EQ(m.load_over(0), 0.0);
}

TEST(BusLoadMeter, PeakWindowLoad) {
  BusLoadMeter m(1'000'000, 1'000'000);
  const can_frame pdo = make_frame(0x191, {1, 2, 3, 4, 5, 6, 7, 8});  // 135 us
  for (int i = 0; i < 4; ++i) (void)m.add(pdo, i * 135'000);          // window 0: 540 us
  (void)m.add(pdo, 5'000'000);                                        // window 5: 135 us
  EXPECT_DOUBLE_EQ(m.peak_window_load(), 0.54);
  for (int i = 1; i < 6; ++i) (void)m.add(pdo, 5'000'000 + i * 135'000);  // window 5: 810 us
  EXPECT_DOUBLE_EQ(m.peak_window_load(), 0.81);  // the current window counts too
  (void)m.add(pdo, 9'000'000);
  EXPECT_DOUBLE_EQ(m.peak_window_load(), 0.81);
}

TEST(BusLoadMeter, ErrorFramesAndOverloadAndBitRate) {
  BusLoadMeter m(500'000);
  EXPECT_EQ(m.bitrate(), 500'000u);
  EXPECT_EQ(m.add(make_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, {0, 0, 0, 0, 0, 0, 0, 0}), 0), 0);
  EXPECT_EQ(m.frames(), 0u);
  // Frames that overlap in time (a compressed or impossible schedule) still add their wire time:
  // load over the elapsed time then exceeds 1.
  for (int i = 0; i < 10; ++i) (void)m.add(make_frame(0x100, {}), 0);  // 110 us each
  EXPECT_EQ(m.busy_ns(), 1'100'000);
  EXPECT_DOUBLE_EQ(m.load_over(550'000), 2.0);
  EXPECT_EQ(BusLoadMeter(0).bitrate(), kDefaultBitrate);  // 0 is not a bit rate
}

}  // namespace
}  // namespace hil::can
