// Writer::write, Reader::take and WaitSet::wait allocate nothing on the C++ heap after set-up.
// A counting global operator new (this executable only) records every allocation.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "bus/dds/topics.hpp"
#include "tests/bus/dds/test_util.hpp"

namespace {
std::atomic<long> g_allocations{0};

void* counted_alloc(std::size_t n, std::size_t align = 0) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (n == 0) n = 1;
  void* p = align > alignof(std::max_align_t)
                ? std::aligned_alloc(align, (n + align - 1) / align * align)
                : std::malloc(n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace hil::dds {
namespace {

using namespace std::chrono_literals;
using test::kTimeout;
using test::test_domain;
using test::unique_topic;

TEST(DdsNoAlloc, CountingOperatorNewSeesAllocations) {
  const long before = g_allocations.load();
  auto* p = new int(3);
  delete p;
  EXPECT_EQ(g_allocations.load() - before, 1);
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

  const long before = g_allocations.load();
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
  const long allocations = g_allocations.load() - before;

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
