// The fault channel (bus/can/fault_channel.hpp) over a real userspace bus: frames really sent
// through a SimBusServer, dropped / delayed / corrupted by rules, in both directions, and the
// same frames hit on every run with the same seed.

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bus/can/fault_channel.hpp"
#include "bus/can/frame.hpp"
#include "bus/can/sim_bus.hpp"

namespace hil::can {
namespace {

std::string unique_bus() {
  static int counter = 0;
  return "fc" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

class Bus {
 public:
  Bus() : name_(unique_bus()), server_(std::make_unique<SimBusServer>(name_)), thread_([this] { server_->run(stop_); }) {}
  ~Bus() {
    stop_ = true;
    thread_.join();
  }
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;
  [[nodiscard]] std::unique_ptr<Channel> open() const { return open_channel("sim:" + name_); }

 private:
  std::string name_;
  std::atomic<bool> stop_{false};
  std::unique_ptr<SimBusServer> server_;
  std::thread thread_;
};

can_frame frame(uint32_t id, uint8_t n) { return make_frame(id, {n, 0x55, 0xAA, 0, 0, 0, 0, n}); }

// Everything `ch` receives within `ms` of quiet.
std::vector<RxFrame> drain(Channel& ch, int ms = 150) {
  std::vector<RxFrame> out;
  RxFrame r{};
  while (ch.receive(r, ms) == Status::ok) out.push_back(r);
  return out;
}

FrameFaultRule rule(FrameFaultKind k, double fraction, std::initializer_list<uint32_t> ids = {}) {
  FrameFaultRule r;
  r.kind = k;
  r.fraction = fraction;
  r.seed = 42;
  for (uint32_t id : ids) r.ids[r.id_count++] = id;
  return r;
}

TEST(FaultChannel, WithoutRulesEveryFramePassesUnchangedBothWays) {
  Bus bus;
  FaultChannel gw(bus.open());
  auto dev = bus.open();
  for (uint8_t i = 0; i < 20; ++i) ASSERT_EQ(gw.send(frame(0x211, i)), Status::ok);
  for (uint8_t i = 0; i < 20; ++i) ASSERT_EQ(dev->send(frame(0x191, i)), Status::ok);
  const auto at_dev = drain(*dev);
  const auto at_gw = drain(gw);
  ASSERT_EQ(at_dev.size(), 20u);
  ASSERT_EQ(at_gw.size(), 20u);
  for (uint8_t i = 0; i < 20; ++i) {
    EXPECT_EQ(frame_to_string(at_dev[i].frame), frame_to_string(frame(0x211, i)));
    EXPECT_EQ(frame_to_string(at_gw[i].frame), frame_to_string(frame(0x191, i)));
  }
  EXPECT_EQ(gw.fault_stats().dropped + gw.fault_stats().corrupted + gw.fault_stats().delayed, 0u);
}

TEST(FaultChannel, DropAllOfListedIdsOnlyInTheRuleDirections) {
  Bus bus;
  FaultChannel gw(bus.open());
  auto dev = bus.open();
  auto r = rule(FrameFaultKind::drop, 1.0, {0x191});
  r.directions = kRx;
  const int slot = gw.add_rule(r);
  ASSERT_GE(slot, 0);
  for (uint8_t i = 0; i < 10; ++i) {
    ASSERT_EQ(dev->send(frame(0x191, i)), Status::ok);
    ASSERT_EQ(dev->send(frame(0x711, i)), Status::ok);
    ASSERT_EQ(gw.send(frame(0x191, i)), Status::ok);  // tx: not in the rule's directions
  }
  const auto at_gw = drain(gw);
  ASSERT_EQ(at_gw.size(), 10u);
  for (const auto& f : at_gw) EXPECT_EQ(f.frame.can_id, 0x711u);
  EXPECT_EQ(drain(*dev).size(), 10u);
  EXPECT_EQ(gw.fault_stats().dropped, 10u);
  // Cleared: frames pass again.
  gw.remove_rule(slot);
  EXPECT_EQ(gw.active_rules(), 0u);
  ASSERT_EQ(dev->send(frame(0x191, 99)), Status::ok);
  EXPECT_EQ(drain(gw).size(), 1u);
}

TEST(FaultChannel, TxDropMeansNoNodeSeesTheFrame) {
  Bus bus;
  FaultChannel gw(bus.open());
  auto a = bus.open(), b = bus.open();
  ASSERT_GE(gw.add_rule(rule(FrameFaultKind::drop, 1.0, {0x211})), 0);
  for (uint8_t i = 0; i < 5; ++i) {
    ASSERT_EQ(gw.send(frame(0x211, i)), Status::ok);
    ASSERT_EQ(gw.send(frame(0x080, i)), Status::ok);
  }
  for (auto* ch : {a.get(), b.get()}) {
    const auto got = drain(*ch);
    ASSERT_EQ(got.size(), 5u);
    for (const auto& f : got) EXPECT_EQ(f.frame.can_id, 0x080u);
  }
}

TEST(FaultChannel, InvertedIdsHitEverythingButThem) {
  Bus bus;
  FaultChannel gw(bus.open());
  auto dev = bus.open();
  auto r = rule(FrameFaultKind::drop, 1.0, {0x080});
  r.invert_ids = true;
  ASSERT_GE(gw.add_rule(r), 0);
  for (uint8_t i = 0; i < 5; ++i) {
    ASSERT_EQ(gw.send(frame(0x080, i)), Status::ok);
    ASSERT_EQ(gw.send(frame(0x211, i)), Status::ok);
  }
  const auto got = drain(*dev);
  ASSERT_EQ(got.size(), 5u);
  for (const auto& f : got) EXPECT_EQ(f.frame.can_id, 0x080u);
}

// The frames a fraction hits, as the indices of the received sequence.
std::vector<int> dropped_indices(double fraction, uint64_t seed, bool interleave_other_id) {
  Bus bus;
  FaultChannel gw(bus.open());
  auto dev = bus.open();
  auto r = rule(FrameFaultKind::drop, fraction, {0x191});
  r.seed = seed;
  EXPECT_GE(gw.add_rule(r), 0);
  for (int i = 0; i < 200; ++i) {
    can_frame f = frame(0x191, 0);
    f.data[0] = static_cast<uint8_t>(i);
    f.data[1] = static_cast<uint8_t>(i >> 8);
    EXPECT_EQ(dev->send(f), Status::ok);
    if (interleave_other_id && i % 3 == 0) {
      EXPECT_EQ(dev->send(frame(0x711, 5)), Status::ok);
    }
    if (i % 50 == 49) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // no overrun
  }
  std::vector<bool> seen(200, false);
  for (const auto& f : drain(gw)) {
    if (f.frame.can_id == 0x191) seen[f.frame.data[0] | (f.frame.data[1] << 8)] = true;
  }
  std::vector<int> out;
  for (int i = 0; i < 200; ++i) {
    if (!seen[static_cast<std::size_t>(i)]) out.push_back(i);
  }
  return out;
}

TEST(FaultChannel, FractionIsRoughlyKeptAndRepeatsExactlyWithTheSeed) {
  const auto a = dropped_indices(0.25, 7, false);
  const auto b = dropped_indices(0.25, 7, true);  // other identifiers in between change nothing
  const auto c = dropped_indices(0.25, 8, false);
  EXPECT_GT(a.size(), 25u);  // 50 expected; binomial(200, 0.25) is within [25, 75] all but ~1e-6 of the time
  EXPECT_LT(a.size(), 75u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(FaultChannel, CorruptFlipsExactlyTheAskedBitsOfThePayloadOnly) {
  Bus bus;
  FaultChannel gw(bus.open());
  auto dev = bus.open();
  auto r = rule(FrameFaultKind::corrupt, 1.0, {0x191});
  r.bits = 3;
  ASSERT_GE(gw.add_rule(r), 0);
  for (uint8_t i = 0; i < 20; ++i) ASSERT_EQ(dev->send(frame(0x191, i)), Status::ok);
  ASSERT_EQ(dev->send(make_frame(0x191, std::initializer_list<uint8_t>{})), Status::ok);  // no payload: passes
  const auto got = drain(gw);
  ASSERT_EQ(got.size(), 21u);
  for (uint8_t i = 0; i < 20; ++i) {
    const can_frame want = frame(0x191, i);
    EXPECT_EQ(got[i].frame.can_id, want.can_id);
    EXPECT_EQ(got[i].frame.can_dlc, want.can_dlc);
    int flipped = 0;
    for (int b = 0; b < 8; ++b) flipped += std::popcount(static_cast<unsigned>(got[i].frame.data[b] ^ want.data[b]));
    EXPECT_EQ(flipped, 3) << frame_to_string(got[i].frame);
  }
  EXPECT_EQ(got[20].frame.can_dlc, 0);
  EXPECT_EQ(gw.fault_stats().corrupted, 20u);
  // One bit more than the payload has: all of it flips.
  can_frame one = make_frame(0x191, {0x0F});
  r.bits = 64;
  EXPECT_EQ(corrupt_payload(one, 64, 1, kRx, 0), 8u);
  EXPECT_EQ(one.data[0], 0xF0);
}

TEST(FaultChannel, DelayHoldsFramesInOrderBothWays) {
  Bus bus;
  FaultChannel gw(bus.open());
  auto dev = bus.open();
  auto r = rule(FrameFaultKind::delay, 1.0, {0x191, 0x211});
  r.delay_ns = 200'000'000;
  ASSERT_GE(gw.add_rule(r), 0);
  for (uint8_t i = 0; i < 5; ++i) {
    ASSERT_EQ(dev->send(frame(0x191, i)), Status::ok);
    ASSERT_EQ(gw.send(frame(0x211, i)), Status::ok);
  }
  ASSERT_EQ(dev->send(frame(0x711, 0)), Status::ok);  // not delayed: overtakes them
  RxFrame rx{};
  // Nothing delayed is there at once (no timing asserted beyond "not before its delay").
  ASSERT_EQ(gw.receive(rx, 50), Status::ok);
  EXPECT_EQ(rx.frame.can_id, 0x711u);
  EXPECT_EQ(gw.receive(rx, 0), Status::timeout);
  EXPECT_EQ(dev->receive(rx, 0), Status::timeout);
  // Then all of them, in order: rx ones from receive(); tx ones released while receiving.
  std::vector<RxFrame> at_gw;
  while (at_gw.size() < 5 && gw.receive(rx, 2000) == Status::ok) at_gw.push_back(rx);
  ASSERT_EQ(at_gw.size(), 5u);
  for (uint8_t i = 0; i < 5; ++i) EXPECT_EQ(at_gw[i].frame.data[0], i);
  const auto at_dev = drain(*dev, 500);
  ASSERT_EQ(at_dev.size(), 5u);
  for (uint8_t i = 0; i < 5; ++i) EXPECT_EQ(at_dev[i].frame.data[0], i);
  EXPECT_EQ(gw.fault_stats().delayed, 10u);
}

TEST(FaultChannel, MalformedRulesAndTooManyRulesAreRefused) {
  Bus bus;
  FaultChannel gw(bus.open());
  auto r = rule(FrameFaultKind::drop, 1.5);
  EXPECT_EQ(gw.add_rule(r), -1);
  r.fraction = 0.5;
  r.bits = 0;
  EXPECT_EQ(gw.add_rule(r), -1);
  r.bits = 1;
  r.directions = 0;
  EXPECT_EQ(gw.add_rule(r), -1);
  r.directions = kBothDirections;
  r.delay_ns = -1;
  EXPECT_EQ(gw.add_rule(r), -1);
  r.delay_ns = 0;
  for (std::size_t i = 0; i < kMaxFaultRules; ++i) EXPECT_EQ(gw.add_rule(r), static_cast<int>(i));
  EXPECT_EQ(gw.add_rule(r), -1);
  // Invalid frames are refused as by any channel.
  EXPECT_EQ(gw.send(make_frame(0x800, {1})), Status::invalid);
}

}  // namespace
}  // namespace hil::can
