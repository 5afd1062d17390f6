// The gateway's telemetry_late judge: lateness against the other devices' answers to the same SYNC.
#include "nodes/can_gateway/answer_lateness.hpp"

#include <gtest/gtest.h>

namespace {

using hil::can_gateway::LatenessJudge;
using hil::can_gateway::ShiftJudge;
constexpr int64_t kMs = 1'000'000;

// Sets answered on time, both devices about equally fast: what each learns as usual.
uint64_t learn(LatenessJudge& j, std::size_t devices, int64_t hop = 2 * kMs) {
  uint64_t n = 0;
  for (; n < static_cast<uint64_t>(LatenessJudge::kLearnSets); ++n) {
    j.on_sync();
    for (std::size_t i = 0; i < devices; ++i) {
      EXPECT_FALSE(j.on_answer(i, n, hop + static_cast<int64_t>(i) * 100'000, 50 * kMs).late);
    }
  }
  return n;
}

// Two devices; device 1's answers delayed by 150 ms on a machine whose ticks became slow too
// (the absolute rule, 2x the slowest tick, would say 300 ms and never fire after the first set).
TEST(LatenessJudge, ASteadyDelayOnOneDeviceIsDetectedAtTheThirdSet) {
  LatenessJudge j(2, 64, 50 * kMs, 3);
  const int64_t absolute = 300 * kMs;
  const uint64_t n0 = learn(j, 2);
  for (uint64_t n = n0; n < n0 + 3; ++n) {
    j.on_sync();
    EXPECT_FALSE(j.on_answer(0, n, 2 * kMs, absolute).late);
    const auto v = j.on_answer(1, n, 152 * kMs, absolute);
    EXPECT_TRUE(v.late);
    EXPECT_EQ(v.behind_ns, 150 * kMs);
    EXPECT_EQ(v.detection, n == n0 + 2) << "set " << n;
  }
  j.on_sync();  // a fourth late set: the run goes on, no second detection
  j.on_answer(0, n0 + 3, 2 * kMs, absolute);
  EXPECT_FALSE(j.on_answer(1, n0 + 3, 152 * kMs, absolute).detection);
}

// A slow machine answers one device after another: one is always 10-40 ms behind the fastest,
// now and then 75 ms. That is its usual, not lateness; 150 ms more than usual still is.
TEST(LatenessJudge, ADeviceUsuallyBehindIsJudgedAgainstItsUsual) {
  LatenessJudge j(2, 512, 50 * kMs, 3);
  uint64_t n = 0;
  for (; n < 400; ++n) {
    j.on_sync();
    j.on_answer(0, n, 3 * kMs, 400 * kMs);
    const int64_t behind = (n % 7 == 3) ? 75 * kMs : (10 + static_cast<int64_t>((n * 37) % 31)) * kMs;
    EXPECT_FALSE(j.on_answer(1, n, 3 * kMs + behind, 400 * kMs).detection) << "set " << n;
  }
  int detections = 0;
  for (uint64_t k = 0; k < 3; ++k, ++n) {
    j.on_sync();
    j.on_answer(0, n, 3 * kMs, 400 * kMs);
    detections += j.on_answer(1, n, 3 * kMs + 25 * kMs + 150 * kMs, 400 * kMs).detection ? 1 : 0;
  }
  EXPECT_EQ(detections, 1);
}

// While a device's usual is learnt, nothing it does is late.
// The device delayed is the one that usually answers first (the vcan tier's VM: rw_x answered
// first in most sets, rw_y 4 ms later). Answering first is a set 0 behind: it teaches the usual
// like any other, so the device is judged once delayed, not learning its delay as usual.
TEST(LatenessJudge, TheUsuallyFastestDeviceIsJudgedWhenDelayed) {
  LatenessJudge j(2, 512, 50 * kMs, 3);
  uint64_t n = 0;
  for (; n < 350; ++n) {
    j.on_sync();
    EXPECT_FALSE(j.on_answer(0, n, 1 * kMs + static_cast<int64_t>(n % 3) * 100'000, 400 * kMs).late);
    EXPECT_FALSE(j.on_answer(1, n, 5 * kMs + static_cast<int64_t>(n % 5) * kMs, 400 * kMs).late);
  }
  int detections = 0;
  uint64_t detected_at = 0;
  for (uint64_t k = 0; k < 30; ++k, ++n) {
    j.on_sync();
    j.on_answer(1, n, 5 * kMs, 400 * kMs);
    if (j.on_answer(0, n, 151 * kMs, 400 * kMs).detection) {
      ++detections;
      detected_at = k;
    }
  }
  EXPECT_EQ(detections, 1);
  EXPECT_EQ(detected_at, 2U);
}

// A slow machine (lockstep on the emulated VM, ticks of 65 ms): a device 92 ms behind three sets
// in a row, 66 ms beyond its usual 26 ms, is late by the 50 ms rule alone, not against a pace
// threshold of two 65 ms ticks; a 150 ms delay is late against either.
TEST(LatenessJudge, APaceThresholdKeepsASlowMachinesJitterFromBeingLate) {
  auto run = [](int64_t pace_ns, int64_t behind_ns) {
    LatenessJudge j(2, 512, 50 * kMs, 3);
    uint64_t n = 0;
    for (; n < 100; ++n) {  // usual: rw_y 26 ms behind alpha_x, give or take 2 ms
      j.on_sync();
      (void)j.on_answer(0, n, 6 * kMs, 400 * kMs, pace_ns);
      EXPECT_FALSE(j.on_answer(1, n, 32 * kMs + (static_cast<int64_t>(n % 3) - 1) * 2 * kMs, 400 * kMs, pace_ns).late);
    }
    int detections = 0;
    for (int k = 0; k < 3; ++k, ++n) {
      j.on_sync();
      (void)j.on_answer(0, n, 6 * kMs, 400 * kMs, pace_ns);
      detections += j.on_answer(1, n, 6 * kMs + behind_ns, 400 * kMs, pace_ns).detection ? 1 : 0;
    }
    return detections;
  };
  EXPECT_EQ(run(0, 92 * kMs), 1);           // no pace threshold: a false alarm
  EXPECT_EQ(run(130 * kMs, 92 * kMs), 0);   // two 65 ms ticks
  EXPECT_EQ(run(130 * kMs, 180 * kMs), 1);  // a delay well past the machine's jitter
  EXPECT_EQ(run(70 * kMs, 150 * kMs), 1);   // the VM's two-wheel run (35 ms ticks), 150 ms delayed
}

TEST(LatenessJudge, NothingIsJudgedWhileTheUsualIsLearnt) {
  LatenessJudge j(2, 64, 50 * kMs, 3);
  for (uint64_t n = 0; n < static_cast<uint64_t>(LatenessJudge::kLearnSets); ++n) {
    j.on_sync();
    j.on_answer(0, n, 1 * kMs, 50 * kMs);
    EXPECT_FALSE(j.on_answer(1, n, 120 * kMs, 50 * kMs).late) << n;
  }
}

// A loaded machine slows every answer alike: nobody is late.
TEST(LatenessJudge, EveryDeviceSlowIsNoDeviceLate) {
  LatenessJudge j(3, 64, 50 * kMs, 3);
  for (uint64_t n = 0; n < 40; ++n) {  // past the learning: judged too
    j.on_sync();
    for (std::size_t i = 0; i < 3; ++i) {
      const auto v = j.on_answer(i, n, (200 + 10 * static_cast<int64_t>(i)) * kMs, 400 * kMs);
      EXPECT_FALSE(v.late) << "device " << i << " set " << n;
    }
  }
}

// An on-time set in between breaks the run; a lone device falls back to the absolute rule.
TEST(LatenessJudge, RunsBreakAndALoneDeviceUsesTheAbsoluteRule) {
  LatenessJudge j(2, 64, 50 * kMs, 3);
  const uint64_t n0 = learn(j, 2, 1 * kMs);
  const int64_t hops[] = {120, 120, 5, 120, 120, 120};
  int detections = 0;
  for (uint64_t k = 0; k < 6; ++k) {
    const uint64_t n = n0 + k;
    j.on_sync();
    j.on_answer(0, n, 1 * kMs, 50 * kMs);
    detections += j.on_answer(1, n, hops[k] * kMs, 50 * kMs).detection ? 1 : 0;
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
