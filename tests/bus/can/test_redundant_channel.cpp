// Two buses as one channel (bus redundancy): the selected bus carries send(), send_on() picks
// one, receive() hears both and says which, selection moves at run time. On two userspace
// buses (their servers on threads of this process).

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "bus/can/frame.hpp"
#include "bus/can/redundant_channel.hpp"
#include "bus/can/sim_bus.hpp"

namespace hil::can {
namespace {

class Bus {
 public:
  explicit Bus(const std::string& name) : server_(name), thread_([this] { server_.run(stop_); }) {}
  ~Bus() {
    stop_ = true;
    thread_.join();
  }
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;
  SimBusServer& server() { return server_; }

 private:
  std::atomic<bool> stop_{false};
  SimBusServer server_;
  std::thread thread_;
};

std::string name(const char* what) { return std::string("red-") + what + "-" + std::to_string(::getpid()); }

TEST(RedundantChannel, TalksOnTheSelectedBusAndHearsBoth) {
  Bus a(name("a")), b(name("b"));
  RedundantChannel pair(open_channel("sim:" + name("a")), open_channel("sim:" + name("b")));
  auto on_a = open_channel("sim:" + name("a"));
  auto on_b = open_channel("sim:" + name("b"));
  EXPECT_EQ(pair.name(), "sim:" + name("a") + "|sim:" + name("b"));
  EXPECT_EQ(pair.selected(), 0);
  RxFrame rx{};

  ASSERT_EQ(pair.send(make_frame(0x181, {1})), Status::ok);
  ASSERT_EQ(on_a->receive(rx, 2000), Status::ok);
  EXPECT_EQ(frame_to_string(rx.frame), "181#01");
  EXPECT_EQ(on_b->receive(rx, 100), Status::timeout);  // not on the other bus

  ASSERT_EQ(pair.send_on(1, make_frame(0x701, {5})), Status::ok);  // a heartbeat on bus 1 too
  ASSERT_EQ(on_b->receive(rx, 2000), Status::ok);
  EXPECT_EQ(frame_to_string(rx.frame), "701#05");

  pair.select(1);
  EXPECT_EQ(pair.selected(), 1);
  ASSERT_EQ(pair.send(make_frame(0x080, {7})), Status::ok);
  ASSERT_EQ(on_b->receive(rx, 2000), Status::ok);
  EXPECT_EQ(frame_to_string(rx.frame), "080#07");
  EXPECT_EQ(on_a->receive(rx, 100), Status::timeout);

  // Both buses heard, each frame tagged with its bus, whichever is selected.
  ASSERT_EQ(on_a->send(make_frame(0x711, {5})), Status::ok);
  ASSERT_EQ(on_b->send(make_frame(0x712, {5})), Status::ok);
  int seen = 0;
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(pair.receive(rx, 2000), Status::ok);
    if (rx.frame.can_id == 0x711) {
      EXPECT_EQ(rx.bus, 0);
      seen |= 1;
    } else {
      EXPECT_EQ(rx.frame.can_id, 0x712u);
      EXPECT_EQ(rx.bus, 1);
      seen |= 2;
    }
  }
  EXPECT_EQ(seen, 3);
  EXPECT_EQ(pair.receive(rx, 50), Status::timeout);
  const ChannelStats st = pair.stats();
  EXPECT_EQ(st.tx_frames, 3u);
  EXPECT_EQ(st.rx_frames, 2u);
}

TEST(RedundantChannel, FiltersApplyToBothBuses) {
  Bus a(name("fa")), b(name("fb"));
  RedundantChannel pair(open_channel("sim:" + name("fa")), open_channel("sim:" + name("fb")));
  const can_filter hb[] = {{0x700, 0x780 | CAN_EFF_FLAG | CAN_RTR_FLAG}};
  pair.set_filters(hb);
  auto on_a = open_channel("sim:" + name("fa"));
  auto on_b = open_channel("sim:" + name("fb"));
  ASSERT_EQ(on_a->send(make_frame(0x181, {1})), Status::ok);
  ASSERT_EQ(on_b->send(make_frame(0x182, {1})), Status::ok);
  ASSERT_EQ(on_b->send(make_frame(0x712, {5})), Status::ok);
  RxFrame rx{};
  ASSERT_EQ(pair.receive(rx, 2000), Status::ok);
  EXPECT_EQ(rx.frame.can_id, 0x712u);
  EXPECT_EQ(rx.bus, 1);
  EXPECT_EQ(pair.receive(rx, 100), Status::timeout);
}

// A bus whose medium is down (can_bus_loss) is silent; the other goes on.
TEST(RedundantChannel, ALostBusLeavesTheOther) {
  Bus a(name("la")), b(name("lb"));
  RedundantChannel pair(open_channel("sim:" + name("la")), open_channel("sim:" + name("lb")));
  auto on_a = open_channel("sim:" + name("la"));
  auto on_b = open_channel("sim:" + name("lb"));
  a.server().set_medium_down(true);
  ASSERT_EQ(on_a->send(make_frame(0x711, {5})), Status::ok);
  ASSERT_EQ(on_b->send(make_frame(0x711, {5})), Status::ok);
  RxFrame rx{};
  ASSERT_EQ(pair.receive(rx, 2000), Status::ok);
  EXPECT_EQ(rx.bus, 1);
  EXPECT_EQ(pair.receive(rx, 100), Status::timeout);
  EXPECT_EQ(a.server().stats().lost_medium_down, 1u);
  a.server().set_medium_down(false);
  ASSERT_EQ(on_a->send(make_frame(0x711, {5})), Status::ok);
  ASSERT_EQ(pair.receive(rx, 2000), Status::ok);
  EXPECT_EQ(rx.bus, 0);
}

}  // namespace
}  // namespace hil::can
