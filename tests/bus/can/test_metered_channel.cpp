// A metered channel counts the wire time of what it sends and receives (the frames that pass
// its filters), apart from error frames; on a userspace bus (its server on a thread here).

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "bus/can/bus_load.hpp"
#include "bus/can/frame.hpp"
#include "bus/can/metered_channel.hpp"
#include "bus/can/sim_bus.hpp"

namespace hil::can {
namespace {

TEST(MeteredChannel, CountsWhatItSendsAndReceivesNotWhatItFilters) {
  const std::string bus = "meter-" + std::to_string(::getpid());
  std::atomic<bool> stop{false};
  SimBusServer server(bus);
  std::thread t([&] { server.run(stop); });
  {
    MeteredChannel m(open_channel("sim:" + bus));
    auto other = open_channel("sim:" + bus);
    const can_filter only_0x181[] = {{0x181, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}};
    m.set_filters(only_0x181);
    EXPECT_EQ(m.name(), "sim:" + bus);
    const auto before = m.snapshot();
    EXPECT_EQ(before.frames, 0u);

    const can_frame sent = make_frame(0x201, {1, 2, 3, 4});
    ASSERT_EQ(m.send(sent), Status::ok);
    RxFrame rx{};
    ASSERT_EQ(other->receive(rx, 2000), Status::ok);
    ASSERT_EQ(other->send(make_frame(0x281, {9})), Status::ok);  // filtered out: not seen, not counted
    const can_frame heard = make_frame(0x181, {1, 2, 3, 4, 5, 6, 7, 8});
    ASSERT_EQ(other->send(heard), Status::ok);
    ASSERT_EQ(m.receive(rx, 2000), Status::ok);
    EXPECT_EQ(rx.frame.can_id, 0x181u);
    EXPECT_EQ(m.receive(rx, 100), Status::timeout);

    const auto after = m.snapshot();
    EXPECT_EQ(after.frames, 2u);
    EXPECT_EQ(after.error_frames, 0u);
    const std::int64_t wire = bits_time_ns(frame_bits(sent), kDefaultBitrate) + bits_time_ns(frame_bits(heard), kDefaultBitrate);
    EXPECT_EQ(after.busy_ns - before.busy_ns, wire);
    EXPECT_DOUBLE_EQ(MeteredChannel::load_between(before, after, 10 * wire), 0.1);
    EXPECT_DOUBLE_EQ(MeteredChannel::load_between(before, after, 0), 0.0);
    EXPECT_GT(after.peak_window_load, 0.0);
    // A frame the bus refuses (dlc 9) is not counted either.
    can_frame bad = make_frame(0x201, {1});
    bad.can_dlc = 9;
    EXPECT_EQ(m.send(bad), Status::invalid);
    EXPECT_EQ(m.snapshot().frames, 2u);
  }
  stop = true;
  t.join();
}

}  // namespace
}  // namespace hil::can
