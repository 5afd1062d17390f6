// NMT: command and heartbeat frames, the slave state machine, and which services a Node serves
// in which state (frame traces).
#include <gtest/gtest.h>

#include "bus/canopen/nmt.hpp"
#include "bus/canopen/node.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"

using namespace hil::canopen;
using hil::canopen::test::drain;
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;

namespace {
constexpr uint8_t kId = 0x05;
constexpr int64_t kMs = 1'000'000;
}  // namespace

TEST(Nmt, CommandFramesAreFrameExact) {
  EXPECT_TRUE(FrameIs(encode_nmt(NmtCommand::start, 5), 0x000, {0x01, 0x05}));
  EXPECT_TRUE(FrameIs(encode_nmt(NmtCommand::stop, 0), 0x000, {0x02, 0x00}));
  EXPECT_TRUE(FrameIs(encode_nmt(NmtCommand::enter_pre_operational, 127), 0x000, {0x80, 0x7F}));
  EXPECT_TRUE(FrameIs(encode_nmt(NmtCommand::reset_node, 1), 0x000, {0x81, 0x01}));
  EXPECT_TRUE(FrameIs(encode_nmt(NmtCommand::reset_communication, 2), 0x000, {0x82, 0x02}));
  const auto r = decode_nmt(F(0x000, {0x80, 0x05}));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->command, NmtCommand::enter_pre_operational);
  EXPECT_EQ(r->node_id, 5);
}

TEST(Nmt, MalformedCommandsAreRejected) {
  EXPECT_FALSE(decode_nmt(F(0x000, {0x01})));              // dlc 1
  EXPECT_FALSE(decode_nmt(F(0x000, {0x01, 0x05, 0x00})));  // dlc 3
  EXPECT_FALSE(decode_nmt(F(0x000, {0x03, 0x05})));        // unknown command specifier
  EXPECT_FALSE(decode_nmt(F(0x000, {0x01, 0x80})));        // node id 128
  EXPECT_FALSE(decode_nmt(F(0x001, {0x01, 0x05})));        // not the NMT COB-ID
  can_frame rtr = F(0x000, {0x01, 0x05});
  rtr.can_id |= CAN_RTR_FLAG;
  EXPECT_FALSE(decode_nmt(rtr));
}

TEST(Nmt, HeartbeatFrames) {
  EXPECT_TRUE(FrameIs(encode_heartbeat(5, NmtState::initialising), 0x705, {0x00}));
  EXPECT_TRUE(FrameIs(encode_heartbeat(5, NmtState::stopped), 0x705, {0x04}));
  EXPECT_TRUE(FrameIs(encode_heartbeat(5, NmtState::operational), 0x705, {0x05}));
  EXPECT_TRUE(FrameIs(encode_heartbeat(5, NmtState::pre_operational), 0x705, {0x7F}));
  const auto h = decode_heartbeat(F(0x77F, {0x05}));
  ASSERT_TRUE(h);
  EXPECT_EQ(h->node_id, 127);
  EXPECT_EQ(h->state, NmtState::operational);
  EXPECT_FALSE(decode_heartbeat(F(0x705, {0x06})));        // unknown state
  EXPECT_FALSE(decode_heartbeat(F(0x705, {0x05, 0x00})));  // dlc 2
  EXPECT_FALSE(decode_heartbeat(F(0x700, {0x05})));        // node id 0
}

TEST(Nmt, SlaveStateMachine) {
  NmtSlave s(5);
  EXPECT_EQ(s.state(), NmtState::initialising);
  EXPECT_EQ(s.apply({NmtCommand::start, 5}), NmtAction::none);  // not listening yet
  s.booted();
  EXPECT_EQ(s.state(), NmtState::pre_operational);
  EXPECT_EQ(s.apply({NmtCommand::start, 6}), NmtAction::none);  // another node
  EXPECT_EQ(s.apply({NmtCommand::start, 5}), NmtAction::state_changed);
  EXPECT_EQ(s.state(), NmtState::operational);
  EXPECT_EQ(s.apply({NmtCommand::start, 0}), NmtAction::none);  // already there
  EXPECT_EQ(s.apply({NmtCommand::stop, 0}), NmtAction::state_changed);
  EXPECT_EQ(s.state(), NmtState::stopped);
  EXPECT_EQ(s.apply({NmtCommand::enter_pre_operational, 5}), NmtAction::state_changed);
  EXPECT_EQ(s.state(), NmtState::pre_operational);
  EXPECT_EQ(s.apply({NmtCommand::stop, 5}), NmtAction::state_changed);
  EXPECT_EQ(s.apply({NmtCommand::start, 5}), NmtAction::state_changed);  // stopped -> operational
  EXPECT_EQ(s.apply({NmtCommand::reset_communication, 5}), NmtAction::reset_communication);
  EXPECT_EQ(s.state(), NmtState::initialising);
  s.booted();
  EXPECT_EQ(s.apply({NmtCommand::reset_node, 0}), NmtAction::reset_node);
}

TEST(Nmt, ServiceTable) {
  for (const Service svc : {Service::nmt, Service::heartbeat, Service::sdo, Service::sync,
                            Service::emcy, Service::pdo}) {
    EXPECT_FALSE(service_allowed(NmtState::initialising, svc));
    EXPECT_TRUE(service_allowed(NmtState::operational, svc));
  }
  EXPECT_TRUE(service_allowed(NmtState::pre_operational, Service::sdo));
  EXPECT_TRUE(service_allowed(NmtState::pre_operational, Service::sync));
  EXPECT_TRUE(service_allowed(NmtState::pre_operational, Service::emcy));
  EXPECT_FALSE(service_allowed(NmtState::pre_operational, Service::pdo));
  EXPECT_TRUE(service_allowed(NmtState::stopped, Service::nmt));
  EXPECT_TRUE(service_allowed(NmtState::stopped, Service::heartbeat));
  EXPECT_FALSE(service_allowed(NmtState::stopped, Service::sdo));
  EXPECT_FALSE(service_allowed(NmtState::stopped, Service::sync));
  EXPECT_FALSE(service_allowed(NmtState::stopped, Service::emcy));
  EXPECT_FALSE(service_allowed(NmtState::stopped, Service::pdo));
}

namespace {

struct Recorder : NodeApplication {
  std::vector<std::pair<NmtState, NmtState>> changes;
  std::vector<NmtCommand> resets;
  int syncs = 0;
  void on_state_change(NmtState from, NmtState to, int64_t) noexcept override {
    changes.emplace_back(from, to);
  }
  void on_reset(NmtCommand which, int64_t) noexcept override { resets.push_back(which); }
  void on_sync(uint8_t, int64_t) noexcept override { ++syncs; }
};

class NodeNmt : public ::testing::Test {
 protected:
  NodeNmt() : node(hil::canopen::test::make_test_od(kId), NodeConfig{kId, 64}, &app) {}
  void SetUp() override { node.boot(0); }
  std::vector<can_frame> push(const can_frame& f, int64_t t = 0) {
    (void)node.on_frame(f, t);
    return drain(node.tx());
  }
  Recorder app;
  Node node;
};

const can_frame kUploadDeviceType = F(0x605, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0});
const can_frame kRpdo1 = F(0x205, {0x11, 0x22, 0x33, 0x44, 0x55});
const can_frame kSync = F(0x080, {});

}  // namespace

TEST_F(NodeNmt, BootsIntoPreOperationalWithBootUp) {
  Node n(hil::canopen::test::make_test_od(kId), NodeConfig{kId, 8}, nullptr);
  EXPECT_EQ(n.state(), NmtState::initialising);
  EXPECT_EQ(n.on_frame(kUploadDeviceType, 0), RxResult::ignored);  // nothing before boot
  n.boot(0);
  EXPECT_EQ(n.state(), NmtState::pre_operational);
  const auto out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x705, {0x00}));
  ASSERT_EQ(app.changes.size(), 1u);  // fixture node
  EXPECT_EQ(app.changes[0].second, NmtState::pre_operational);
}

TEST_F(NodeNmt, PreOperationalServesSdoAndSyncButNoPdo) {
  drain(node.tx());
  auto out = push(kUploadDeviceType);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x585, {0x43, 0x00, 0x10, 0x00, 0x00, 0x00, 0x01, 0x00}));
  EXPECT_EQ(node.on_frame(kRpdo1, 0), RxResult::ignored);
  EXPECT_EQ(node.on_frame(kSync, 0), RxResult::handled);
  EXPECT_EQ(app.syncs, 1);
  EXPECT_TRUE(drain(node.tx()).empty());  // no TPDO in pre-operational
  EXPECT_EQ(node.od().get<int32_t>(0x2001, 0), 0);
}

TEST_F(NodeNmt, OperationalServesEverything) {
  drain(node.tx());
  EXPECT_TRUE(push(encode_nmt(NmtCommand::start, kId)).empty());
  EXPECT_EQ(node.state(), NmtState::operational);
  EXPECT_EQ(node.on_frame(kRpdo1, 0), RxResult::handled);
  auto out = push(kSync);
  ASSERT_EQ(out.size(), 1u);  // TPDO1
  EXPECT_TRUE(FrameIs(out[0], 0x185, {0x04, 0x03, 0x02, 0x01, 0xFE, 0xFF}));
  EXPECT_EQ(node.od().get<int32_t>(0x2001, 0), 0x44332211);
  EXPECT_EQ(push(kUploadDeviceType).size(), 1u);
}

TEST_F(NodeNmt, StoppedServesOnlyNmtAndHeartbeat) {
  ASSERT_EQ(node.od().set<uint16_t>(0x1017, 0, 100), AbortCode::none);
  node.on_tick(0);  // picks up the new producer time: first heartbeat due at 100 ms
  drain(node.tx());
  push(encode_nmt(NmtCommand::start, 0));
  push(encode_nmt(NmtCommand::stop, 0));
  EXPECT_EQ(node.state(), NmtState::stopped);
  EXPECT_EQ(node.on_frame(kUploadDeviceType, 0), RxResult::ignored);  // no SDO answer
  EXPECT_EQ(node.on_frame(kRpdo1, 0), RxResult::ignored);
  EXPECT_EQ(node.on_frame(kSync, 0), RxResult::ignored);
  EXPECT_TRUE(drain(node.tx()).empty());
  EXPECT_GE(node.counters().blocked, 2u);
  const uint8_t mfr[1] = {1};
  node.raise_emcy(0x1000, 0, mfr, 0);
  EXPECT_TRUE(drain(node.tx()).empty());  // no EMCY frame when stopped
  node.on_tick(150 * kMs);                // the heartbeat still runs, carrying "stopped"
  auto out = drain(node.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x705, {0x04}));
  push(encode_nmt(NmtCommand::start, kId));
  EXPECT_EQ(node.state(), NmtState::operational);
}

TEST_F(NodeNmt, ResetCommunicationRestoresOnlyCommunicationObjects) {
  drain(node.tx());
  ASSERT_EQ(node.od().set<uint32_t>(0x1006, 0, 10000), AbortCode::none);
  ASSERT_EQ(node.od().set<uint8_t>(0x2000, 0, 42), AbortCode::none);
  push(encode_nmt(NmtCommand::start, kId));
  auto out = push(encode_nmt(NmtCommand::reset_communication, kId));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x705, {0x00}));
  EXPECT_EQ(node.state(), NmtState::pre_operational);
  EXPECT_EQ(node.od().get<uint32_t>(0x1006, 0), 0u);
  EXPECT_EQ(node.od().get<uint8_t>(0x2000, 0), 42);
  ASSERT_FALSE(app.resets.empty());
  EXPECT_EQ(app.resets.back(), NmtCommand::reset_communication);
}

TEST_F(NodeNmt, ResetNodeRestoresEverything) {
  drain(node.tx());
  ASSERT_EQ(node.od().set<uint8_t>(0x2000, 0, 42), AbortCode::none);
  auto out = push(encode_nmt(NmtCommand::reset_node, 0));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x705, {0x00}));
  EXPECT_EQ(node.od().get<uint8_t>(0x2000, 0), 0);
  EXPECT_EQ(app.resets.back(), NmtCommand::reset_node);
}

TEST_F(NodeNmt, CommandsForOtherNodesAndMalformedOnesAreNotApplied) {
  drain(node.tx());
  EXPECT_EQ(node.on_frame(encode_nmt(NmtCommand::start, kId + 1), 0), RxResult::handled);
  EXPECT_EQ(node.state(), NmtState::pre_operational);
  EXPECT_EQ(node.on_frame(F(0x000, {0x01}), 0), RxResult::rejected);
  EXPECT_EQ(node.on_frame(F(0x000, {0x07, kId}), 0), RxResult::rejected);
  EXPECT_EQ(node.state(), NmtState::pre_operational);
  EXPECT_EQ(node.counters().rejected, 2u);
  EXPECT_EQ(node.counters().nmt_commands, 0u);
}
