// The gimbal angle residual (nodes/adcs/gimbal_fdir.hpp): healthy tracking raises nothing; a
// drive encoder frozen under a moving command while the antenna follows is encoder_disagrees,
// a joint that does not follow (both encoders behind) is not_following, each once per episode
// after the persistence; a gap starts the count again.

#include <gtest/gtest.h>

#include <cmath>

#include "nodes/adcs/gimbal_fdir.hpp"

namespace {

using hil::adcs::GimbalFdir;
using hil::adcs::GimbalFdirParams;
using hil::adcs::GimbalVerdict;

constexpr double kDeg = M_PI / 180.0;

GimbalFdirParams two_joints() {
  GimbalFdirParams p;
  p.joints = 2;
  p.settle_ticks = 0;
  return p;
}

TEST(GimbalFdir, HealthyTrackingRaisesNothing) {
  GimbalFdir f(two_joints());
  // PID tracking mid-slew: a few thousandths of a degree, either sign, for a long run.
  for (int64_t k = 0; k < 5000; ++k) {
    const double r = 0.0011 * kDeg * std::sin(0.01 * static_cast<double>(k));
    EXPECT_EQ(f.report(0, k, r, r), GimbalVerdict::none);
    EXPECT_EQ(f.report(1, k, -0.02 * kDeg, 0.0), GimbalVerdict::none);
  }
  EXPECT_EQ(f.symptoms(), 0u);
}

// Command at 2 deg/s, 50 Hz, from tick 100 on the residual grows 0.04 deg a tick: 0.25 deg is
// passed at tick 106 (0.28 deg); three symptoms in a row: the verdict at tick 108.
double growing(int64_t k) { return k < 100 ? 0.001 * kDeg : 0.04 * kDeg * static_cast<double>(k - 99); }

TEST(GimbalFdir, FrozenDriveEncoderWhileTheAntennaFollowsIsTheEncoder) {
  GimbalFdir f(two_joints());
  int verdicts = 0;
  for (int64_t k = 0; k < 200; ++k) {
    const GimbalVerdict v = f.report(0, k, growing(k), 0.001 * kDeg);
    if (v == GimbalVerdict::none) continue;
    ++verdicts;
    EXPECT_EQ(v, GimbalVerdict::encoder_disagrees);
    EXPECT_EQ(k, 108);
  }
  EXPECT_EQ(verdicts, 1);
  EXPECT_EQ(f.report(1, 0, 0.0, 0.0), GimbalVerdict::none);  // the other joint is untouched
}

TEST(GimbalFdir, AJointThatDoesNotFollowIsNotFollowing) {
  GimbalFdir f(two_joints());
  int verdicts = 0;
  for (int64_t k = 0; k < 200; ++k) {
    const GimbalVerdict v = f.report(1, k, growing(k), growing(k) - 0.001 * kDeg);
    if (v == GimbalVerdict::none) continue;
    ++verdicts;
    EXPECT_EQ(v, GimbalVerdict::not_following);
    EXPECT_EQ(k, 108);
  }
  EXPECT_EQ(verdicts, 1);
}

// After a gap (the law did not command: a blinded star tracker) the joint lags its command
// and catches up: nothing is judged for settle_ticks reports.
TEST(GimbalFdir, AfterAGapTheJointSettlesFirst) {
  GimbalFdirParams p = two_joints();
  p.settle_ticks = 100;
  GimbalFdir f(p);
  const double lag = 0.4 * kDeg;
  for (int64_t k = 0; k < 100; ++k) EXPECT_EQ(f.report(0, k, lag, lag), GimbalVerdict::none) << k;  // the run's start
  for (int64_t k = 100; k < 150; ++k) EXPECT_EQ(f.report(0, k, 0.0, 0.0), GimbalVerdict::none);
  for (int64_t k = 250; k < 350; ++k) {  // ticks 150..249 uncommanded: settling again
    EXPECT_EQ(f.report(0, k, lag * std::exp(-0.05 * static_cast<double>(k - 250)), lag), GimbalVerdict::none) << k;
  }
  // Settled: a joint that stops following now is judged.
  EXPECT_EQ(f.report(0, 350, lag, lag), GimbalVerdict::none);
  EXPECT_EQ(f.report(0, 351, lag, lag), GimbalVerdict::none);
  EXPECT_EQ(f.report(0, 352, lag, lag), GimbalVerdict::not_following);
}

TEST(GimbalFdir, AGapStartsTheCountAgainAndANewEpisodeNeedsTheResidualBack) {
  GimbalFdir f(two_joints());
  const double big = 1.0 * kDeg;
  EXPECT_EQ(f.report(0, 10, big, 0.0), GimbalVerdict::none);
  EXPECT_EQ(f.report(0, 11, big, 0.0), GimbalVerdict::none);
  EXPECT_EQ(f.report(0, 13, big, 0.0), GimbalVerdict::none);  // tick 12 missing: the run starts again
  EXPECT_EQ(f.report(0, 14, big, 0.0), GimbalVerdict::none);
  EXPECT_EQ(f.report(0, 15, big, 0.0), GimbalVerdict::encoder_disagrees);
  EXPECT_EQ(f.report(0, 16, big, 0.0), GimbalVerdict::none);  // same episode: no second verdict
  EXPECT_EQ(f.report(0, 17, 0.0, 0.0), GimbalVerdict::none);  // back below: the episode is over
  EXPECT_EQ(f.report(0, 18, -big, -big), GimbalVerdict::none);
  EXPECT_EQ(f.report(0, 19, -big, -big), GimbalVerdict::none);
  EXPECT_EQ(f.report(0, 20, -big, -big), GimbalVerdict::not_following);  // a new one, of either sign
  EXPECT_EQ(f.report(0, 21, std::nan(""), 0.0), GimbalVerdict::none);   // not a symptom
  EXPECT_EQ(f.report(5, 22, big, big), GimbalVerdict::none);             // no such joint
}

}  // namespace
