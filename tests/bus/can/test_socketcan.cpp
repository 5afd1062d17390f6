// SocketCanChannel on a real vcan0. Skipped on kernels without AF_CAN or without vcan0; the vcan
// tier runs these inside a VM (ctest -L vcan). Identifiers are extended ids derived from the
// process id and every receiver filters on them, so other traffic on vcan0 does not interfere.

#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <ctime>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "bus/can/frame.hpp"
#include "bus/can/socketcan_channel.hpp"

namespace hil::can {
namespace {

constexpr const char* kSkip = "kernel has no AF_CAN; the vcan tier runs these in a VM";

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

class SocketCan : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!kernel_has_socketcan()) GTEST_SKIP() << kSkip;
    if (::if_nametoindex("vcan0") == 0) {
      GTEST_SKIP() << "no vcan0 interface; the vcan tier runs these in a VM";
    }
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

TEST(SocketCanOpen, MissingInterfaceIsASystemError) {
  if (!kernel_has_socketcan()) GTEST_SKIP() << kSkip;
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
