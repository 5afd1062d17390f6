// Master: NMT commands, slave state tracking and heartbeat timeouts as events, EMCY decoding,
// SDO clients per slave with completion events, SYNC production, its own heartbeat.
#include <gtest/gtest.h>

#include "bus/canopen/master.hpp"
#include "bus/canopen/node.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"

using namespace hil::canopen;
using hil::canopen::test::drain;
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;

namespace {
constexpr int64_t kMs = 1'000'000;

std::vector<MasterEvent> events(Master& m) {
  std::vector<MasterEvent> v;
  MasterEvent e;
  while (m.events().pop(e)) v.push_back(e);
  return v;
}
}  // namespace

TEST(Master, NmtCommands) {
  Master m(MasterConfig{});
  m.send_nmt(NmtCommand::start, 0);
  m.send_nmt(NmtCommand::reset_node, 0x12);
  const auto out = drain(m.tx());
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(FrameIs(out[0], 0x000, {0x01, 0x00}));
  EXPECT_TRUE(FrameIs(out[1], 0x000, {0x81, 0x12}));
}

TEST(Master, TracksSlavesAndReportsHeartbeatTimeouts) {
  Master m(MasterConfig{});
  m.add_slave(0x11, 100);
  m.add_slave(0x12, 0);
  EXPECT_EQ(m.slave_state(0x11), std::nullopt);
  EXPECT_EQ(m.on_frame(F(0x711, {0x00}), 0), RxResult::handled);
  EXPECT_EQ(m.on_frame(F(0x711, {0x7F}), 10 * kMs), RxResult::handled);
  EXPECT_EQ(m.on_frame(F(0x712, {0x05}), 10 * kMs), RxResult::handled);
  EXPECT_EQ(m.on_frame(F(0x713, {0x05}), 10 * kMs), RxResult::ignored);  // unknown node
  EXPECT_EQ(m.slave_state(0x11), NmtState::pre_operational);
  EXPECT_EQ(m.slave_state(0x12), NmtState::operational);
  auto ev = events(m);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].heartbeat.kind, HeartbeatEventKind::boot_up);
  EXPECT_EQ(ev[1].heartbeat.kind, HeartbeatEventKind::state_changed);
  m.on_tick(135 * kMs);
  ev = events(m);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, MasterEventKind::heartbeat);
  EXPECT_EQ(ev[0].node_id, 0x11);
  EXPECT_EQ(ev[0].heartbeat.kind, HeartbeatEventKind::timeout);
  EXPECT_EQ(ev[0].heartbeat.late_ns, 25 * kMs);
  EXPECT_TRUE(m.slave_timed_out(0x11));
  EXPECT_EQ(m.on_frame(F(0x711, {0x7F, 0}), 140 * kMs), RxResult::rejected);
  EXPECT_EQ(m.rejected(), 1u);
  EXPECT_THROW(m.add_slave(0x11, 10), std::invalid_argument);
}

TEST(Master, DecodesEmcyOfKnownSlaves) {
  Master m(MasterConfig{});
  m.add_slave(0x11, 0);
  EXPECT_EQ(m.on_frame(F(0x091, {0x10, 0x42, 0x09, 1, 2, 3, 4, 5}), 7), RxResult::handled);
  EXPECT_EQ(m.on_frame(F(0x092, {0x10, 0x42, 0x09, 1, 2, 3, 4, 5}), 7), RxResult::ignored);
  EXPECT_EQ(m.on_frame(F(0x091, {0x10, 0x42}), 7), RxResult::rejected);
  const auto ev = events(m);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, MasterEventKind::emcy);
  EXPECT_EQ(ev[0].emcy.error_code, 0x4210);
  EXPECT_EQ(ev[0].emcy.error_register, 0x09);
  EXPECT_EQ(ev[0].t_ns, 7);
}

TEST(Master, SdoClientsPerSlaveWithCompletionEvents) {
  Node a(hil::canopen::test::make_test_od(0x11), NodeConfig{0x11, 16});
  Node b(hil::canopen::test::make_test_od(0x12), NodeConfig{0x12, 16});
  a.boot(0);
  b.boot(0);
  drain(a.tx());
  drain(b.tx());
  Master m(MasterConfig{});
  m.add_slave(0x11, 0);
  m.add_slave(0x12, 0);
  EXPECT_EQ(m.sdo(0x13), nullptr);
  const uint8_t v[1] = {0x33};
  ASSERT_TRUE(m.sdo(0x11)->start_download(0x2000, 0, v, 0, m.tx()));
  ASSERT_TRUE(m.sdo(0x12)->start_upload(0x2004, 0, 0, m.tx()));  // segmented, concurrently
  can_frame f{};
  for (int round = 0; round < 10; ++round) {
    while (m.tx().pop(f)) {
      (void)a.on_frame(f, 0);
      (void)b.on_frame(f, 0);
    }
    while (a.tx().pop(f)) (void)m.on_frame(f, 0);
    while (b.tx().pop(f)) (void)m.on_frame(f, 0);
  }
  EXPECT_EQ(a.od().get<uint8_t>(0x2000, 0), 0x33);
  const auto data = m.sdo(0x12)->data();
  EXPECT_EQ(std::string(data.begin(), data.end()), "hello world!");
  const auto ev = events(m);
  ASSERT_EQ(ev.size(), 2u);
  for (const auto& e : ev) {
    EXPECT_EQ(e.kind, MasterEventKind::sdo_finished);
    EXPECT_EQ(e.sdo.outcome, SdoOutcome::success);
  }
  // A timeout is an event too.
  ASSERT_TRUE(m.sdo(0x11)->start_upload(0x2003, 0, 0, m.tx()));
  drain(m.tx());
  m.on_tick(2000 * kMs);
  const auto t = events(m);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].sdo.outcome, SdoOutcome::timeout);
  EXPECT_EQ(t[0].node_id, 0x11);
  const auto abort = drain(m.tx());
  ASSERT_EQ(abort.size(), 1u);
  EXPECT_TRUE(FrameIs(abort[0], 0x611, {0x80, 0x03, 0x20, 0x00, 0x00, 0x00, 0x04, 0x05}));
}

TEST(Master, SyncAndOwnHeartbeat) {
  MasterConfig c;
  c.node_id = 0x7F;
  c.heartbeat_ms = 500;
  c.sync_period_us = 100'000;
  c.sync_overflow = 240;
  Master m(c);
  m.start(0);
  m.on_tick(100 * kMs);
  m.on_tick(200 * kMs);
  m.on_tick(500 * kMs);
  const auto out = drain(m.tx());
  ASSERT_EQ(out.size(), 4u);  // SYNC 1, 2, one SYNC for the 300..500 ms slots, heartbeat
  EXPECT_TRUE(FrameIs(out[0], 0x080, {1}));
  EXPECT_TRUE(FrameIs(out[1], 0x080, {2}));
  EXPECT_TRUE(FrameIs(out[2], 0x080, {3}));
  EXPECT_TRUE(FrameIs(out[3], 0x77F, {0x05}));
  m.produce_sync();
  EXPECT_TRUE(FrameIs(drain(m.tx()).at(0), 0x080, {4}));
  MasterConfig bad;
  bad.heartbeat_ms = 100;  // without a node id
  EXPECT_THROW(Master{bad}, std::invalid_argument);
}
