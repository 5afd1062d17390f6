// SDO server and client: frame-exact expedited and segmented transfers (CiA 301 §7.2.4.3),
// every abort path, malformed frames, timeouts, and client against server over a loopback.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "bus/canopen/node.hpp"
#include "bus/canopen/sdo.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"

using namespace hil::canopen;
using hil::canopen::test::abort_frame;
using hil::canopen::test::drain;
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;

namespace {

constexpr uint8_t kId = 5;
constexpr uint32_t kRx = 0x605;
constexpr uint32_t kTx = 0x585;
constexpr int64_t kMs = 1'000'000;

class SdoServerTest : public ::testing::Test {
 protected:
  SdoServerTest() : od(hil::canopen::test::make_test_od(kId)), server(od, kId), out(16) {}
  /// Pushes a request and returns the single response (fails when there is not exactly one).
  can_frame exchange(const can_frame& req, int64_t t = 0) {
    EXPECT_EQ(server.on_frame(req, t, out), RxResult::handled);
    auto v = drain(out);
    EXPECT_EQ(v.size(), 1u);
    return v.empty() ? can_frame{} : v[0];
  }
  ObjectDictionary od;
  SdoServer server;
  FrameQueue out;
};

}  // namespace

TEST_F(SdoServerTest, ExpeditedDownloadFourBytes) {
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x23, 0x01, 0x20, 0x00, 0x78, 0x56, 0x34, 0x12})), kTx,
                      {0x60, 0x01, 0x20, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(od.get<int32_t>(0x2001, 0), 0x12345678);
}

TEST_F(SdoServerTest, ExpeditedDownloadBySizeAndWithoutSize) {
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x2B, 0x02, 0x20, 0x00, 0xFB, 0xFF, 0, 0})), kTx,
                      {0x60, 0x02, 0x20, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(od.get<int16_t>(0x2002, 0), -5);
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x2F, 0x00, 0x20, 0x00, 0x2A, 0, 0, 0})), kTx,
                      {0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(od.get<uint8_t>(0x2000, 0), 42);
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x27, 0x04, 0x20, 0x00, 'a', 'b', 'c', 0})), kTx,
                      {0x60, 0x04, 0x20, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(od.find(0x2004, 0)->size(), 3u);
  // 0x22: size not indicated, the object's size is taken.
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x22, 0x00, 0x20, 0x00, 0x07, 0xEE, 0xEE, 0xEE})), kTx,
                      {0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(od.get<uint8_t>(0x2000, 0), 7);
}

TEST_F(SdoServerTest, ExpeditedUploadCommandBySize) {
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x40, 0x03, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x43, 0x03, 0x20, 0x00, 0x04, 0x03, 0x02, 0x01}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x40, 0x09, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x4B, 0x09, 0x20, 0x00, 0xFE, 0xFF, 0x00, 0x00}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x40, 0x0B, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x4F, 0x0B, 0x20, 0x00, 0x02, 0x00, 0x00, 0x00}));  // array sub0
  ASSERT_EQ(od.write(0x2004, 0, std::vector<uint8_t>{'x', 'y', 'z'}, WriteOrigin::local),
            AbortCode::none);
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x40, 0x04, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x47, 0x04, 0x20, 0x00, 'x', 'y', 'z', 0x00}));
}

TEST_F(SdoServerTest, SegmentedUploadWithToggleAndLastSegment) {
  // "hello world!" = 12 bytes: initiate with size, 7 bytes, then 5 bytes (n = 2 unused, c = 1).
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x40, 0x04, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x41, 0x04, 0x20, 0x00, 0x0C, 0x00, 0x00, 0x00}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x60, 0, 0, 0, 0, 0, 0, 0})), kTx,
                      {0x00, 'h', 'e', 'l', 'l', 'o', ' ', 'w'}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x70, 0, 0, 0, 0, 0, 0, 0})), kTx,
                      {0x15, 'o', 'r', 'l', 'd', '!', 0x00, 0x00}));
  EXPECT_FALSE(server.busy());
  EXPECT_EQ(server.counters().uploads, 1u);
}

TEST_F(SdoServerTest, SegmentedUploadEdgeSizes) {
  ASSERT_EQ(od.write(0x2004, 0, std::vector<uint8_t>{'a', 'b', 'c', 'd', 'e', 'f', 'g'},
                     WriteOrigin::local),
            AbortCode::none);
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x40, 0x04, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x41, 0x04, 0x20, 0x00, 0x07, 0x00, 0x00, 0x00}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x60, 0, 0, 0, 0, 0, 0, 0})), kTx,
                      {0x01, 'a', 'b', 'c', 'd', 'e', 'f', 'g'}));  // n = 0, c = 1
  ASSERT_EQ(od.write(0x2004, 0, std::span<const uint8_t>{}, WriteOrigin::local), AbortCode::none);
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x40, 0x04, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x41, 0x04, 0x20, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x60, 0, 0, 0, 0, 0, 0, 0})), kTx,
                      {0x0F, 0, 0, 0, 0, 0, 0, 0}));  // empty: n = 7, c = 1
}

TEST_F(SdoServerTest, SegmentedDownloadWithSize) {
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x21, 0x04, 0x20, 0x00, 0x0A, 0x00, 0x00, 0x00})), kTx,
                      {0x60, 0x04, 0x20, 0x00, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x00, 'a', 'b', 'c', 'd', 'e', 'f', 'g'})), kTx,
                      {0x20, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(od.find(0x2004, 0)->size(), 12u);  // not committed before the last segment
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x19, 'h', 'i', 'j', 0, 0, 0, 0})), kTx,
                      {0x30, 0, 0, 0, 0, 0, 0, 0}));
  const auto v = od.find(0x2004, 0)->value();
  EXPECT_EQ(std::string(v.begin(), v.end()), "abcdefghij");
}

TEST_F(SdoServerTest, SegmentedDownloadWithoutSizeAndFullLastSegment) {
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x20, 0x04, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x60, 0x04, 0x20, 0x00, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x00, '1', '2', '3', '4', '5', '6', '7'})), kTx,
                      {0x20, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x11, '8', '9', 'A', 'B', 'C', 'D', 'E'})), kTx,
                      {0x30, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(od.find(0x2004, 0)->size(), 14u);
}

TEST_F(SdoServerTest, SegmentedDownloadOfAFixedSizeObject) {
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x21, 0x01, 0x20, 0x00, 0x04, 0, 0, 0})), kTx,
                      {0x60, 0x01, 0x20, 0x00, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x07, 0xEF, 0xBE, 0xAD, 0xDE, 0, 0, 0})), kTx,
                      {0x20, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(od.get<uint32_t>(0x2001, 0), 0xDEADBEEFu);
}

// --- Abort paths --------------------------------------------------------------------------

TEST_F(SdoServerTest, AbortToggleBitNotAlternated) {
  exchange(F(kRx, {0x21, 0x04, 0x20, 0x00, 0x0A, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x10, 'a', 'b', 'c', 'd', 'e', 'f', 'g'})), kTx,
                      {0x80, 0x04, 0x20, 0x00, 0x00, 0x00, 0x03, 0x05}));
  EXPECT_FALSE(server.busy());
  // Upload side.
  exchange(F(kRx, {0x40, 0x04, 0x20, 0x00, 0, 0, 0, 0}));
  exchange(F(kRx, {0x60, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x60, 0, 0, 0, 0, 0, 0, 0})), kTx,
                      {0x80, 0x04, 0x20, 0x00, 0x00, 0x00, 0x03, 0x05}));
}

TEST_F(SdoServerTest, AbortTimeoutDuringSegmentedTransfer) {
  exchange(F(kRx, {0x21, 0x04, 0x20, 0x00, 0x0A, 0, 0, 0}), 0);
  server.on_tick(1000 * kMs, out);  // exactly the timeout: still waiting
  EXPECT_TRUE(out.empty());
  server.on_tick(1001 * kMs, out);
  auto v = drain(out);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_TRUE(FrameIs(v[0], kTx, {0x80, 0x04, 0x20, 0x00, 0x00, 0x00, 0x04, 0x05}));
  EXPECT_EQ(server.counters().timeouts, 1u);
  server.on_tick(5000 * kMs, out);  // idle: nothing
  EXPECT_TRUE(out.empty());
}

TEST_F(SdoServerTest, AbortInvalidCommandSpecifier) {
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0xE0, 0x00, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x80, 0x00, 0x20, 0x00, 0x01, 0x00, 0x04, 0x05}));  // cs 7
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0xC2, 0x04, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x80, 0x04, 0x20, 0x00, 0x01, 0x00, 0x04, 0x05}));  // block download
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0xA0, 0x04, 0x20, 0x00, 0, 0, 0, 0})), kTx,
                      {0x80, 0x04, 0x20, 0x00, 0x01, 0x00, 0x04, 0x05}));  // block upload
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x00, 1, 2, 3, 4, 5, 6, 7})), kTx,
                      {0x80, 0x00, 0x00, 0x00, 0x01, 0x00, 0x04, 0x05}));  // segment while idle
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x60, 0, 0, 0, 0, 0, 0, 0})), kTx,
                      {0x80, 0x00, 0x00, 0x00, 0x01, 0x00, 0x04, 0x05}));  // upload segment idle
  exchange(F(kRx, {0x40, 0x04, 0x20, 0x00, 0, 0, 0, 0}));  // segmented upload in progress
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x23, 0x01, 0x20, 0x00, 1, 2, 3, 4})), kTx,
                      {0x80, 0x04, 0x20, 0x00, 0x01, 0x00, 0x04, 0x05}));  // initiate mid-transfer
  exchange(F(kRx, {0x21, 0x04, 0x20, 0x00, 0x0A, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x60, 0, 0, 0, 0, 0, 0, 0})), kTx,
                      {0x80, 0x04, 0x20, 0x00, 0x01, 0x00, 0x04, 0x05}));  // wrong segment kind
}

TEST_F(SdoServerTest, AbortLengthTooHighAndTooLow) {
  // Indicated size beyond the object's capacity (40).
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x21, 0x04, 0x20, 0x00, 0x29, 0, 0, 0})), kTx,
                      {0x80, 0x04, 0x20, 0x00, 0x12, 0x00, 0x07, 0x06}));
  // More data than indicated.
  exchange(F(kRx, {0x21, 0x04, 0x20, 0x00, 0x03, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x00, 1, 2, 3, 4, 5, 6, 7})), kTx,
                      {0x80, 0x04, 0x20, 0x00, 0x12, 0x00, 0x07, 0x06}));
  // Last segment before the indicated size.
  exchange(F(kRx, {0x21, 0x04, 0x20, 0x00, 0x0A, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(exchange(F(kRx, {0x01, 1, 2, 3, 4, 5, 6, 7})), kTx,
                      {0x80, 0x04, 0x20, 0x00, 0x13, 0x00, 0x07, 0x06}));
  // Expedited string longer than capacity cannot happen (4 bytes); segmented without size:
  exchange(F(kRx, {0x20, 0x04, 0x20, 0x00, 0, 0, 0, 0}));
  can_frame last{};
  for (int k = 0; k < 6; ++k) {
    last = exchange(F(kRx, {static_cast<uint8_t>((k & 1) << 4), 1, 2, 3, 4, 5, 6, 7}));
  }
  EXPECT_TRUE(FrameIs(last, kTx, {0x80, 0x04, 0x20, 0x00, 0x12, 0x00, 0x07, 0x06}));  // 42 > 40
  EXPECT_EQ(od.find(0x2004, 0)->size(), 12u);                                         // untouched
}

TEST_F(SdoServerTest, MalformedRequestsGetNoAnswer) {
  can_frame shortf = F(kRx, {0x40, 0x00, 0x10, 0x00, 0, 0, 0});  // dlc 7
  EXPECT_EQ(server.on_frame(shortf, 0, out), RxResult::rejected);
  can_frame rtr = F(kRx, {});
  rtr.can_id |= CAN_RTR_FLAG;
  EXPECT_EQ(server.on_frame(rtr, 0, out), RxResult::rejected);
  EXPECT_EQ(server.on_frame(F(0x606, {0x40, 0, 0x10, 0, 0, 0, 0, 0}), 0, out), RxResult::ignored);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(server.counters().rejected, 2u);
}

TEST_F(SdoServerTest, ClientAbortEndsTransferSilently) {
  exchange(F(kRx, {0x21, 0x04, 0x20, 0x00, 0x0A, 0, 0, 0}));
  EXPECT_EQ(server.on_frame(F(kRx, {0x80, 0x04, 0x20, 0x00, 0x00, 0x00, 0x04, 0x05}), 0, out),
            RxResult::handled);
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(server.busy());
  EXPECT_EQ(server.last_abort(), AbortCode::timeout);
  EXPECT_EQ(server.counters().aborts_received, 1u);
}

// Every single-request abort path through a complete Node (communication-object hooks active).
namespace {

struct AbortCase {
  const char* name;
  std::function<void(Node&)> setup;
  can_frame request;
  uint16_t index;
  uint8_t sub;
  AbortCode code;
};

void sdo_write(Node& n, uint16_t index, uint8_t sub, uint32_t v) {
  uint8_t b[4];
  detail::store_le(b, v);
  const SubObject* s = n.od().find(index, sub);
  ASSERT_NE(s, nullptr);
  ASSERT_EQ(n.od().write(index, sub, std::span<const uint8_t>(b, s->size()), WriteOrigin::sdo),
            AbortCode::none);
}

void disable_rpdo1(Node& n) { sdo_write(n, 0x1400, 1, 0x80000205u); }
void clear_rpdo1_mapping(Node& n) {
  disable_rpdo1(n);
  sdo_write(n, 0x1600, 0, 0);
}

can_frame dl4(uint16_t index, uint8_t sub, uint32_t v) {
  return F(kRx, {0x23, static_cast<uint8_t>(index), static_cast<uint8_t>(index >> 8), sub,
                 static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                 static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)});
}
can_frame dl1(uint16_t index, uint8_t sub, uint8_t v) {
  return F(kRx,
           {0x2F, static_cast<uint8_t>(index), static_cast<uint8_t>(index >> 8), sub, v, 0, 0, 0});
}
can_frame ul(uint16_t index, uint8_t sub) {
  return F(kRx,
           {0x40, static_cast<uint8_t>(index), static_cast<uint8_t>(index >> 8), sub, 0, 0, 0, 0});
}
void none(Node&) {}

std::vector<AbortCase> abort_cases() {
  return {
      {"unsupported_access_mapping_entry_with_count_set", disable_rpdo1, dl4(0x1600, 1, 0x20000008),
       0x1600, 1, AbortCode::unsupported_access},
      {"write_only", none, ul(0x2005, 0), 0x2005, 0, AbortCode::write_only},
      {"read_only", none, dl4(0x2003, 0, 1), 0x2003, 0, AbortCode::read_only},
      {"read_only_const", none, F(kRx, {0x2B, 0x06, 0x20, 0x00, 1, 2, 0, 0}), 0x2006, 0,
       AbortCode::read_only},
      {"no_object", none, ul(0x3000, 0), 0x3000, 0, AbortCode::no_object},
      {"not_mappable", clear_rpdo1_mapping, dl4(0x1600, 1, 0x20070020), 0x1600, 1,
       AbortCode::not_mappable},
      {"not_mappable_ro_into_rpdo", clear_rpdo1_mapping, dl4(0x1600, 1, 0x20030020), 0x1600, 1,
       AbortCode::not_mappable},
      {"not_mappable_wrong_length", clear_rpdo1_mapping, dl4(0x1600, 1, 0x20010010), 0x1600, 1,
       AbortCode::not_mappable},
      {"mapping_object_missing", clear_rpdo1_mapping, dl4(0x1600, 1, 0x30000020), 0x1600, 1,
       AbortCode::no_object},
      {"pdo_length",
       [](Node& n) {
         clear_rpdo1_mapping(n);
         sdo_write(n, 0x1600, 1, 0x20010020);
         sdo_write(n, 0x1600, 2, 0x20010020);
         sdo_write(n, 0x1600, 3, 0x200A0008);
       },
       dl1(0x1600, 0, 3), 0x1600, 0, AbortCode::pdo_length},
      {"length_mismatch", none, F(kRx, {0x2B, 0x07, 0x20, 0x00, 1, 2, 0, 0}), 0x2007, 0,
       AbortCode::length_mismatch},
      {"length_mismatch_segmented_size", none, F(kRx, {0x21, 0x07, 0x20, 0x00, 8, 0, 0, 0}), 0x2007,
       0, AbortCode::length_mismatch},
      {"no_sub", none, ul(0x2000, 1), 0x2000, 1, AbortCode::no_sub},
      {"no_sub_download", none, dl4(0x1018, 5, 1), 0x1018, 5, AbortCode::no_sub},
      {"value_range_limit", none, F(kRx, {0x2B, 0x02, 0x20, 0x00, 0xC8, 0x00, 0, 0}), 0x2002, 0,
       AbortCode::value_range},
      {"value_range_transmission_type", none, dl1(0x1800, 2, 0xFC), 0x1800, 2,
       AbortCode::value_range},
      {"value_range_restricted_cob_id", disable_rpdo1, dl4(0x1400, 1, 0x00000585), 0x1400, 1,
       AbortCode::value_range},
      {"value_range_cob_id_change_while_valid", none, dl4(0x1400, 1, 0x00000206), 0x1400, 1,
       AbortCode::value_range},
      {"value_range_error_history_nonzero", none, dl1(0x1003, 0, 1), 0x1003, 0,
       AbortCode::value_range},
      {"general",
       [](Node& n) {
         n.od().set_write_hook(0x2008, [](const WriteRequest&) { return AbortCode::general; });
       },
       dl4(0x2008, 0, 1), 0x2008, 0, AbortCode::general},
      {"cannot_transfer",
       [](Node& n) {
         n.od().set_write_hook(0x2008,
                               [](const WriteRequest&) { return AbortCode::cannot_transfer; });
       },
       dl4(0x2008, 0, 1), 0x2008, 0, AbortCode::cannot_transfer},
      {"local_control", [](Node& n) { n.set_local_control(true); }, dl1(0x2000, 0, 1), 0x2000, 0,
       AbortCode::local_control},
      {"device_state_mapping_while_pdo_valid", none, dl1(0x1600, 0, 1), 0x1600, 0,
       AbortCode::device_state},
      {"device_state_overflow_while_period_set", [](Node& n) { sdo_write(n, 0x1006, 0, 10000); },
       dl1(0x1019, 0, 4), 0x1019, 0, AbortCode::device_state},
      {"invalid_command", none, F(kRx, {0xE0, 0, 0x20, 0, 0, 0, 0, 0}), 0x2000, 0,
       AbortCode::invalid_command},
  };
}

class SdoAbortPath : public ::testing::TestWithParam<AbortCase> {};

}  // namespace

TEST_P(SdoAbortPath, AnswersWithTheAbortCode) {
  const AbortCase& c = GetParam();
  Node n(hil::canopen::test::make_test_od(kId), NodeConfig{kId, 16}, nullptr);
  n.boot(0);
  drain(n.tx());
  c.setup(n);
  ASSERT_EQ(n.on_frame(c.request, 0), RxResult::handled);
  const auto out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);
  const can_frame want = abort_frame(kId, c.index, c.sub, c.code);
  EXPECT_TRUE(FrameIs(out[0], want.can_id,
                      {want.data[0], want.data[1], want.data[2], want.data[3], want.data[4],
                       want.data[5], want.data[6], want.data[7]}));
  EXPECT_EQ(n.sdo_counters().aborts_sent, 1u);
}

INSTANTIATE_TEST_SUITE_P(Cia301, SdoAbortPath, ::testing::ValuesIn(abort_cases()),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(SdoAbortText, EveryCodeHasItsCia301Text) {
  EXPECT_EQ(abort_text(AbortCode::toggle_bit), "toggle bit not alternated");
  EXPECT_EQ(abort_text(AbortCode::no_object), "object does not exist in the object dictionary");
  EXPECT_EQ(abort_text(static_cast<AbortCode>(0x12345678)), "unknown abort code");
  for (const AbortCode c :
       {AbortCode::timeout, AbortCode::invalid_command, AbortCode::unsupported_access,
        AbortCode::write_only, AbortCode::read_only, AbortCode::not_mappable, AbortCode::pdo_length,
        AbortCode::length_mismatch, AbortCode::length_too_high, AbortCode::length_too_low,
        AbortCode::no_sub, AbortCode::value_range, AbortCode::general, AbortCode::cannot_transfer,
        AbortCode::local_control, AbortCode::device_state}) {
    EXPECT_NE(abort_text(c), "unknown abort code");
  }
}

// --- Client -----------------------------------------------------------------------------------

namespace {

class SdoClientTest : public ::testing::Test {
 protected:
  SdoClientTest()
      : od(hil::canopen::test::make_test_od(kId)),
        server(od, kId),
        client(kId, 64),
        cq(16),
        sq(16) {}
  /// Carries frames both ways until both queues are empty; returns what the client sent.
  std::vector<can_frame> pump(int64_t t = 0) {
    std::vector<can_frame> sent;
    can_frame f{};
    for (int guard = 0; guard < 100 && (!cq.empty() || !sq.empty()); ++guard) {
      while (cq.pop(f)) {
        sent.push_back(f);
        (void)server.on_frame(f, t, sq);
      }
      while (sq.pop(f)) (void)client.on_frame(f, t, cq);
    }
    return sent;
  }
  ObjectDictionary od;
  SdoServer server;
  SdoClient client;
  FrameQueue cq;
  FrameQueue sq;
};

}  // namespace

TEST_F(SdoClientTest, ExpeditedDownloadAndUpload) {
  const uint8_t v[4] = {0x78, 0x56, 0x34, 0x12};
  ASSERT_TRUE(client.start_download(0x2001, 0, v, 0, cq));
  EXPECT_TRUE(client.busy());
  auto sent = pump();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_TRUE(FrameIs(sent[0], kRx, {0x23, 0x01, 0x20, 0x00, 0x78, 0x56, 0x34, 0x12}));
  EXPECT_EQ(client.result().outcome, SdoOutcome::success);
  EXPECT_EQ(od.get<int32_t>(0x2001, 0), 0x12345678);

  const uint8_t s2[2] = {0x9C, 0xFF};
  ASSERT_TRUE(client.start_download(0x2002, 0, s2, 0, cq));
  sent = pump();
  EXPECT_TRUE(FrameIs(sent[0], kRx, {0x2B, 0x02, 0x20, 0x00, 0x9C, 0xFF, 0, 0}));
  EXPECT_EQ(od.get<int16_t>(0x2002, 0), -100);

  ASSERT_TRUE(client.start_upload(0x2003, 0, 0, cq));
  sent = pump();
  EXPECT_TRUE(FrameIs(sent[0], kRx, {0x40, 0x03, 0x20, 0x00, 0, 0, 0, 0}));
  ASSERT_EQ(client.result().outcome, SdoOutcome::success);
  EXPECT_TRUE(client.result().upload);
  EXPECT_EQ(std::vector<uint8_t>(client.data().begin(), client.data().end()),
            (std::vector<uint8_t>{0x04, 0x03, 0x02, 0x01}));
  EXPECT_EQ(client.result().sequence, 3u);
}

TEST_F(SdoClientTest, SegmentedDownloadAndUpload) {
  const std::string text = "abcdefghij";
  ASSERT_TRUE(client.start_download(
      0x2004, 0, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()), 0, cq));
  auto sent = pump();
  ASSERT_EQ(sent.size(), 3u);
  EXPECT_TRUE(FrameIs(sent[0], kRx, {0x21, 0x04, 0x20, 0x00, 0x0A, 0x00, 0x00, 0x00}));
  EXPECT_TRUE(FrameIs(sent[1], kRx, {0x00, 'a', 'b', 'c', 'd', 'e', 'f', 'g'}));
  EXPECT_TRUE(FrameIs(sent[2], kRx, {0x19, 'h', 'i', 'j', 0, 0, 0, 0}));
  EXPECT_EQ(client.result().outcome, SdoOutcome::success);
  EXPECT_EQ(client.result().size, 10u);

  const std::string longer = "0123456789ABCDEFGHIJKLMNOP";  // 26 bytes: 4 segments
  ASSERT_EQ(od.write(0x2004, 0, std::span(reinterpret_cast<const uint8_t*>(longer.data()), 26),
                     WriteOrigin::local),
            AbortCode::none);
  ASSERT_TRUE(client.start_upload(0x2004, 0, 0, cq));
  sent = pump();
  ASSERT_EQ(sent.size(), 5u);
  EXPECT_TRUE(FrameIs(sent[1], kRx, {0x60, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(sent[2], kRx, {0x70, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(sent[3], kRx, {0x60, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(sent[4], kRx, {0x70, 0, 0, 0, 0, 0, 0, 0}));
  ASSERT_EQ(client.result().outcome, SdoOutcome::success);
  EXPECT_EQ(std::string(client.data().begin(), client.data().end()), longer);
}

TEST_F(SdoClientTest, ForcedSegmentedSmallDownload) {
  const uint8_t v[1] = {9};
  ASSERT_TRUE(client.start_download(0x2000, 0, v, 0, cq, true));
  const auto sent = pump();
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_TRUE(FrameIs(sent[0], kRx, {0x21, 0x00, 0x20, 0x00, 0x01, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(sent[1], kRx, {0x0D, 0x09, 0, 0, 0, 0, 0, 0}));  // n = 6, c = 1
  EXPECT_EQ(od.get<uint8_t>(0x2000, 0), 9);
}

TEST_F(SdoClientTest, ServerAbortIsReported) {
  ASSERT_TRUE(client.start_upload(0x3000, 0, 0, cq));
  pump();
  EXPECT_EQ(client.result().outcome, SdoOutcome::server_abort);
  EXPECT_EQ(client.result().code, AbortCode::no_object);
  EXPECT_FALSE(client.busy());
  EXPECT_TRUE(client.data().empty());
}

TEST_F(SdoClientTest, TimeoutSendsAbort) {
  ASSERT_TRUE(client.start_upload(0x2003, 0, 100 * kMs, cq));
  drain(cq);  // the server never sees it
  client.on_tick(1100 * kMs, cq);
  EXPECT_TRUE(cq.empty());
  client.on_tick(1101 * kMs, cq);
  const auto v = drain(cq);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_TRUE(FrameIs(v[0], kRx, {0x80, 0x03, 0x20, 0x00, 0x00, 0x00, 0x04, 0x05}));
  EXPECT_EQ(client.result().outcome, SdoOutcome::timeout);
  EXPECT_EQ(client.result().code, AbortCode::timeout);
}

TEST_F(SdoClientTest, ResponseForAnotherTransferIsAborted) {
  ASSERT_TRUE(client.start_upload(0x2003, 0, 0, cq));
  drain(cq);
  EXPECT_EQ(client.on_frame(F(kTx, {0x4F, 0x00, 0x20, 0x00, 1, 0, 0, 0}), 0, cq),
            RxResult::handled);
  const auto v = drain(cq);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_TRUE(FrameIs(v[0], kRx, {0x80, 0x03, 0x20, 0x00, 0x00, 0x00, 0x00, 0x08}));
  EXPECT_EQ(client.result().outcome, SdoOutcome::client_abort);
  EXPECT_EQ(client.result().code, AbortCode::general);
}

TEST_F(SdoClientTest, MalformedAndForeignResponses) {
  ASSERT_TRUE(client.start_upload(0x2003, 0, 0, cq));
  drain(cq);
  EXPECT_EQ(client.on_frame(F(0x586, {0x43, 0x03, 0x20, 0x00, 1, 2, 3, 4}), 0, cq),
            RxResult::ignored);  // another node's server
  EXPECT_EQ(client.on_frame(F(kTx, {0x43, 0x03, 0x20, 0x00, 1, 2, 3}), 0, cq),
            RxResult::rejected);  // dlc 7
  EXPECT_TRUE(client.busy());
  EXPECT_TRUE(cq.empty());
  // Unexpected server command specifier (a download response to an upload).
  EXPECT_EQ(client.on_frame(F(kTx, {0x60, 0x03, 0x20, 0x00, 0, 0, 0, 0}), 0, cq),
            RxResult::handled);
  const auto v = drain(cq);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_TRUE(FrameIs(v[0], kRx, {0x80, 0x03, 0x20, 0x00, 0x01, 0x00, 0x04, 0x05}));
  EXPECT_EQ(client.on_frame(F(kTx, {0x43, 0x03, 0x20, 0x00, 1, 2, 3, 4}), 0, cq),
            RxResult::rejected);  // nothing outstanding
  EXPECT_EQ(client.rejected(), 2u);
}

TEST_F(SdoClientTest, SegmentErrorsFromTheServer) {
  // Toggle error in an upload segment.
  ASSERT_TRUE(client.start_upload(0x2004, 0, 0, cq));
  drain(cq);
  (void)client.on_frame(F(kTx, {0x41, 0x04, 0x20, 0x00, 0x0C, 0, 0, 0}), 0, cq);
  EXPECT_TRUE(FrameIs(drain(cq).at(0), kRx, {0x60, 0, 0, 0, 0, 0, 0, 0}));
  (void)client.on_frame(F(kTx, {0x10, 1, 2, 3, 4, 5, 6, 7}), 0, cq);
  EXPECT_TRUE(FrameIs(drain(cq).at(0), kRx, {0x80, 0x04, 0x20, 0x00, 0x00, 0x00, 0x03, 0x05}));
  EXPECT_EQ(client.result().code, AbortCode::toggle_bit);
  // More than indicated.
  ASSERT_TRUE(client.start_upload(0x2004, 0, 0, cq));
  drain(cq);
  (void)client.on_frame(F(kTx, {0x41, 0x04, 0x20, 0x00, 0x03, 0, 0, 0}), 0, cq);
  drain(cq);
  (void)client.on_frame(F(kTx, {0x01, 1, 2, 3, 4, 5, 6, 7}), 0, cq);
  EXPECT_EQ(client.result().code, AbortCode::length_too_high);
  // Less than indicated.
  ASSERT_TRUE(client.start_upload(0x2004, 0, 0, cq));
  drain(cq);
  (void)client.on_frame(F(kTx, {0x41, 0x04, 0x20, 0x00, 0x0A, 0, 0, 0}), 0, cq);
  drain(cq);
  (void)client.on_frame(F(kTx, {0x0B, 1, 2, 0, 0, 0, 0, 0}), 0, cq);  // n = 5: 2 bytes, last
  EXPECT_EQ(client.result().code, AbortCode::length_too_low);
  // Larger than the client's buffer.
  SdoClient small(kId, 8);
  ASSERT_TRUE(small.start_upload(0x2004, 0, 0, cq));
  drain(cq);
  (void)small.on_frame(F(kTx, {0x41, 0x04, 0x20, 0x00, 0x0C, 0, 0, 0}), 0, cq);
  EXPECT_EQ(small.result().code, AbortCode::length_too_high);
  // Download segment response with the wrong toggle.
  const std::string text = "abcdefghijklmnop";
  ASSERT_TRUE(client.start_download(
      0x2004, 0, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()), 0, cq));
  drain(cq);
  (void)client.on_frame(F(kTx, {0x60, 0x04, 0x20, 0x00, 0, 0, 0, 0}), 0, cq);
  drain(cq);
  (void)client.on_frame(F(kTx, {0x30, 0, 0, 0, 0, 0, 0, 0}), 0, cq);
  EXPECT_EQ(client.result().code, AbortCode::toggle_bit);
}

TEST_F(SdoClientTest, RefusesWhileBusyOrOversized) {
  ASSERT_TRUE(client.start_upload(0x2003, 0, 0, cq));
  EXPECT_FALSE(client.start_upload(0x2003, 0, 0, cq));
  const uint8_t v[1] = {1};
  EXPECT_FALSE(client.start_download(0x2000, 0, v, 0, cq));
  client.abort(AbortCode::general, cq);
  EXPECT_FALSE(client.busy());
  EXPECT_EQ(client.result().outcome, SdoOutcome::client_abort);
  const std::vector<uint8_t> big(65, 0);
  EXPECT_FALSE(client.start_download(0x2004, 0, big, 0, cq));
  EXPECT_FALSE(client.start_download(0x2004, 0, std::span<const uint8_t>{}, 0, cq));
}
