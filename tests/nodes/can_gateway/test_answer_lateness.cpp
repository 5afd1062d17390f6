// The gateway's telemetry_late judge: lateness against the other devices' answers to the same SYNC.
#include "nodes/can_gateway/answer_lateness.hpp"

#include <gtest/gtest.h>

namespace {

using hil::can_gateway::LatenessJudge;
using hil::can_gateway::ShiftJudge;
constexpr int64_t kMs = 1'000'000;

// Two devices; device 1's answers delayed by 150 ms on a machine whose ticks became slow too
// (the absolute rule, 2x the slowest tick, would say 300 ms and never fire after the first set).
TEST(LatenessJudge, ASteadyDelayOnOneDeviceIsDetectedAtTheThirdSet) {
  LatenessJudge j(2, 16, 50 * kMs, 3);
  const int64_t absolute = 300 * kMs;
  for (uint64_t n = 0; n < 3; ++n) {
    j.on_sync();
    EXPECT_FALSE(j.on_answer(0, n, 2 * kMs, absolute).late);
    const auto v = j.on_answer(1, n, 152 * kMs, absolute);
    EXPECT_TRUE(v.late);
    EXPECT_EQ(v.behind_ns, 150 * kMs);
    EXPECT_EQ(v.detection, n == 2) << "set " << n;
  }
  j.on_sync();  // a fourth late set: the run goes on, no second detection
  j.on_answer(0, 3, 2 * kMs, absolute);
  EXPECT_FALSE(j.on_answer(1, 3, 152 * kMs, absolute).detection);
}

// A loaded machine slows every answer alike: nobody is late.
TEST(LatenessJudge, EveryDeviceSlowIsNoDeviceLate) {
  LatenessJudge j(3, 16, 50 * kMs, 3);
  for (uint64_t n = 0; n < 10; ++n) {
    j.on_sync();
    for (std::size_t i = 0; i < 3; ++i) {
      const auto v = j.on_answer(i, n, (200 + 10 * static_cast<int64_t>(i)) * kMs, 400 * kMs);
      EXPECT_FALSE(v.late) << "device " << i << " set " << n;
    }
  }
}

// An on-time set in between breaks the run; a lone device falls back to the absolute rule.
TEST(LatenessJudge, RunsBreakAndALoneDeviceUsesTheAbsoluteRule) {
  LatenessJudge j(2, 16, 50 * kMs, 3);
  const int64_t hops[] = {120, 120, 5, 120, 120, 120};
  int detections = 0;
  for (uint64_t n = 0; n < 6; ++n) {
    j.on_sync();
    j.on_answer(0, n, 1 * kMs, 50 * kMs);
    detections += j.on_answer(1, n, hops[n] * kMs, 50 * kMs).detection ? 1 : 0;
  }
  EXPECT_EQ(detections, 1);

  LatenessJudge lone(1, 16, 50 * kMs, 3);
  for (uint64_t n = 0; n < 3; ++n) {
    lone.on_sync();
    const auto v = lone.on_answer(0, n, 80 * kMs, 50 * kMs);
    EXPECT_TRUE(v.late);
    EXPECT_EQ(v.behind_ns, 0);
    EXPECT_EQ(v.detection, n == 2);
  }
}

// Answers to SYNCs not sent, or from devices not known, are not judged.
TEST(LatenessJudge, AnswersToUnsentSyncsAreNotJudged) {
  LatenessJudge j(1, 4, 50 * kMs, 1);
  EXPECT_FALSE(j.on_answer(0, 0, 900 * kMs, 50 * kMs).late);
  j.on_sync();
  EXPECT_FALSE(j.on_answer(5, 0, 900 * kMs, 50 * kMs).late);
  EXPECT_TRUE(j.on_answer(0, 0, 900 * kMs, 50 * kMs).detection);
}

// A lost set: every later set completes one SYNC after the one it answers by count. The third
// such set in a row moves the count on by one.
TEST(ShiftJudge, ALagOfOneThreeSetsInARowIsALostSet) {
  ShiftJudge j(2, 3);
  EXPECT_EQ(j.on_set(0, 0), 0u);
  EXPECT_EQ(j.on_set(0, 1), 0u);
  EXPECT_EQ(j.on_set(1, 0), 0u);  // the other device is not concerned
  EXPECT_EQ(j.on_set(0, 1), 0u);
  EXPECT_EQ(j.on_set(0, 1), 1u);
  EXPECT_EQ(j.on_set(0, 0), 0u);  // counted right from then on
  EXPECT_EQ(j.on_set(0, 1), 0u);  // a new run starts afresh
}

// One late answer lags once; a device answering SYNCs queued while it was stopped lags less and
// less (it answers faster than the SYNCs come): neither is a shift.
TEST(ShiftJudge, LateAnswersAndCatchUpBurstsAreNoShift) {
  ShiftJudge j(1, 3);
  EXPECT_EQ(j.on_set(0, 1), 0u);
  EXPECT_EQ(j.on_set(0, 0), 0u);
  EXPECT_EQ(j.on_set(0, 1), 0u);
  EXPECT_EQ(j.on_set(0, 0), 0u);
  for (uint64_t lag = 15; lag > 0; --lag) EXPECT_EQ(j.on_set(0, lag), 0u) << "lag " << lag;
  EXPECT_EQ(j.on_set(0, 0), 0u);
  // Two sets lost: a lag of 2, three times.
  EXPECT_EQ(j.on_set(0, 2), 0u);
  EXPECT_EQ(j.on_set(0, 2), 0u);
  EXPECT_EQ(j.on_set(0, 2), 2u);
  EXPECT_EQ(j.on_set(7, 2), 0u);  // no such device
}

}  // namespace
