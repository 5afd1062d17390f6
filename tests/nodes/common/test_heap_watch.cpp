// The heap watch that every node process carries: it must see every way to the heap on a
// watched thread (so a zero in a node's loop_heap_allocations means something), nothing on
// other threads, and keep Cyclone DDS's own allocations apart.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bus/dds/topics.hpp"
#include "nodes/common/heap_watch.hpp"
#include "tests/bus/dds/test_util.hpp"

namespace hil::node::heap {
namespace {

// Keeps the optimiser from eliding an allocation whose result is never used.
template <class T>
T* escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
  return p;
}

// Runs `f` on a fresh watched thread; returns how many allocations it was counted for.
template <class F>
std::pair<uint64_t, uint64_t> counted(F f) {
  uint64_t ours = 0, dds = 0;
  std::thread t([&] {
    const uint64_t a0 = allocations(), d0 = dds_allocations();
    watch_this_thread();
    f();
    unwatch_this_thread();
    ours = allocations() - a0;
    dds = dds_allocations() - d0;
  });
  t.join();
  return {ours, dds};
}

TEST(HeapWatch, SeesEveryWayToTheHeap) {
  EXPECT_EQ(counted([] { delete escape(new int(1)); }).first, 1u);
  EXPECT_EQ(counted([] { std::vector<double> v(100); v[3] = 1; }).first, 1u);
  EXPECT_EQ(counted([] { std::string s(200, 'x'); s[1] = 'y'; }).first, 1u);
  EXPECT_EQ(counted([] { Eigen::MatrixXd m(10, 10); m.setZero(); }).first, 1u);
  EXPECT_EQ(counted([] { std::free(escape(std::malloc(16))); }).first, 1u);
  EXPECT_EQ(counted([] { std::free(escape(std::calloc(4, 16))); }).first, 1u);
  EXPECT_EQ(counted([] { std::free(escape(std::realloc(nullptr, 64))); }).first, 1u);
  EXPECT_EQ(counted([] { std::free(escape(std::aligned_alloc(64, 128))); }).first, 1u);
  EXPECT_EQ(counted([] {
              void* p = nullptr;
              ASSERT_EQ(posix_memalign(&p, 64, 128), 0);
              std::free(escape(p));
            }).first,
            1u);
}

TEST(HeapWatch, StackAndFixedSizeWorkIsFree) {
  EXPECT_EQ(counted([] {
              Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
              std::array<double, 64> buf{};
              std::string small = "short";  // small-string buffer, no heap
              buf[0] = (a * a).trace() + static_cast<double>(small.size());
              EXPECT_GT(buf[0], 0.0);
            }).first,
            0u);
}

TEST(HeapWatch, OnlyWatchedThreadsAreCounted) {
  const uint64_t before = allocations();
  std::thread t([] { delete escape(new int(2)); });  // never watched
  t.join();
  EXPECT_EQ(allocations(), before);
  // A watched thread that stops watching is no longer counted.
  EXPECT_EQ(counted([] {
              unwatch_this_thread();
              delete escape(new int(3));
            }).first,
            0u);
}

TEST(HeapWatch, CycloneDdsAllocationsAreCountedApart) {
  dds::Participant p(dds::test::test_domain());
  dds::Writer<msg::TruthState> w(p);
  msg::TruthState t{};
  ASSERT_TRUE(w.write(t));  // warm-up
  const auto [ours, dds] = counted([&] {
    for (int i = 0; i < 20; ++i) {
      t.tick = static_cast<uint64_t>(i);
      ASSERT_TRUE(w.write(t));
    }
  });
  EXPECT_EQ(ours, 0u) << "the testbed's write wrapper allocated";
  // Cyclone 0.10.2 keeps a serialised copy of a sample this size on the heap, one per write.
  EXPECT_GE(dds, 20u);
}

}  // namespace
}  // namespace hil::node::heap
