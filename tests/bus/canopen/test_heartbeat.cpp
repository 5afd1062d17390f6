// Heartbeat producer timing and consumer monitoring: timeouts and their lateness computed from
// pushed-in times, boot-up, state changes, resumption; 0x1016 / 0x1017 in a Node.
#include <gtest/gtest.h>

#include "bus/canopen/heartbeat.hpp"
#include "bus/canopen/node.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"

using namespace hil::canopen;
using hil::canopen::test::drain;
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;

namespace {
constexpr int64_t kMs = 1'000'000;

std::vector<HeartbeatEvent> events_of(HeartbeatEventQueue& q) {
  std::vector<HeartbeatEvent> v;
  HeartbeatEvent e{};
  while (q.pop(e)) v.push_back(e);
  return v;
}
}  // namespace

TEST(HeartbeatProducer, SendsEveryPeriodWithoutDrift) {
  HeartbeatProducer p(9);
  FrameQueue out(16);
  p.start(0, 100);
  EXPECT_FALSE(p.on_tick(99 * kMs, NmtState::pre_operational, out));
  EXPECT_TRUE(p.on_tick(100 * kMs, NmtState::pre_operational, out));
  EXPECT_FALSE(p.on_tick(150 * kMs, NmtState::pre_operational, out));
  EXPECT_TRUE(p.on_tick(230 * kMs, NmtState::operational, out));  // late tick: due time stays 200
  EXPECT_EQ(p.next_due_ns(), 300 * kMs);
  EXPECT_TRUE(p.on_tick(750 * kMs, NmtState::operational, out));  // stalled: restart from now
  EXPECT_EQ(p.next_due_ns(), 850 * kMs);
  const auto f = drain(out);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_TRUE(FrameIs(f[0], 0x709, {0x7F}));
  EXPECT_TRUE(FrameIs(f[1], 0x709, {0x05}));
  p.start(800 * kMs, 0);
  EXPECT_FALSE(p.on_tick(10'000 * kMs, NmtState::operational, out));  // disabled
}

TEST(HeartbeatConsumer, TimeoutLatencyFromPushedTimes) {
  HeartbeatConsumer c(4);
  HeartbeatEventQueue ev(16);
  c.add(0x11, 100);
  c.on_tick(500 * kMs, ev);  // not monitored before the first heartbeat
  EXPECT_TRUE(ev.empty());
  EXPECT_EQ(c.on_frame(F(0x711, {0x05}), 1000 * kMs, ev), RxResult::handled);
  auto e = events_of(ev);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, HeartbeatEventKind::state_changed);
  EXPECT_EQ(e[0].state, NmtState::operational);
  c.on_tick(1100 * kMs, ev);  // exactly at the deadline: not late yet
  EXPECT_TRUE(ev.empty());
  c.on_tick(1130 * kMs, ev);
  e = events_of(ev);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, HeartbeatEventKind::timeout);
  EXPECT_EQ(e[0].node_id, 0x11);
  EXPECT_EQ(e[0].late_ns, 30 * kMs);
  EXPECT_EQ(e[0].t_ns, 1130 * kMs);
  EXPECT_TRUE(c.timed_out(0x11));
  c.on_tick(1500 * kMs, ev);  // reported once
  EXPECT_TRUE(ev.empty());
  // The heartbeat that ends the silence: 445 ms past the 1100 ms deadline.
  EXPECT_EQ(c.on_frame(F(0x711, {0x05}), 1545 * kMs, ev), RxResult::handled);
  e = events_of(ev);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, HeartbeatEventKind::resumed);
  EXPECT_EQ(e[0].late_ns, 445 * kMs);
  EXPECT_FALSE(c.timed_out(0x11));
  EXPECT_EQ(c.timeouts(), 1u);
}

// The stall guard: a gap between checks longer than the guard is time the consumer did not
// watch; the deadlines move by it. Steady checks still find a real silence.
TEST(HeartbeatConsumer, StallGuardIgnoresTheSpanTheConsumerDidNotWatch) {
  HeartbeatConsumer c(4);
  HeartbeatEventQueue ev(16);
  c.add(0x11, 500);
  c.set_stall_guard(100 * kMs);
  EXPECT_EQ(c.on_frame(F(0x711, {0x05}), 1000 * kMs, ev), RxResult::handled);
  (void)events_of(ev);
  c.on_tick(1005 * kMs, ev);
  c.on_tick(1640 * kMs, ev);  // frozen for 635 ms: past the 1500 ms deadline, but unwatched
  EXPECT_TRUE(ev.empty());
  EXPECT_EQ(c.stalls(), 1u);
  EXPECT_EQ(c.on_frame(F(0x711, {0x05}), 1645 * kMs, ev), RxResult::handled);  // the queued heartbeat
  EXPECT_TRUE(events_of(ev).empty());
  // A real silence, watched every 5 ms, is found 500 ms after the last heartbeat.
  bool found = false;
  for (int64_t t = 1650; t <= 2200 && !found; t += 5) {
    c.on_tick(t * kMs, ev);
    const auto e = events_of(ev);
    found = !e.empty() && e[0].kind == HeartbeatEventKind::timeout;
    if (found) EXPECT_EQ(t, 2150);
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(c.stalls(), 1u);
}

// The heartbeat's age comes from when it was heard, whatever the stall guard did to the deadline.
TEST(HeartbeatConsumer, LastHeardIsWhenTheLastFrameCame) {
  HeartbeatConsumer c(4);
  HeartbeatEventQueue ev(16);
  c.add(0x11, 500);
  c.set_stall_guard(100 * kMs);
  EXPECT_FALSE(c.last_heard_ns(0x11).has_value());  // nothing heard yet
  EXPECT_FALSE(c.last_heard_ns(0x22).has_value());  // not tracked
  EXPECT_EQ(c.on_frame(F(0x711, {0x00}), 900 * kMs, ev), RxResult::handled);  // boot-up
  EXPECT_EQ(c.last_heard_ns(0x11), 900 * kMs);
  EXPECT_EQ(c.on_frame(F(0x711, {0x05}), 1000 * kMs, ev), RxResult::handled);
  c.on_tick(1005 * kMs, ev);
  c.on_tick(1640 * kMs, ev);  // a stall: the deadline moves, the time heard does not
  EXPECT_EQ(c.stalls(), 1u);
  EXPECT_EQ(c.last_heard_ns(0x11), 1000 * kMs);
  EXPECT_EQ(c.on_frame(F(0x711, {0x05}), 1700 * kMs, ev), RxResult::handled);
  EXPECT_EQ(c.last_heard_ns(0x11), 1700 * kMs);
}

TEST(HeartbeatConsumer, BootUpAndStateChanges) {
  HeartbeatConsumer c(4);
  HeartbeatEventQueue ev(16);
  c.add(0x12, 50);
  EXPECT_EQ(c.state(0x12), std::nullopt);
  ASSERT_EQ(c.on_frame(F(0x712, {0x00}), 0, ev), RxResult::handled);
  auto e = events_of(ev);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, HeartbeatEventKind::boot_up);
  EXPECT_EQ(c.state(0x12), NmtState::pre_operational);
  c.on_tick(1000 * kMs, ev);  // boot-up alone does not start monitoring
  EXPECT_TRUE(ev.empty());
  ASSERT_EQ(c.on_frame(F(0x712, {0x7F}), 1000 * kMs, ev), RxResult::handled);
  EXPECT_TRUE(ev.empty());  // same state as after boot-up, no event
  ASSERT_EQ(c.on_frame(F(0x712, {0x05}), 1040 * kMs, ev), RxResult::handled);
  e = events_of(ev);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].previous, NmtState::pre_operational);
  EXPECT_EQ(e[0].state, NmtState::operational);
  ASSERT_EQ(c.on_frame(F(0x712, {0x00}), 1060 * kMs, ev), RxResult::handled);  // unexpected reset
  e = events_of(ev);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, HeartbeatEventKind::boot_up);
  EXPECT_EQ(e[0].previous, NmtState::operational);
}

TEST(HeartbeatConsumer, IgnoresUntrackedAndRejectsMalformed) {
  HeartbeatConsumer c(2);
  HeartbeatEventQueue ev(4);
  c.add(0x11, 0);  // state only
  EXPECT_EQ(c.on_frame(F(0x713, {0x05}), 0, ev), RxResult::ignored);
  EXPECT_EQ(c.on_frame(F(0x211, {0x05}), 0, ev), RxResult::ignored);
  EXPECT_EQ(c.on_frame(F(0x711, {0x05, 0x00}), 0, ev), RxResult::rejected);
  EXPECT_EQ(c.on_frame(F(0x711, {0x42}), 0, ev), RxResult::rejected);
  EXPECT_EQ(c.on_frame(F(0x711, {0x04}), 0, ev), RxResult::handled);
  c.on_tick(1'000'000 * kMs, ev);  // consumer time 0: never times out
  EXPECT_EQ(events_of(ev).size(), 1u);
  EXPECT_EQ(c.state(0x11), NmtState::stopped);
  EXPECT_THROW(c.add(0x11, 10), std::invalid_argument);
  EXPECT_THROW(c.add(0, 10), std::invalid_argument);
  c.add(0x12, 10);
  EXPECT_THROW(c.add(0x13, 10), std::invalid_argument);  // full
  EXPECT_FALSE(c.set(0x14, 10));
  EXPECT_TRUE(c.set(0x12, 0, true));
  EXPECT_TRUE(c.set(0x14, 10));
}

TEST(HeartbeatConsumer, FullEventQueueDropsAndCounts) {
  HeartbeatConsumer c(3);
  HeartbeatEventQueue ev(1);
  for (uint8_t id = 1; id <= 3; ++id) c.add(id, 10);
  for (uint8_t id = 1; id <= 3; ++id)
    (void)c.on_frame(encode_heartbeat(id, NmtState::operational), 0, ev);
  EXPECT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev.dropped(), 2u);
}

namespace {
struct HbApp : NodeApplication {
  std::vector<HeartbeatEvent> events;
  void on_heartbeat_event(const HeartbeatEvent& e) noexcept override { events.push_back(e); }
};

void sdo_download_u32(Node& n, uint16_t index, uint8_t sub, uint32_t v, int64_t t) {
  (void)n.on_frame(
      F(0x600 + n.node_id(), {0x23, static_cast<uint8_t>(index), static_cast<uint8_t>(index >> 8),
                              sub, static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                              static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)}),
      t);
}
}  // namespace

TEST(NodeHeartbeat, ProducerTimeWrittenBySdoRestartsTheTimer) {
  Node n(hil::canopen::test::make_test_od(5), NodeConfig{5, 32}, nullptr);
  n.boot(0);
  drain(n.tx());
  (void)n.on_frame(F(0x605, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0}), 10 * kMs);  // 100 ms
  auto out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x585, {0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}));
  n.on_tick(109 * kMs);
  EXPECT_TRUE(drain(n.tx()).empty());
  n.on_tick(110 * kMs);
  out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x705, {0x7F}));
}

TEST(NodeHeartbeat, ConsumerEntryBySdoMonitorsAndRaisesEmcy) {
  HbApp app;
  Node n(hil::canopen::test::make_test_od(5), NodeConfig{5, 32}, &app);
  n.boot(0);
  drain(n.tx());
  sdo_download_u32(n, 0x1016, 1, heartbeat_consumer_entry(0x20, 200), 0);
  ASSERT_EQ(drain(n.tx()).size(), 1u);
  (void)n.on_frame(F(0x720, {0x05}), 1000 * kMs);
  n.on_tick(1250 * kMs);
  auto out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);  // EMCY 0x8130, register 0x11 (generic + communication), node 0x20
  EXPECT_TRUE(FrameIs(out[0], 0x085, {0x30, 0x81, 0x11, 0x20, 0, 0, 0, 0}));
  ASSERT_EQ(app.events.size(), 2u);
  EXPECT_EQ(app.events[1].kind, HeartbeatEventKind::timeout);
  EXPECT_EQ(app.events[1].late_ns, 50 * kMs);
  (void)n.on_frame(F(0x720, {0x05}), 1300 * kMs);
  out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);  // error reset
  EXPECT_TRUE(FrameIs(out[0], 0x085, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0}));
  // A second entry for the same node is refused.
  sdo_download_u32(n, 0x1016, 2, heartbeat_consumer_entry(0x20, 300), 1400 * kMs);
  out = drain(n.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x585, {0x80, 0x16, 0x10, 0x02, 0x30, 0x00, 0x09, 0x06}));
}
