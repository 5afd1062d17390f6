// PDOs: the CiA 301 mapping procedure by SDO and its validation, SYNC-driven RPDO application,
// TPDO transmission every n SYNCs / SYNC start value / acyclic / event-driven with inhibit and
// event timer, PDO length errors and RPDO deadline EMCYs, and the default PDO frames of the
// reaction wheel EDS, byte for byte.
#include <gtest/gtest.h>

#include "bus/canopen/eds.hpp"
#include "bus/canopen/node.hpp"
#include "bus/canopen/pdo.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hil::canopen;
using hil::canopen::test::drain;
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;

namespace {

constexpr uint8_t kId = 5;
constexpr int64_t kMs = 1'000'000;
const can_frame kSync = F(0x080, {});

can_frame dl(uint16_t index, uint8_t sub, uint32_t v, std::size_t n) {
  const uint8_t cmd = static_cast<uint8_t>(0x23 | ((4 - n) << 2));
  return F(0x605, {cmd, static_cast<uint8_t>(index), static_cast<uint8_t>(index >> 8), sub,
                   static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                   static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)});
}

/// Downloads by SDO frame and expects the initiate download response.
void sdo_ok(Node& n, uint16_t index, uint8_t sub, uint32_t v, std::size_t bytes, int64_t t = 0) {
  (void)n.on_frame(dl(index, sub, v, bytes), t);
  const auto out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u) << std::hex << index << " sub " << int(sub);
  EXPECT_TRUE(FrameIs(
      out[0], 0x585,
      {0x60, static_cast<uint8_t>(index), static_cast<uint8_t>(index >> 8), sub, 0, 0, 0, 0}))
      << std::hex << index << " sub " << int(sub);
}

class PdoTest : public ::testing::Test {
 protected:
  explicit PdoTest(uint8_t rpdo_type = 1, uint8_t tpdo_type = 1)
      : node(hil::canopen::test::make_test_od(kId, rpdo_type, tpdo_type), NodeConfig{kId, 64}) {
    node.boot(0);
    drain(node.tx());
  }
  void start(int64_t t = 0) {
    (void)node.on_frame(encode_nmt(NmtCommand::start, kId), t);
    drain(node.tx());
  }
  Node node;
};

}  // namespace

TEST(PdoMapping, EntryChecks) {
  ObjectDictionary od = hil::canopen::test::make_test_od(kId);
  EXPECT_EQ(check_mapping_entry(od, 0x20010020, PdoDirection::receive), AbortCode::none);
  EXPECT_EQ(check_mapping_entry(od, 0x20030020, PdoDirection::transmit), AbortCode::none);
  EXPECT_EQ(check_mapping_entry(od, 0x20030020, PdoDirection::receive), AbortCode::not_mappable);
  EXPECT_EQ(check_mapping_entry(od, 0x20070020, PdoDirection::transmit), AbortCode::not_mappable);
  EXPECT_EQ(check_mapping_entry(od, 0x20010008, PdoDirection::receive), AbortCode::not_mappable);
  EXPECT_EQ(check_mapping_entry(od, 0x20040008, PdoDirection::receive), AbortCode::not_mappable);
  EXPECT_EQ(check_mapping_entry(od, 0x30000020, PdoDirection::receive), AbortCode::no_object);
  EXPECT_EQ(check_mapping_entry(od, 0x20010120, PdoDirection::receive), AbortCode::no_sub);
  EXPECT_EQ(check_mapping_entry(od, 0x00070020, PdoDirection::receive), AbortCode::none);  // dummy
  EXPECT_EQ(check_mapping_entry(od, 0x00050008, PdoDirection::receive), AbortCode::none);
  EXPECT_EQ(check_mapping_entry(od, 0x00070020, PdoDirection::transmit), AbortCode::not_mappable);
  EXPECT_EQ(check_mapping_entry(od, 0x00070010, PdoDirection::receive), AbortCode::not_mappable);
  EXPECT_EQ(check_mapping_entry(od, 0x00010001, PdoDirection::receive), AbortCode::not_mappable);
  EXPECT_EQ(check_mapping_entry(od, 0, PdoDirection::receive), AbortCode::none);
  EXPECT_EQ(pdo_mapping_entry(0x2001, 0, 32), 0x20010020u);
}

TEST(PdoMapping, RestrictedCobIds) {
  for (const uint32_t id : {0x000u, 0x001u, 0x07Fu, 0x101u, 0x180u, 0x581u, 0x5FFu, 0x601u, 0x67Fu,
                            0x6E0u, 0x6FFu, 0x701u, 0x7FFu, 0x800u}) {
    EXPECT_FALSE(pdo_cob_id_allowed(id)) << std::hex << id;
  }
  for (const uint32_t id :
       {0x080u, 0x100u, 0x181u, 0x1FFu, 0x200u, 0x57Fu, 0x580u, 0x600u, 0x680u, 0x6DFu, 0x700u}) {
    EXPECT_TRUE(pdo_cob_id_allowed(id)) << std::hex << id;
  }
}

TEST(PdoMapping, InvalidDefaultsAreConfigurationErrors) {
  ObjectDictionary od;
  hil::canopen::test::add_communication_objects(od, kId);
  hil::canopen::test::add_application_objects(od);
  hil::canopen::test::add_pdo(od, PdoDirection::transmit, 1, 0x185, 1, {0x20070020});
  try {
    Node n(std::move(od), NodeConfig{kId, 8});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0x1A00"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot be mapped"), std::string::npos) << e.what();
  }
  ObjectDictionary od2;
  hil::canopen::test::add_communication_objects(od2, kId);
  hil::canopen::test::add_application_objects(od2);
  hil::canopen::test::add_pdo(od2, PdoDirection::receive, 1, 0x605, 1, {0x20010020});
  EXPECT_THROW(Node(std::move(od2), NodeConfig{kId, 8}), std::invalid_argument);  // SDO COB-ID
}

TEST_F(PdoTest, MappingProcedureBySdo) {
  start();
  // 1. disable, 2. count 0, 3. entries, 4. count, 5. enable.
  sdo_ok(node, 0x1400, 1, 0x80000205, 4);
  sdo_ok(node, 0x1600, 0, 0, 1);
  sdo_ok(node, 0x1600, 1, 0x200A0008, 4);
  sdo_ok(node, 0x1600, 2, 0x00060010, 4);  // dummy: skip two bytes
  sdo_ok(node, 0x1600, 3, 0x20010020, 4);
  sdo_ok(node, 0x1600, 0, 3, 1);
  sdo_ok(node, 0x1400, 1, 0x00000205, 4);
  EXPECT_EQ(node.pdo().mapped_bytes(PdoDirection::receive, 1), 7u);
  EXPECT_EQ(node.on_frame(F(0x205, {0x07, 0xAA, 0xBB, 0x78, 0x56, 0x34, 0x12}), 0),
            RxResult::handled);
  (void)node.on_frame(kSync, 0);
  EXPECT_EQ(node.od().get<uint8_t>(0x200A, 0), 7);
  EXPECT_EQ(node.od().get<int32_t>(0x2001, 0), 0x12345678);
}

TEST_F(PdoTest, WhileDisabledTheRpdoIsNotReceived) {
  start();
  sdo_ok(node, 0x1400, 1, 0x80000205, 4);
  EXPECT_EQ(node.on_frame(F(0x205, {1, 0, 0, 0, 2}), 0), RxResult::ignored);
  // A new identifier may be set while the PDO is not valid.
  sdo_ok(node, 0x1400, 1, 0x80000321, 4);
  sdo_ok(node, 0x1400, 1, 0x00000321, 4);
  EXPECT_EQ(node.on_frame(F(0x321, {1, 0, 0, 0, 2}), 0), RxResult::handled);
  EXPECT_EQ(node.on_frame(F(0x205, {1, 0, 0, 0, 2}), 0), RxResult::ignored);
}

TEST_F(PdoTest, CountAboveEightIsOutOfRange) {
  sdo_ok(node, 0x1400, 1, 0x80000205, 4);
  (void)node.on_frame(dl(0x1600, 0, 9, 1), 0);
  const auto out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x585, {0x80, 0x00, 0x16, 0x00, 0x30, 0x00, 0x09, 0x06}));
}

TEST_F(PdoTest, SynchronousRpdoIsAppliedAtTheNextSync) {
  start();
  ASSERT_EQ(node.on_frame(F(0x205, {0x01, 0x00, 0x00, 0x00, 0x09}), 0), RxResult::handled);
  ASSERT_EQ(node.on_frame(F(0x205, {0x02, 0x00, 0x00, 0x00, 0x08}), 1), RxResult::handled);
  EXPECT_EQ(node.od().get<int32_t>(0x2001, 0), 0);  // not before the SYNC
  (void)node.on_frame(kSync, 2);
  EXPECT_EQ(node.od().get<int32_t>(0x2001, 0), 2);  // the latest one
  EXPECT_EQ(node.od().get<uint8_t>(0x200A, 0), 8);
  EXPECT_EQ(node.pdo_counters().rpdo_applied, 1u);
  (void)node.on_frame(kSync, 3);  // nothing new
  EXPECT_EQ(node.pdo_counters().rpdo_applied, 1u);
}

class EventRpdoTest : public PdoTest {
 protected:
  EventRpdoTest() : PdoTest(0xFF, 1) {}
};

TEST_F(EventRpdoTest, EventDrivenRpdoIsAppliedAtOnce) {
  start();
  ASSERT_EQ(node.on_frame(F(0x205, {0x05, 0x00, 0x00, 0x00, 0x01}), 0), RxResult::handled);
  EXPECT_EQ(node.od().get<int32_t>(0x2001, 0), 5);
}

TEST_F(PdoTest, TpdoEveryThirdSyncSampledAtTheSync) {
  sdo_ok(node, 0x1800, 2, 3, 1);
  start();
  std::vector<can_frame> sent;
  for (uint32_t k = 1; k <= 7; ++k) {
    ASSERT_EQ(node.od().set<uint32_t>(0x2003, 0, k), AbortCode::none);
    (void)node.on_frame(kSync, static_cast<int64_t>(k) * 10 * kMs);
    for (const auto& f : drain(node.tx())) sent.push_back(f);
  }
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_TRUE(FrameIs(sent[0], 0x185, {0x03, 0, 0, 0, 0xFE, 0xFF}));
  EXPECT_TRUE(FrameIs(sent[1], 0x185, {0x06, 0, 0, 0, 0xFE, 0xFF}));
  EXPECT_EQ(node.pdo_counters().tpdo_sent, 2u);
}

TEST_F(PdoTest, SyncStartValue) {
  sdo_ok(node, 0x1019, 0, 10, 1);  // SYNC counter 1..10
  sdo_ok(node, 0x1800, 2, 2, 1);   // every 2nd SYNC
  sdo_ok(node, 0x1800, 6, 4, 1);   // starting at the SYNC with counter 4
  start();
  std::vector<uint8_t> at;
  for (uint8_t c = 1; c <= 10; ++c) {
    (void)node.on_frame(F(0x080, {c}), c);
    if (!drain(node.tx()).empty()) at.push_back(c);
  }
  EXPECT_EQ(at, (std::vector<uint8_t>{4, 6, 8, 10}));
}

TEST_F(PdoTest, AcyclicSynchronousTpdoWaitsForTheSync) {
  sdo_ok(node, 0x1800, 2, 0, 1);
  start();
  (void)node.on_frame(kSync, 0);
  EXPECT_TRUE(drain(node.tx()).empty());  // no event: nothing
  EXPECT_TRUE(node.request_tpdo(1, 1));
  EXPECT_TRUE(drain(node.tx()).empty());
  (void)node.on_frame(kSync, 2);
  EXPECT_EQ(drain(node.tx()).size(), 1u);
  (void)node.on_frame(kSync, 3);
  EXPECT_TRUE(drain(node.tx()).empty());
  EXPECT_FALSE(node.request_tpdo(2, 4));  // no TPDO2
}

TEST_F(PdoTest, EventDrivenTpdoWithInhibitAndEventTimer) {
  // The inhibit time may only change while the TPDO is not valid.
  (void)node.on_frame(dl(0x1800, 3, 100, 2), 0);
  auto out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x585, {0x80, 0x00, 0x18, 0x03, 0x30, 0x00, 0x09, 0x06}));
  sdo_ok(node, 0x1800, 1, 0x80000185, 4);
  sdo_ok(node, 0x1800, 3, 100, 2);  // 10 ms
  sdo_ok(node, 0x1800, 2, 0xFE, 1);
  sdo_ok(node, 0x1800, 5, 50, 2);  // 50 ms
  sdo_ok(node, 0x1800, 1, 0x00000185, 4);
  start(0);
  EXPECT_TRUE(node.request_tpdo(1, 0));
  EXPECT_EQ(drain(node.tx()).size(), 1u);
  EXPECT_TRUE(node.request_tpdo(1, 5 * kMs));  // inhibited: deferred
  EXPECT_TRUE(drain(node.tx()).empty());
  node.on_tick(9 * kMs);
  EXPECT_TRUE(drain(node.tx()).empty());
  node.on_tick(10 * kMs);
  EXPECT_EQ(drain(node.tx()).size(), 1u);
  EXPECT_EQ(node.pdo_counters().tpdo_inhibited, 1u);
  node.on_tick(59 * kMs);
  EXPECT_TRUE(drain(node.tx()).empty());
  node.on_tick(60 * kMs);  // event timer: 50 ms after the last transmission
  EXPECT_EQ(drain(node.tx()).size(), 1u);
  (void)node.on_frame(kSync, 61 * kMs);  // SYNC does not trigger an event-driven TPDO
  EXPECT_TRUE(drain(node.tx()).empty());
}

TEST_F(PdoTest, RpdoShorterThanMappingIsDroppedWithEmcy8210) {
  start();
  EXPECT_EQ(node.on_frame(F(0x205, {1, 2, 3, 4}), 0), RxResult::rejected);  // mapping: 5 bytes
  auto out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x085, {0x10, 0x82, 0x11, 0x01, 0, 0, 0, 0}));
  (void)node.on_frame(kSync, 1);
  drain(node.tx());  // TPDO1
  EXPECT_EQ(node.od().get<int32_t>(0x2001, 0), 0);
  EXPECT_EQ(node.pdo_counters().rpdo_short, 1u);
  EXPECT_EQ(node.od().get<uint8_t>(0x1001, 0), 0x11);
  // A longer one is applied and reported.
  EXPECT_EQ(node.on_frame(F(0x205, {1, 0, 0, 0, 2, 0xFF}), 2), RxResult::handled);
  out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x085, {0x20, 0x82, 0x11, 0x01, 0, 0, 0, 0}));
  (void)node.on_frame(kSync, 3);
  EXPECT_EQ(node.od().get<int32_t>(0x2001, 0), 1);
  drain(node.tx());
  // An exact one clears the errors.
  EXPECT_EQ(node.on_frame(F(0x205, {3, 0, 0, 0, 4}), 4), RxResult::handled);
  (void)node.on_frame(kSync, 5);
  out = drain(node.tx());
  ASSERT_GE(out.size(), 2u);
  EXPECT_TRUE(FrameIs(out[0], 0x085, {0x00, 0x00, 0x11, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(out[1], 0x085, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0}));
  EXPECT_EQ(node.od().get<uint8_t>(0x1001, 0), 0);
}

TEST_F(PdoTest, RpdoDeadlineMonitoringRaisesEmcy8250) {
  sdo_ok(node, 0x1400, 5, 100, 2);
  start();
  node.on_tick(500 * kMs);  // not armed before the first RPDO
  EXPECT_TRUE(drain(node.tx()).empty());
  (void)node.on_frame(F(0x205, {1, 0, 0, 0, 2}), 1000 * kMs);
  node.on_tick(1100 * kMs);
  EXPECT_TRUE(drain(node.tx()).empty());
  node.on_tick(1101 * kMs);
  auto out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x085, {0x50, 0x82, 0x11, 0x01, 0, 0, 0, 0}));
  EXPECT_EQ(node.pdo_counters().rpdo_timeouts, 1u);
  node.on_tick(2000 * kMs);
  EXPECT_TRUE(drain(node.tx()).empty());  // reported once
}

TEST_F(PdoTest, RemappedTpdoFollowsItsNewMapping) {
  sdo_ok(node, 0x1800, 1, 0x80000185, 4);
  sdo_ok(node, 0x1A00, 0, 0, 1);
  sdo_ok(node, 0x1A00, 1, 0x10010008, 4);  // error register
  sdo_ok(node, 0x1A00, 2, 0x20010020, 4);
  sdo_ok(node, 0x1A00, 0, 2, 1);
  sdo_ok(node, 0x1800, 1, 0x00000185, 4);
  start();
  ASSERT_EQ(node.od().set<int32_t>(0x2001, 0, -1), AbortCode::none);
  (void)node.on_frame(kSync, 0);
  const auto out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x185, {0x00, 0xFF, 0xFF, 0xFF, 0xFF}));
  // Reset communication restores the default mapping.
  (void)node.on_frame(encode_nmt(NmtCommand::reset_communication, kId), 1);
  start(2);
  (void)node.on_frame(kSync, 3);
  const auto again = drain(node.tx());
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].can_dlc, 6);
}

namespace {
/// The reaction-wheel model behind the node: at each SYNC it applies the torque command and
/// reports speed and applied torque, as nodes/rw_driver does.
struct WheelModel : NodeApplication {
  Node* node = nullptr;
  int32_t speed_mrad_s = 0;
  void on_sync(uint8_t, int64_t) noexcept override {
    const int32_t cmd = node->od().get<int32_t>(0x2001, 0).value_or(0);
    (void)node->od().set<int32_t>(0x2100, 0, speed_mrad_s);
    (void)node->od().set<int32_t>(0x2101, 0, cmd);
  }
};
}  // namespace

TEST(ReactionWheelEds, DefaultMappingGivesTheDocumentedFrames) {
  // The wheel's frames byte for byte as bus/canopen/README.md and the EDS comments document
  // them (what a real device in its place must send and accept).
  const uint8_t id = 0x11;
  WheelModel model;
  Node node(load_object_dictionary(hil::test::source_path("config/devices/reaction_wheel.eds"), id),
            NodeConfig{id, 64}, &model);
  model.node = &node;
  node.boot(0);
  (void)node.on_frame(encode_nmt(NmtCommand::start, 0), 0);
  drain(node.tx());
  model.speed_mrad_s = -1000;
  // RPDO1: torque command 12345 [1e-6 N m] in bytes 0-3, bytes 4-7 reserved.
  ASSERT_EQ(node.on_frame(F(0x211, {0x39, 0x30, 0, 0, 0, 0, 0, 0}), 1), RxResult::handled);
  ASSERT_EQ(node.on_frame(make_frame(0x080, 0), 2), RxResult::handled);
  EXPECT_EQ(node.od().get<int32_t>(0x2001, 0), 12345);
  const auto out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  // TPDO1: measured speed -1000 [1e-3 rad/s], applied torque 12345 [1e-6 N m].
  EXPECT_TRUE(FrameIs(out[0], 0x191, {0x18, 0xFC, 0xFF, 0xFF, 0x39, 0x30, 0, 0}));
}
