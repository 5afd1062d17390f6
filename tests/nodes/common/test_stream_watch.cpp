// StreamWatch on a real Cyclone domain: a writer that stops writing misses the reader's
// requested deadline and flows again; a writer that goes away takes the stream's liveliness
// with it, and a new one brings it back. (Cutting a process off, the dds_cutoff fault, is the
// same for the reader; it runs through the whole stack in config/scenarios/faults/dds_cutoff*.yaml.)
#include <gtest/gtest.h>

#include <memory>
#include <thread>
#include <vector>

#include "nodes/common/node_runtime.hpp"
#include "nodes/common/stream_watch.hpp"
#include "tests/bus/dds/test_util.hpp"

namespace {

using namespace std::chrono_literals;
using hil::node::StreamWatch;
namespace dds = hil::dds;
namespace msg = hil::msg;

struct Seen {
  StreamWatch::Change change;
  std::string publisher;
  double seconds;
};

// Polls `w` every 10 ms until `n` changes were seen or `timeout` passed.
std::vector<Seen> poll_until(StreamWatch& w, dds::Reader<msg::GyroSample>& r, std::size_t n,
                             std::chrono::milliseconds timeout) {
  std::vector<Seen> seen;
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (seen.size() < n && std::chrono::steady_clock::now() < end) {
    msg::GyroSample g{};
    while (r.take(g)) {
    }
    w.poll(hil::node::monotonic_ns(), [&](StreamWatch::Change c, const StreamWatch::Stream& s, double secs) {
      seen.push_back({c, s.publisher, secs});
    });
    std::this_thread::sleep_for(10ms);
  }
  return seen;
}

dds::QosProfile watched(std::chrono::nanoseconds deadline) {
  auto q = dds::QosProfile::stream();
  q.deadline = deadline;
  q.liveliness_lease = 1s;
  return q;
}

TEST(StreamWatch, MissedDeadlineThenFlowingAgain) {
  dds::Participant pub(dds::test::test_domain());
  dds::Participant sub(dds::test::test_domain());
  const auto topic = dds::test::unique_topic("WatchedGyro");
  dds::Writer<msg::GyroSample> w(pub, watched(100ms), topic);
  dds::Reader<msg::GyroSample> r(sub, watched(100ms), topic);
  ASSERT_TRUE(w.wait_matched(1, dds::test::kTimeout));
  StreamWatch watch;
  watch.add(r, "GyroSample", "sensors");
  msg::GyroSample g{};
  for (int i = 0; i < 10; ++i) {  // 20 ms apart: well within the deadline
    g.tick = static_cast<uint64_t>(i);
    ASSERT_TRUE(w.write(g));
    EXPECT_TRUE(poll_until(watch, r, 1, 20ms).empty()) << "an alarm while samples flow, at sample " << i;
  }
  // Silent: the deadline is missed once (one event per episode, however long it lasts).
  auto seen = poll_until(watch, r, 2, 600ms);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].change, StreamWatch::Change::deadline_missed);
  EXPECT_EQ(seen[0].publisher, "sensors");
  EXPECT_STREQ(StreamWatch::kind(seen[0].change), "dds_deadline_missed");
  // A sample again: flowing, with how long the episode lasted.
  ASSERT_TRUE(w.write(g));
  seen = poll_until(watch, r, 1, 1s);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].change, StreamWatch::Change::stream_back);
  EXPECT_GT(seen[0].seconds, 0.4);
}

// Both episodes at once (a writer gone: first its deadline, then its lease): each is timed from
// its own start.
TEST(StreamWatch, DeadlineAndLivelinessEpisodesAreTimedApart) {
  dds::Participant pub(dds::test::test_domain());
  dds::Participant sub(dds::test::test_domain());
  const auto topic = dds::test::unique_topic("WatchedGyroBoth");
  auto w = std::make_unique<dds::Writer<msg::GyroSample>>(pub, watched(100ms), topic);
  dds::Reader<msg::GyroSample> r(sub, watched(100ms), topic);
  ASSERT_TRUE(w->wait_matched(1, dds::test::kTimeout));
  StreamWatch watch;
  watch.add(r, "GyroSample", "sensors");
  ASSERT_TRUE(w->write(msg::GyroSample{}));
  auto seen = poll_until(watch, r, 1, 1s);  // silent: the deadline is missed
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].change, StreamWatch::Change::deadline_missed);
  EXPECT_TRUE(poll_until(watch, r, 1, 700ms).empty());
  w.reset();  // and then gone: its liveliness is lost
  seen = poll_until(watch, r, 1, 3s);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].change, StreamWatch::Change::liveliness_lost);
  w = std::make_unique<dds::Writer<msg::GyroSample>>(pub, watched(100ms), topic);
  ASSERT_TRUE(w->wait_matched(1, dds::test::kTimeout));
  ASSERT_TRUE(w->write(msg::GyroSample{}));
  seen = poll_until(watch, r, 2, 3s);
  ASSERT_EQ(seen.size(), 2u);
  double back = 0, alive = 0;
  for (const auto& x : seen) {
    if (x.change == StreamWatch::Change::stream_back) back = x.seconds;
    if (x.change == StreamWatch::Change::liveliness_back) alive = x.seconds;
  }
  // The silence began 0.7 s or more before the writer went: the stream's episode is the longer one.
  EXPECT_GT(back, alive + 0.5) << "stream back after " << back << " s, alive again after " << alive << " s";
}

TEST(StreamWatch, WriterGoneIsLivelinessLostAndANewOneBringsItBack) {
  dds::Participant pub(dds::test::test_domain());
  dds::Participant sub(dds::test::test_domain());
  const auto topic = dds::test::unique_topic("WatchedGyroLive");
  auto w = std::make_unique<dds::Writer<msg::GyroSample>>(pub, watched(std::chrono::nanoseconds::max()), topic);
  dds::Reader<msg::GyroSample> r(sub, watched(std::chrono::nanoseconds::max()), topic);
  ASSERT_TRUE(w->wait_matched(1, dds::test::kTimeout));
  StreamWatch watch;
  watch.add(r, "GyroSample", "sensors");
  ASSERT_TRUE(w->write(msg::GyroSample{}));
  EXPECT_TRUE(poll_until(watch, r, 1, 300ms).empty()) << "an alarm with a live writer";
  w.reset();
  auto seen = poll_until(watch, r, 1, 3s);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].change, StreamWatch::Change::liveliness_lost);
  w = std::make_unique<dds::Writer<msg::GyroSample>>(pub, watched(std::chrono::nanoseconds::max()), topic);
  seen = poll_until(watch, r, 1, 3s);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].change, StreamWatch::Change::liveliness_back);
  // After stop() (the run's end) nothing more is reported.
  watch.stop();
  w.reset();
  EXPECT_TRUE(poll_until(watch, r, 1, 500ms).empty());
}

TEST(StreamWatch, DeadlineOnlyInRealTimeAndFromTheControlPeriod) {
  hil::config::Scenario sc;
  sc.time.control_period_ns = 100'000'000;
  sc.time.mode = hil::config::TimeMode::lockstep;
  EXPECT_EQ(hil::node::watched_deadline(sc), std::chrono::nanoseconds::max());
  sc.time.mode = hil::config::TimeMode::realtime;
  sc.time.time_scale = 1.0;
  EXPECT_EQ(hil::node::watched_deadline(sc), 500ms);  // 5 periods
  sc.time.control_period_ns = 500'000'000;
  EXPECT_EQ(hil::node::watched_deadline(sc), 2500ms);
  sc.time.time_scale = 10.0;                           // 5 periods of 50 ms wall: the 0.5 s floor
  EXPECT_EQ(hil::node::watched_deadline(sc), 500ms);
  const auto q = hil::node::watched_qos(dds::QosProfile::stream(), sc, false);
  EXPECT_EQ(q.deadline, std::chrono::nanoseconds::max());
  EXPECT_EQ(q.liveliness_lease, hil::node::kWatchedLease);
}

}  // namespace
