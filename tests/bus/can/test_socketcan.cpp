// SocketCanChannel on a real vcan0 (and vcan1). Skipped on kernels without AF_CAN or without
// vcan0, unless HIL_REQUIRE_VCAN=1 (set by the vcan tier, which runs these inside a VM: ctest -L
// vcan), where a missing interface is a failure. Identifiers are extended ids derived from the
// process id and every receiver filters on them, so other traffic on vcan0 does not interfere;
// the filter cross-check identifies its frames by a payload nonce.

#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "bus/can/bus_load.hpp"
#include "bus/can/frame.hpp"
#include "bus/can/socketcan_channel.hpp"

namespace hil::can {
namespace {

constexpr const char* kSkip = "kernel has no AF_CAN; the vcan tier runs these in a VM";

bool vcan_required() {
  const char* v = std::getenv("HIL_REQUIRE_VCAN");
  return v != nullptr && std::string(v) == "1";
}

// Skips (or, under HIL_REQUIRE_VCAN=1, fails) unless the kernel has SocketCAN and `iface`.
#define HIL_REQUIRE_IFACE(iface)                                                          \
  do {                                                                                    \
    if (!kernel_has_socketcan()) {                                                        \
      if (vcan_required()) FAIL() << "HIL_REQUIRE_VCAN=1 but the kernel has no AF_CAN";   \
      GTEST_SKIP() << kSkip;                                                              \
    }                                                                                     \
    if (::if_nametoindex(iface) == 0) {                                                   \
      if (vcan_required()) FAIL() << "HIL_REQUIRE_VCAN=1 but there is no " << (iface);    \
      GTEST_SKIP() << "no " << (iface) << " interface; the vcan tier runs these in a VM"; \
    }                                                                                     \
  } while (false)

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

class SocketCan : public ::testing::Test {
 protected:
  void SetUp() override {
    HIL_REQUIRE_IFACE("vcan0");
    base_ = CAN_EFF_FLAG | ((static_cast<canid_t>(::getpid()) & 0xFFFFF) << 8);
    a_ = open_channel("socketcan:vcan0");
    b_ = open_channel("socketcan:vcan0");
    const std::vector<can_filter> mine = {{base_, CAN_EFF_FLAG | (CAN_EFF_MASK & ~0xFFU)}};
    a_->set_filters(mine);
    b_->set_filters(mine);
  }

  canid_t id(canid_t low) const { return base_ | (low & 0xFF); }

  canid_t base_ = 0;
  std::unique_ptr<Channel> a_;
  std::unique_ptr<Channel> b_;
};

TEST_F(SocketCan, FrameReachesTheOtherChannelNotTheSender) {
  EXPECT_EQ(a_->name(), "socketcan:vcan0");
  const std::int64_t before = realtime_ns();
  ASSERT_EQ(a_->send(make_frame(id(1), {0xDE, 0xAD})), Status::ok);
  RxFrame rx{};
  ASSERT_EQ(b_->receive(rx, 2000), Status::ok);
  const std::int64_t after = realtime_ns();
  EXPECT_EQ(rx.frame.can_id, id(1));
  ASSERT_EQ(rx.frame.can_dlc, 2);
  EXPECT_EQ(rx.frame.data[1], 0xAD);
  EXPECT_GE(rx.t_ns, before - 1'000'000'000);  // SO_TIMESTAMPNS, CLOCK_REALTIME
  EXPECT_LE(rx.t_ns, after + 1'000'000'000);
  EXPECT_EQ(a_->receive(rx, 100), Status::timeout);  // CAN_RAW_RECV_OWN_MSGS is off
  EXPECT_EQ(a_->stats().tx_frames, 1u);
  EXPECT_EQ(b_->stats().rx_frames, 1u);
}

TEST_F(SocketCan, ManyFramesInOrderAndPollableFd) {
  for (std::uint8_t i = 0; i < 50; ++i) ASSERT_EQ(a_->send(make_frame(id(2), {i})), Status::ok);
  for (std::uint8_t i = 0; i < 50; ++i) {
    pollfd p{b_->fd(), POLLIN, 0};
    ASSERT_EQ(::poll(&p, 1, 2000), 1);
    RxFrame rx{};
    ASSERT_EQ(b_->receive(rx, 0), Status::ok);
    EXPECT_EQ(rx.frame.data[0], i);
  }
}

TEST_F(SocketCan, KernelFiltersFollowCanRawFilter) {
  const std::vector<can_filter> only3 = {{id(3), CAN_EFF_FLAG | CAN_EFF_MASK}};
  b_->set_filters(only3);
  ASSERT_EQ(a_->send(make_frame(id(4), {})), Status::ok);
  ASSERT_EQ(a_->send(make_frame(id(3), {})), Status::ok);
  RxFrame rx{};
  ASSERT_EQ(b_->receive(rx, 2000), Status::ok);
  EXPECT_EQ(rx.frame.can_id, id(3));
  const std::vector<can_filter> three_or_seven = {{id(3), CAN_EFF_FLAG | CAN_EFF_MASK},
                                                  {id(7), CAN_EFF_FLAG | CAN_EFF_MASK}};
  b_->set_filters(three_or_seven);
  for (canid_t low : {4U, 3U, 8U, 7U}) ASSERT_EQ(a_->send(make_frame(id(low), {})), Status::ok);
  ASSERT_EQ(b_->receive(rx, 2000), Status::ok);
  EXPECT_EQ(rx.frame.can_id, id(3));
  ASSERT_EQ(b_->receive(rx, 2000), Status::ok);
  EXPECT_EQ(rx.frame.can_id, id(7));
  b_->set_filters({});  // receive nothing
  ASSERT_EQ(a_->send(make_frame(id(3), {})), Status::ok);
  EXPECT_EQ(b_->receive(rx, 200), Status::timeout);
}

TEST_F(SocketCan, ErrorFilterSelectsErrorFrames) {
  // vcan loops back any frame, including error frames written by a raw socket; the channel's own
  // send() refuses error frames, so inject through a plain socket.
  const UniqueFd raw(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
  ASSERT_TRUE(raw.valid());
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex("vcan0"));
  ASSERT_EQ(::bind(raw.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)), 0);
  b_->set_filters({});  // data frames from elsewhere cannot interfere
  b_->set_error_filter(CAN_ERR_BUSOFF);
  a_->set_error_filter(0);
  const can_frame crtl = make_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, {0, 0, 0, 0, 0, 0, 0, 0});
  const can_frame busoff = make_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0});
  ASSERT_EQ(::write(raw.get(), &crtl, sizeof(crtl)), static_cast<ssize_t>(sizeof(crtl)));
  ASSERT_EQ(::write(raw.get(), &busoff, sizeof(busoff)), static_cast<ssize_t>(sizeof(busoff)));
  RxFrame rx{};
  ASSERT_EQ(b_->receive(rx, 2000), Status::ok);
  EXPECT_EQ(rx.frame.can_id, CAN_ERR_FLAG | CAN_ERR_BUSOFF);
  EXPECT_EQ(a_->receive(rx, 200), Status::timeout);
}

TEST_F(SocketCan, InvalidFramesAreRefused) {
  can_frame f = make_frame(id(6), {});
  f.can_dlc = 9;
  EXPECT_EQ(a_->send(f), Status::invalid);
  EXPECT_EQ(a_->send(make_frame(0x800, {})), Status::invalid);
  EXPECT_EQ(a_->stats().tx_frames, 0u);
}

TEST_F(SocketCan, KernelTimestampsAreOrderedAndWithinTheExchange) {
  // SO_TIMESTAMPNS stamps each frame when the kernel queues it for the receiver: after the
  // first send() began and before the last receive() returned, on the same CLOCK_REALTIME.
  const std::int64_t before = realtime_ns();
  for (std::uint8_t i = 0; i < 20; ++i) ASSERT_EQ(a_->send(make_frame(id(9), {i})), Status::ok);
  std::vector<std::int64_t> stamps;
  for (std::uint8_t i = 0; i < 20; ++i) {
    RxFrame rx{};
    ASSERT_EQ(b_->receive(rx, 2000), Status::ok);
    EXPECT_EQ(rx.frame.data[0], i);
    stamps.push_back(rx.t_ns);
  }
  const std::int64_t after = realtime_ns();
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    EXPECT_GE(stamps[i], before) << i;
    EXPECT_LE(stamps[i], after) << i;
    if (i > 0) {
      EXPECT_GE(stamps[i], stamps[i - 1]) << "stamps follow the receive order";
    }
  }
}

TEST_F(SocketCan, FullReceiveQueueIsCountedAsRxDropped) {
  // b_ does not read while a_ sends far more than b_'s socket buffer holds; the kernel drops the
  // excess for b_. SO_RXQ_OVFL reports the socket's drop count as it was when a frame was
  // queued, so the frames queued before the first drop carry none: the count arrives with the
  // first frame queued after the drain (here a marker).
  std::uint32_t sent = 0;
  for (std::uint32_t i = 0; i < 5000; ++i) {
    const can_frame f =
        make_frame(id(11), {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8)});
    Status st = a_->send(f);
    for (int retry = 0; st == Status::error && retry < 1000; ++retry) {
      pollfd p{a_->fd(), POLLOUT, 0};
      (void)::poll(&p, 1, 10);
      st = a_->send(f);
    }
    ASSERT_EQ(st, Status::ok) << "frame " << i;
    ++sent;
  }
  std::uint32_t got = 0;
  std::uint32_t last_seq = 0;
  RxFrame rx{};
  while (b_->receive(rx, 500) == Status::ok) {
    const std::uint32_t seq =
        rx.frame.data[0] | (static_cast<std::uint32_t>(rx.frame.data[1]) << 8);
    EXPECT_TRUE(got == 0 || seq > last_seq) << "order kept across drops";
    last_seq = seq;
    ++got;
  }
  EXPECT_LT(got, sent);
  EXPECT_EQ(b_->stats().rx_dropped, 0u) << "no count yet: only queued-before-drop frames read";
  ASSERT_EQ(a_->send(make_frame(id(13), {})), Status::ok);
  ASSERT_EQ(b_->receive(rx, 2000), Status::ok);
  EXPECT_EQ(rx.frame.can_id, id(13));
  EXPECT_GT(b_->stats().rx_dropped, 0u);
  EXPECT_EQ(got + b_->stats().rx_dropped, sent) << "every frame either received or counted";
}

TEST_F(SocketCan, RemoteAndExtendedFramesPassThrough) {
  can_frame rtr = make_frame(id(12) | CAN_RTR_FLAG, {});
  rtr.can_dlc = 4;
  ASSERT_EQ(a_->send(rtr), Status::ok);
  RxFrame rx{};
  ASSERT_EQ(b_->receive(rx, 2000), Status::ok);
  EXPECT_EQ(rx.frame.can_id, id(12) | CAN_RTR_FLAG);
  EXPECT_EQ(rx.frame.can_dlc, 4);
  EXPECT_EQ(frame_bits(rx.frame), 80u);  // a remote frame carries no data on the wire
}

// The kernel is the reference for CAN_RAW_FILTER: for a table of filter sets and frames,
// what a real socket delivers must be exactly what filter_match() (the userspace bus's
// filtering) accepts.
TEST(SocketCanFilters, KernelAgreesWithFilterMatch) {
  HIL_REQUIRE_IFACE("vcan0");
  auto tx = open_channel("socketcan:vcan0");
  auto rx = open_channel("socketcan:vcan0");
  auto all = open_channel("socketcan:vcan0");  // sees everything: tells when the kernel is done
  const std::uint32_t nonce = static_cast<std::uint32_t>(::getpid());

  std::vector<can_frame> frames;
  for (canid_t id : {0x000U, 0x080U, 0x100U, 0x123U, 0x191U, 0x211U, 0x7FFU}) {
    frames.push_back(make_frame(id, {}));
    frames.push_back(make_frame(id | CAN_RTR_FLAG, {}));
    frames.push_back(make_frame(id | CAN_EFF_FLAG, {}));
    frames.push_back(make_frame((id << 18) | CAN_EFF_FLAG, {}));
  }
  frames.push_back(make_frame(0x1FFFFFFF | CAN_EFF_FLAG, {}));
  frames.push_back(make_frame(0x00000123 | CAN_EFF_FLAG | CAN_RTR_FLAG, {}));
  for (std::size_t i = 0; i < frames.size(); ++i) {  // payload: nonce + index
    frames[i].can_dlc = 8;
    for (int k = 0; k < 4; ++k) frames[i].data[k] = static_cast<std::uint8_t>(nonce >> (8 * k));
    frames[i].data[4] = static_cast<std::uint8_t>(i);
  }

  const std::vector<std::vector<can_filter>> sets = {
      {{0, 0}},                                                 // kernel default
      {{0x123, CAN_SFF_MASK}},                                  // id bits only
      {{0x123, CAN_SFF_MASK | CAN_EFF_FLAG}},                   // standard 0x123 only
      {{0x123, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}},    // data 0x123 only
      {{0x123 | CAN_EFF_FLAG, CAN_EFF_MASK | CAN_EFF_FLAG}},    // extended 0x123 only
      {{0x100, 0x700}},                                         // a range
      {{0x123 | CAN_INV_FILTER, CAN_SFF_MASK | CAN_EFF_FLAG}},  // all but 0x123
      {{0x080, CAN_SFF_MASK | CAN_EFF_FLAG}, {0x191, 0x7FE}},   // two filters
      {{CAN_EFF_FLAG, CAN_EFF_FLAG}},                           // any extended
      {{CAN_RTR_FLAG, CAN_RTR_FLAG}},                           // any remote
      {{0x7FF, CAN_EFF_FLAG | 0x7FF}},                          // SFF-only filter quirk
  };
  for (std::size_t s = 0; s < sets.size(); ++s) {
    rx->set_filters(sets[s]);
    for (const can_frame& f : frames) ASSERT_EQ(tx->send(f), Status::ok);
    // `all` has the default filter; once it has the last frame, the kernel has delivered every
    // frame to every socket (one delivery pass per frame, in order).
    std::size_t seen = 0;
    RxFrame r{};
    while (seen < frames.size() && all->receive(r, 2000) == Status::ok) {
      if (r.frame.can_dlc == 8 && r.frame.data[0] == frames[0].data[0] &&
          r.frame.data[1] == frames[0].data[1] && r.frame.data[2] == frames[0].data[2] &&
          r.frame.data[3] == frames[0].data[3]) {
        ++seen;
      }
    }
    ASSERT_EQ(seen, frames.size()) << "filter set " << s;
    std::set<std::size_t> got;
    while (rx->receive(r, 0) == Status::ok) {
      if (r.frame.can_dlc == 8 && std::equal(r.frame.data, r.frame.data + 4, frames[0].data)) {
        got.insert(r.frame.data[4]);
      }
    }
    for (std::size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(got.count(i) == 1, filter_match(frames[i], sets[s]))
          << "filter set " << s << ", frame " << frame_to_string(frames[i]);
    }
  }
}

TEST(SocketCanAuto, AutoResolvesToVcan0) {
  HIL_REQUIRE_IFACE("vcan0");
  EXPECT_EQ(resolve_spec("auto"), "socketcan:vcan0");
  EXPECT_EQ(open_channel("auto")->name(), "socketcan:vcan0");
}

// Bus A / bus B: two interfaces are two buses. A channel bound to vcan1 sees nothing of vcan0's
// traffic, and the other way round. A marker sent on each bus after the traffic on the other
// proves the order: had a foreign frame leaked through, it would have come before the marker.
TEST(SocketCanBuses, Vcan1DoesNotSeeVcan0TrafficAndBack) {
  HIL_REQUIRE_IFACE("vcan0");
  HIL_REQUIRE_IFACE("vcan1");
  auto a0 = open_channel("socketcan:vcan0");
  auto b0 = open_channel("socketcan:vcan0");
  auto a1 = open_channel("socketcan:vcan1");
  auto b1 = open_channel("socketcan:vcan1");
  EXPECT_EQ(a1->name(), "socketcan:vcan1");

  for (std::uint8_t i = 0; i < 10; ++i) ASSERT_EQ(a0->send(make_frame(0x100, {i})), Status::ok);
  RxFrame rx{};
  for (std::uint8_t i = 0; i < 10; ++i) {  // positive control: vcan0 carries them
    ASSERT_EQ(b0->receive(rx, 2000), Status::ok);
    EXPECT_EQ(frame_to_string(rx.frame), frame_to_string(make_frame(0x100, {i})));
  }
  ASSERT_EQ(a1->send(make_frame(0x7AA, {1})), Status::ok);  // marker on vcan1
  ASSERT_EQ(b1->receive(rx, 2000), Status::ok);
  EXPECT_EQ(frame_to_string(rx.frame), "7AA#01") << "a vcan0 frame reached vcan1";
  EXPECT_EQ(b1->receive(rx, 100), Status::timeout);

  for (std::uint8_t i = 0; i < 10; ++i) ASSERT_EQ(a1->send(make_frame(0x200, {i})), Status::ok);
  for (std::uint8_t i = 0; i < 10; ++i) ASSERT_EQ(b1->receive(rx, 2000), Status::ok);
  ASSERT_EQ(a0->send(make_frame(0x7AB, {2})), Status::ok);  // marker on vcan0
  ASSERT_EQ(b0->receive(rx, 2000), Status::ok);
  EXPECT_EQ(frame_to_string(rx.frame), "7AB#02") << "a vcan1 frame reached vcan0";
  EXPECT_EQ(b0->stats().rx_frames, 11u);
  EXPECT_EQ(b1->stats().rx_frames, 11u);
}

TEST(SocketCanOpen, MissingInterfaceIsASystemError) {
  if (!kernel_has_socketcan()) {
    if (vcan_required()) FAIL() << "HIL_REQUIRE_VCAN=1 but the kernel has no AF_CAN";
    GTEST_SKIP() << kSkip;
  }
  try {
    (void)open_channel("socketcan:nosuchcan9");
    ADD_FAILURE() << "no exception";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("socketcan:nosuchcan9: if_nametoindex"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hil::can
