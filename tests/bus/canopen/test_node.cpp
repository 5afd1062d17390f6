// Node: a reaction wheel built from its EDS through a whole life cycle (boot-up, NMT, SYNC with
// RPDO/TPDO, SDO, heartbeat, EMCY), configuration errors, full queues, and proof that no frame
// path allocates after construction (a counting global operator new).
#include <gtest/gtest.h>

#include "tests/support/alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#include "bus/canopen/eds.hpp"
#include "bus/canopen/master.hpp"
#include "bus/canopen/node.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"
#include "tests/support/temp_dir.hpp"


using namespace hil::canopen;
using hil::canopen::test::drain;
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;

namespace {

constexpr uint8_t kId = 0x11;
constexpr int64_t kMs = 1'000'000;

ObjectDictionary wheel_od() {
  return load_object_dictionary(hil::test::source_path("config/devices/reaction_wheel.eds"), kId);
}

struct Wheel : NodeApplication {
  Node* node = nullptr;
  int syncs = 0;
  int rpdos = 0;
  NmtState last = NmtState::initialising;
  void on_sync(uint8_t, int64_t) noexcept override {
    ++syncs;
    const int32_t cmd = node->od().get<int32_t>(0x2001, 0).value_or(0);
    const int32_t max = node->od().get<int32_t>(0x2200, 0).value_or(0);
    const int32_t applied = cmd > max ? max : (cmd < -max ? -max : cmd);
    (void)node->od().set<int32_t>(0x2101, 0, applied);
    (void)node->od().set<int32_t>(0x2100, 0, 1000 * syncs);
  }
  void on_rpdo(unsigned, int64_t) noexcept override { ++rpdos; }
  void on_state_change(NmtState, NmtState to, int64_t) noexcept override { last = to; }
};

}  // namespace

TEST(Node, ReactionWheelLifeCycle) {
  Wheel app;
  Node node(wheel_od(), NodeConfig{kId, 64}, &app);
  app.node = &node;
  EXPECT_EQ(node.device_name(), "HIL reaction wheel");
  EXPECT_EQ(node.identity().product_code, 1u);
  node.boot(0);
  auto out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x711, {0x00}));
  EXPECT_EQ(app.last, NmtState::pre_operational);

  // Heartbeat every 100 ms (EDS default) carrying the state.
  node.on_tick(100 * kMs);
  out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x711, {0x7F}));

  (void)node.on_frame(encode_nmt(NmtCommand::start, 0), 110 * kMs);
  EXPECT_EQ(app.last, NmtState::operational);
  // 0.2 N m asked, limited to the 0.1 N m of 0x2200 by the model.
  (void)node.on_frame(F(0x211, {0x40, 0x0D, 0x03, 0x00, 0, 0, 0, 0}), 120 * kMs);
  EXPECT_EQ(app.rpdos, 0);  // synchronous: waits for the SYNC
  (void)node.on_frame(F(0x080, {}), 130 * kMs);
  EXPECT_EQ(app.rpdos, 1);
  out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x191, {0xE8, 0x03, 0x00, 0x00, 0xA0, 0x86, 0x01, 0x00}));

  // SDO upload of the applied torque, by the master's client over a loopback.
  Master master(MasterConfig{});
  master.add_slave(kId, 0);
  ASSERT_TRUE(master.sdo(kId)->start_upload(0x2101, 0, 140 * kMs, master.tx()));
  can_frame f{};
  while (master.tx().pop(f)) (void)node.on_frame(f, 140 * kMs);
  while (node.tx().pop(f)) (void)master.on_frame(f, 140 * kMs);
  ASSERT_EQ(master.sdo(kId)->result().outcome, SdoOutcome::success);
  EXPECT_EQ(detail::load_le(master.sdo(kId)->data()), 100000u);

  // TPDO2 (event-driven, event timer 1 s) comes on its own.
  node.on_tick(1110 * kMs);
  out = drain(node.tx());
  bool tpdo2 = false;
  for (const auto& fr : out) tpdo2 = tpdo2 || fr.can_id == 0x291;
  EXPECT_TRUE(tpdo2);

  // Over-temperature reported by the device model.
  const uint8_t mfr[2] = {0x12, 0x34};
  (void)node.raise_emcy(0x4210, emcy::kRegTemperature, mfr, 1200 * kMs);
  out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x091, {0x10, 0x42, 0x09, 0x12, 0x34, 0, 0, 0}));
  EXPECT_EQ(node.od().get<uint32_t>(0x1003, 1), 0x4210u);
}

TEST(Node, ConfigurationErrors) {
  EXPECT_THROW(Node(wheel_od(), NodeConfig{0, 8}), std::invalid_argument);
  EXPECT_THROW(Node(wheel_od(), NodeConfig{128, 8}), std::invalid_argument);
  ObjectDictionary od;
  od.add_var(0x1001, "Error register", DataType::unsigned8, Access::ro);
  try {
    Node n(std::move(od), NodeConfig{1, 8});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0x1000"), std::string::npos) << e.what();
  }
  ObjectDictionary no_reg;
  no_reg.add_var(0x1000, "Device type", DataType::unsigned32, Access::ro);
  EXPECT_THROW(Node(std::move(no_reg), NodeConfig{1, 8}), std::invalid_argument);
}

TEST(Node, FullTransmitQueueDropsAndCounts) {
  Node node(hil::canopen::test::make_test_od(5), NodeConfig{5, 2});
  node.boot(0);
  const can_frame up = F(0x605, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0});
  (void)node.on_frame(up, 0);
  (void)node.on_frame(up, 0);
  EXPECT_EQ(node.tx().size(), 2u);
  EXPECT_EQ(node.tx().dropped(), 1u);
}

TEST(Node, IgnoresFramesOfOtherNodesAndFlags) {
  Node node(hil::canopen::test::make_test_od(5), NodeConfig{5, 8});
  node.boot(0);
  drain(node.tx());
  EXPECT_EQ(node.on_frame(F(0x606, {0x40, 0, 0x10, 0, 0, 0, 0, 0}), 0), RxResult::ignored);
  can_frame ext = F(0x605, {0x40, 0, 0x10, 0, 0, 0, 0, 0});
  ext.can_id |= CAN_EFF_FLAG;
  EXPECT_EQ(node.on_frame(ext, 0), RxResult::ignored);
  EXPECT_EQ(node.on_frame(F(0x085, {0, 0, 0, 0, 0, 0, 0, 0}), 0), RxResult::ignored);
  EXPECT_TRUE(node.tx().empty());
}

TEST(Node, FramePathsDoNotAllocate) {
  Wheel app;
  Node node(wheel_od(), NodeConfig{kId, 256}, &app);
  app.node = &node;
  Master master(MasterConfig{0x7F, 50, 4, 64, 16, 64});
  master.add_slave(kId, 300);
  can_frame f{};
  const long before = hil::test::allocations();
  node.boot(0);
  master.start(0);
  master.send_nmt(NmtCommand::start, 0);
  for (int64_t k = 0; k < 200; ++k) {
    const int64_t t = k * 10 * kMs;
    const can_frame cmd = F(0x211, {static_cast<uint8_t>(k), 0, 0, 0, 0, 0, 0, 0});
    (void)node.on_frame(cmd, t);
    master.produce_sync();
    if (k % 7 == 0 && !master.sdo(kId)->busy()) {
      (void)master.sdo(kId)->start_upload(0x1008, 0, t, master.tx());  // segmented
    }
    if (k % 11 == 0) (void)node.raise_emcy(0x1000, 0, {}, t);
    if (k % 13 == 0) (void)node.clear_emcy(0x1000, t);
    (void)node.on_frame(F(0x211, {1, 2, 3}), t);  // short RPDO: EMCY path
    if (k % 7 == 5) (void)node.on_frame(F(0x611, {0xE0, 0, 0, 0, 0, 0, 0, 0}), t);  // abort path
    master.on_tick(t);
    while (master.tx().pop(f)) (void)node.on_frame(f, t);
    node.on_tick(t);
    while (node.tx().pop(f)) (void)master.on_frame(f, t);
    MasterEvent e;
    while (master.events().pop(e)) {
    }
  }
  const long after = hil::test::allocations();
  EXPECT_EQ(after - before, 0) << "allocations on the frame paths";
  EXPECT_GT(app.syncs, 150);
  EXPECT_GT(node.pdo_counters().tpdo_sent, 150u);
  EXPECT_GT(node.sdo_counters().uploads, 10u);
  EXPECT_EQ(node.sdo_counters().aborts_sent, 28u);  // the injected invalid command specifiers
  EXPECT_EQ(master.slave_state(kId), NmtState::operational);
}
