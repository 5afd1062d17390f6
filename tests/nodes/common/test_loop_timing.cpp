// Loop timing instruments (histogram percentiles and their error bound, loop accounting, no
// allocation on the loop's path) and the real-time set-up's fall-backs when the system refuses.
#include <gtest/gtest.h>
#include <pwd.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <random>
#include <vector>

#include "nodes/common/loop_timing.hpp"
#include "nodes/common/realtime.hpp"
#include "tests/support/alloc_counter.hpp"

using hil::node::LatencyHistogram;
using hil::node::LoopTimer;

TEST(LatencyHistogram, BucketsCoverEveryValueWithin1In16) {
  for (uint64_t v : {0ull, 1ull, 15ull, 16ull, 17ull, 31ull, 32ull, 1000ull, 123456789ull, (1ull << 40) + 12345}) {
    const auto i = LatencyHistogram::index(v);
    const uint64_t hi = LatencyHistogram::upper_edge(i);
    EXPECT_GE(hi, v) << v;
    EXPECT_LE(static_cast<double>(hi - v), static_cast<double>(v) / 16.0 + 1e-9) << v;
    if (i > 0) {
      EXPECT_LT(LatencyHistogram::upper_edge(i - 1), v) << v << ": not the first bucket holding it";
    }
  }
}

TEST(LatencyHistogram, PercentilesAreUpperBoundsWithinTheBucketError) {
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> d(11.0, 1.0);  // ~60 us median, long tail
  LatencyHistogram h;
  std::vector<uint64_t> v;
  for (int i = 0; i < 100000; ++i) {
    const auto x = static_cast<uint64_t>(d(rng));
    v.push_back(x);
    h.add(static_cast<int64_t>(x));
  }
  std::sort(v.begin(), v.end());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const uint64_t exact = v[static_cast<std::size_t>(q * static_cast<double>(v.size())) - 1];
    const uint64_t got = h.percentile(q);
    EXPECT_GE(got, exact) << q;
    EXPECT_LE(static_cast<double>(got), static_cast<double>(exact) * (1.0 + 1.0 / 16.0) + 1.0) << q;
  }
  EXPECT_EQ(h.max(), v.back());
  EXPECT_EQ(h.count(), v.size());
  EXPECT_EQ(h.percentile(1.0), v.back());
}

TEST(LoopTimer, CountsMissesOverrunsAndDoesNotAllocate) {
  LoopTimer t;
  const long before = hil::test::allocations();
  // Period 1 ms: iteration 0 on time, 1 finishes after the next deadline, 2 starts late.
  t.woke(1'000'000, 1'010'000, false);
  t.done(1'200'000, 2'000'000);
  t.woke(2'000'000, 2'005'000, false);
  t.done(3'100'000, 3'000'000);
  t.woke(3'000'000, 3'100'500, true);
  t.done(3'300'000, 4'000'000);
  for (int i = 0; i < 10000; ++i) {
    t.woke(5'000'000, 5'000'100, false);
    t.done(5'000'200, 6'000'000);
  }
  EXPECT_EQ(hil::test::allocations(), before);
  EXPECT_EQ(t.deadline_misses(), 1u);
  EXPECT_EQ(t.overruns(), 1u);
  EXPECT_EQ(t.wake().max(), 100'500u);
  EXPECT_EQ(t.exec().max(), 1'095'000u);
  EXPECT_EQ(t.wake().count(), 10003u);
}

TEST(Realtime, RefusedStepsFallBackAndSayWhich) {
  // As an unprivileged user (nobody) with no real-time or lock limits, every step is refused;
  // the set-up reports each and does not fail. Needs root to switch user; skipped otherwise.
  if (geteuid() != 0) GTEST_SKIP() << "needs root to drop to an unprivileged user";
  const passwd* nobody = getpwnam("nobody");
  if (nobody == nullptr) GTEST_SKIP() << "no user 'nobody'";
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    const rlimit zero{0, 0};
    (void)setrlimit(RLIMIT_RTPRIO, &zero);
    (void)setrlimit(RLIMIT_MEMLOCK, &zero);
    if (setgid(nobody->pw_gid) != 0 || setuid(nobody->pw_uid) != 0) _exit(3);
    const auto r = hil::node::apply_realtime({true, 80, 1023});
    const std::string s = r.summary;
    (void)!write(fds[1], s.data(), s.size());
    _exit((r.memory_locked ? 1 : 0) | (r.fifo ? 2 : 0) | (r.pinned ? 4 : 0));
  }
  close(fds[1]);
  char buf[256] = {};
  const auto n = read(fds[0], buf, sizeof buf - 1);
  close(fds[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 0) << "a refused step reported as applied: " << buf;
  ASSERT_GT(n, 0);
  const std::string s(buf);
  EXPECT_NE(s.find("memory not locked"), std::string::npos) << s;
  EXPECT_NE(s.find("SCHED_OTHER (FIFO refused)"), std::string::npos) << s;
  EXPECT_NE(s.find("unpinned (CPU 1023 refused)"), std::string::npos) << s;
}
