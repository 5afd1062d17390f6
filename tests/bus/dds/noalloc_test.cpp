// Writer::write, Reader::take and WaitSet::wait allocate nothing on the C++ heap after set-up.
// A counting global operator new (this executable only) records every allocation.
#include <gtest/gtest.h>

#include "tests/support/alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#include "bus/dds/topics.hpp"
#include "tests/bus/dds/test_util.hpp"


namespace hil::dds {
namespace {

using namespace std::chrono_literals;
using test::kTimeout;
using test::test_domain;
using test::unique_topic;

TEST(DdsNoAlloc, CountingOperatorNewSeesAllocations) {
  const long before = hil::test::allocations();
  int* volatile p = new int(3);  // volatile: the optimiser may not elide the allocation
  delete p;
  EXPECT_EQ(hil::test::allocations() - before, 1);
}

template <class Msg>
void expect_no_allocation_on_the_hot_path(Msg sample) {
  Participant pub(test_domain());
  Participant sub(test_domain());
  const std::string topic = unique_topic(TopicTraits<Msg>::name);
  Writer<Msg> w(pub, TopicTraits<Msg>::default_qos(), topic);
  Reader<Msg> r(sub, TopicTraits<Msg>::default_qos(), topic);
  GuardCondition g(sub);
  WaitSet ws(sub);
  ws.attach(r);
  ws.attach(g);
  ASSERT_TRUE(w.wait_matched(1, kTimeout));

  // Warm up once outside the measured region.
  ASSERT_TRUE(w.write(sample));
  Msg out{};
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (!r.take(out) && std::chrono::steady_clock::now() < deadline) (void)ws.wait(100ms);

  const long before = hil::test::allocations();
  int writes_ok = 0;
  int takes_ok = 0;
  dds_attach_t triggered[2] = {};
  for (int i = 0; i < 50; ++i) {
    if (w.write(sample)) ++writes_ok;
    const auto until = std::chrono::steady_clock::now() + kTimeout;
    bool got = false;
    while (!got && std::chrono::steady_clock::now() < until) {
      (void)ws.wait(triggered, 100ms);
      got = r.take(out);
    }
    if (got) ++takes_ok;
  }
  g.trigger();
  (void)ws.wait(100ms);
  g.reset();
  (void)r.read_latest(out);
  const long allocations = hil::test::allocations() - before;

  EXPECT_EQ(writes_ok, 50);
  EXPECT_EQ(takes_ok, 50);
  EXPECT_EQ(allocations, 0);
}

TEST(DdsNoAlloc, WheelCommandWriteTakeWait) {
  msg::WheelCommand c{};
  c.count = 4;
  c.torque_Nm[0] = 0.01;
  expect_no_allocation_on_the_hot_path(c);
}

TEST(DdsNoAlloc, NodeHealthWriteTakeWait) {
  msg::NodeHealth h{};
  msg::set_text(h.node, "adcs");
  msg::set_text(h.message, "nominal");
  expect_no_allocation_on_the_hot_path(h);
}

TEST(DdsNoAlloc, TruthStateWriteTakeWait) {
  msg::TruthState s{};
  s.wheel_count = 3;
  expect_no_allocation_on_the_hot_path(s);
}

}  // namespace
}  // namespace hil::dds
