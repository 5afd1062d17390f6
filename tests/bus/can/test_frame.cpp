// Frame text round trips, parse errors, validity, and filter_match() against the kernel's
// documented CAN_RAW_FILTER semantics (Documentation/networking/can.rst, net/can/af_can.c).

#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "bus/can/frame.hpp"

namespace hil::can {
namespace {

TEST(FrameText, PrintsCandumpSyntax) {
  EXPECT_EQ(frame_to_string(make_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF})), "123#DEADBEEF");
  EXPECT_EQ(frame_to_string(make_frame(0x7, {})), "007#");
  EXPECT_EQ(frame_to_string(make_frame(0x123 | CAN_RTR_FLAG, {})), "123#R");
  can_frame rtr3 = make_frame(0x123 | CAN_RTR_FLAG, {});
  rtr3.can_dlc = 3;
  EXPECT_EQ(frame_to_string(rtr3), "123#R3");
  EXPECT_EQ(frame_to_string(make_frame(0x123 | CAN_EFF_FLAG, {0x01})), "00000123#01");
  EXPECT_EQ(frame_to_string(make_frame(0x1ABCDEF0 | CAN_EFF_FLAG, {0, 1, 2, 3, 4, 5, 6, 7})),
            "1ABCDEF0#0001020304050607");
  EXPECT_EQ(frame_to_string(make_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0})),
            "20000040#0000000000000000");
}

TEST(FrameText, RoundTripsCanonicalText) {
  for (const char* text : {"123#DEADBEEF", "000#", "7FF#0011223344556677", "123#R", "123#R8",
                           "00000000#", "1FFFFFFF#AA", "12345678#R", "20000004#0000080000000000"}) {
    EXPECT_EQ(frame_to_string(parse_frame(text)), text);
  }
}

TEST(FrameText, ParsesCansendVariants) {
  const can_frame f = parse_frame("1ab#de.ad.be.ef");
  EXPECT_EQ(f.can_id, 0x1ABu);
  ASSERT_EQ(f.can_dlc, 4);
  EXPECT_EQ(f.data[0], 0xDE);
  EXPECT_EQ(f.data[3], 0xEF);
  EXPECT_EQ(parse_frame("00000123#").can_id, 0x123u | CAN_EFF_FLAG);
  EXPECT_EQ(parse_frame("123#r").can_id, 0x123u | CAN_RTR_FLAG);
  EXPECT_EQ(parse_frame("20000001#").can_id, CAN_ERR_FLAG | CAN_ERR_TX_TIMEOUT);
}

TEST(FrameText, RejectsMalformedTextWithReason) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "missing '#'"},
      {"123", "missing '#'"},
      {"12#00", "3 (standard) or 8 (extended)"},
      {"1234#00", "3 (standard) or 8 (extended)"},
      {"1G3#00", "invalid hex digit in identifier"},
      {"800#00", "exceeds 0x7FF"},
      {"40000000#", "exceeds 0x1FFFFFFF"},
      {"60000000#", "bits 30/31"},
      {"20000000#R", "error frames cannot be RTR"},
      {"123#0", "pairs of hex digits"},
      {"123#0.1", "pairs of hex digits"},
      {"123#GG", "invalid hex digit in data"},
      {"123#001122334455667788", "more than 8 data bytes"},
      {"123#R9", "digit 0..8"},
      {"123#RX", "digit 0..8"},
      {"123#R12", "after RTR"},
  };
  for (const auto& [text, why] : cases) {
    std::string reason;
    EXPECT_FALSE(try_parse_frame(text, &reason).has_value()) << text;
    EXPECT_NE(reason.find(why), std::string::npos) << text << " -> " << reason;
    try {
      (void)parse_frame(text);
      ADD_FAILURE() << "no exception for " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + text + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(Frame, MakeFrameChecksPayloadSize) {
  const std::array<std::uint8_t, 9> nine{};
  EXPECT_THROW((void)make_frame(0x1, nine), std::invalid_argument);
  const can_frame f = make_frame(0x42, {1, 2, 3});
  EXPECT_EQ(f.can_dlc, 3);
  EXPECT_EQ(f.data[2], 3);
  EXPECT_EQ(f.data[3], 0);
}

TEST(Frame, ValidityOfClassicFrames) {
  EXPECT_TRUE(frame_valid(make_frame(0x7FF, {})));
  EXPECT_TRUE(frame_valid(make_frame(0x800 | CAN_EFF_FLAG, {})));
  EXPECT_TRUE(frame_valid(make_frame(CAN_EFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG, {})));
  EXPECT_FALSE(frame_valid(make_frame(0x800, {})));
  EXPECT_FALSE(frame_valid(make_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {})));
  can_frame f = make_frame(0x1, {});
  f.can_dlc = 9;
  EXPECT_EQ(frame_defect(f), "dlc exceeds 8");
}

// --- filter_match ---------------------------------------------------------------------------

bool match(const can_frame& f, std::initializer_list<can_filter> filters) {
  return filter_match(f, std::span<const can_filter>(filters.begin(), filters.size()));
}

const can_frame kSff123 = make_frame(0x123, {1});
const can_frame kSff124 = make_frame(0x124, {1});
const can_frame kEff123 = make_frame(0x123 | CAN_EFF_FLAG, {1});
const can_frame kRtr123 = make_frame(0x123 | CAN_RTR_FLAG, {});
const can_frame kErrBusOff = make_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0});

TEST(FilterMatch, EmptyListAcceptsNothingDefaultAcceptsAllDataFrames) {
  EXPECT_FALSE(filter_match(kSff123, {}));
  for (const can_frame& f : {kSff123, kEff123, kRtr123}) EXPECT_TRUE(match(f, {{0, 0}}));
  EXPECT_FALSE(match(kErrBusOff, {{0, 0}}));  // error frames only via error filters
}

TEST(FilterMatch, MaskWithoutEffFlagMatchesStandardAndExtended) {
  // can.rst: "<received_can_id> & mask == can_id & mask"; flags take part only if in the mask.
  EXPECT_TRUE(match(kSff123, {{0x123, CAN_SFF_MASK}}));
  EXPECT_TRUE(match(kEff123, {{0x123, CAN_SFF_MASK}}));
  EXPECT_TRUE(match(kRtr123, {{0x123, CAN_SFF_MASK}}));
  EXPECT_FALSE(match(kSff124, {{0x123, CAN_SFF_MASK}}));
}

TEST(FilterMatch, EffAndRtrFlagsInMaskSelectFrameKinds) {
  const canid_t exact = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  EXPECT_TRUE(match(kSff123, {{0x123, exact}}));
  EXPECT_FALSE(match(kEff123, {{0x123, exact}}));
  EXPECT_FALSE(match(kRtr123, {{0x123, exact}}));
  EXPECT_TRUE(match(kRtr123, {{0x123 | CAN_RTR_FLAG, CAN_SFF_MASK | CAN_RTR_FLAG}}));
  EXPECT_FALSE(match(kSff123, {{0x123 | CAN_RTR_FLAG, CAN_SFF_MASK | CAN_RTR_FLAG}}));
  EXPECT_TRUE(match(kEff123, {{0x123 | CAN_EFF_FLAG, CAN_EFF_MASK | CAN_EFF_FLAG}}));
  EXPECT_FALSE(match(kSff123, {{0x123 | CAN_EFF_FLAG, CAN_EFF_MASK | CAN_EFF_FLAG}}));
}

TEST(FilterMatch, SffOnlyFilterMaskIsReduced) {
  // af_can.c: EFF flag in mask but not in id -> mask &= CAN_SFF_MASK | EFF | RTR, so identifier
  // bits above the 11 standard ones are ignored; RTR matters only if it was in the mask.
  const can_filter f{0x1123, CAN_EFF_MASK | CAN_EFF_FLAG};
  EXPECT_TRUE(match(kSff123, {f}));
  EXPECT_TRUE(match(kRtr123, {f}));
  EXPECT_FALSE(match(kEff123, {f}));
  const can_filter data_only{0x1123, CAN_EFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
  EXPECT_TRUE(match(kSff123, {data_only}));
  EXPECT_FALSE(match(kRtr123, {data_only}));
}

TEST(FilterMatch, RangeMaskAndSeveralFilters) {
  for (canid_t id = 0x100; id < 0x140; ++id) {
    EXPECT_EQ(match(make_frame(id, {}), {{0x120, 0x7F0}}), id >= 0x120 && id <= 0x12F) << id;
  }
  EXPECT_TRUE(match(kSff124, {{0x200, CAN_SFF_MASK}, {0x124, CAN_SFF_MASK}}));
  EXPECT_FALSE(match(kSff124, {{0x200, CAN_SFF_MASK}, {0x123, CAN_SFF_MASK}}));
}

TEST(FilterMatch, InvertedFilter) {
  const can_filter not123{0x123 | CAN_INV_FILTER, CAN_SFF_MASK};
  EXPECT_FALSE(match(kSff123, {not123}));
  EXPECT_TRUE(match(kSff124, {not123}));
  EXPECT_FALSE(match(kEff123, {not123}));  // same 11 low bits, EFF not in mask
  EXPECT_FALSE(match(kErrBusOff, {not123}));
  // Two inverted filters OR together, as in the kernel: everything passes one of them.
  EXPECT_TRUE(match(kSff123, {not123, {0x124 | CAN_INV_FILTER, CAN_SFF_MASK}}));
}

TEST(FilterMatch, ErrorFlagInMaskMakesAnErrorFrameFilter) {
  EXPECT_TRUE(match(kErrBusOff, {{0, CAN_ERR_FLAG | CAN_ERR_BUSOFF}}));
  EXPECT_FALSE(match(kErrBusOff, {{0, CAN_ERR_FLAG | CAN_ERR_CRTL}}));
  EXPECT_FALSE(match(kSff123, {{0, CAN_ERR_FLAG | CAN_ERR_MASK}}));
}

TEST(FilterMatch, ErrorMask) {
  EXPECT_TRUE(error_mask_match(kErrBusOff, CAN_ERR_BUSOFF | CAN_ERR_CRTL));
  EXPECT_FALSE(error_mask_match(kErrBusOff, CAN_ERR_CRTL));
  EXPECT_FALSE(error_mask_match(kErrBusOff, 0));
  EXPECT_FALSE(error_mask_match(kSff123, CAN_ERR_MASK));
}

}  // namespace
}  // namespace hil::can
