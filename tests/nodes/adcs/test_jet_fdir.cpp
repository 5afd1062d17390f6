// The thrusters' on-time residual (nodes/adcs/jet_fdir.hpp): healthy pulse trains with the
// spill a real valve has raise nothing; a stuck-open valve, a stuck-closed one and a degraded
// one are isolated with the right verdict after the persistence; gaps restart the window.
#include <gtest/gtest.h>

#include <stdexcept>

#include "nodes/adcs/jet_fdir.hpp"

namespace {

using hil::adcs::JetFdir;
using hil::adcs::JetFdirParams;
using hil::adcs::JetVerdict;

JetFdirParams two_jets() {
  JetFdirParams p;
  p.jets = 2;
  return p;
}

TEST(JetFdir, HealthyPulsesWithSpillAndFallingFeedRaiseNothing) {
  JetFdir f(two_jets());
  // A 30 ms pulse every period whose last 8 ms (closing delay and tail) lands in the next
  // period, on a feed at 92 % of its initial pressure; and idle periods in between.
  double carried = 0.0;
  for (int64_t k = 0; k < 500; ++k) {
    const double cmd = (k / 50) % 2 == 0 ? 0.030 : 0.0;
    const double now = 0.92 * (cmd > 0 ? cmd - 0.008 : 0.0) + carried;
    carried = cmd > 0 ? 0.92 * 0.008 : 0.0;
    EXPECT_EQ(f.report(0, k, now, cmd), JetVerdict::none) << "tick " << k;
    EXPECT_EQ(f.report(1, k, 0.0, 0.0), JetVerdict::none);
  }
  EXPECT_EQ(f.symptoms(), 0u);
  EXPECT_TRUE(f.available(0));
  EXPECT_TRUE(f.available(1));
}

TEST(JetFdir, StuckOpenIsMoreAfterThePersistence) {
  JetFdir f(two_jets());
  for (int64_t k = 0; k < 10; ++k) ASSERT_EQ(f.report(0, k, 0.0, 0.0), JetVerdict::none);
  // From tick 10 the valve is open over every whole 0.1 s period, commanded or not.
  EXPECT_EQ(f.report(0, 10, 0.1, 0.0), JetVerdict::none);
  EXPECT_EQ(f.report(0, 11, 0.1, 0.0), JetVerdict::none);
  EXPECT_EQ(f.report(0, 12, 0.1, 0.0), JetVerdict::more);
  EXPECT_FALSE(f.available(0));
  EXPECT_NEAR(f.last_residual_s(0), 0.3, 1e-12);
  EXPECT_EQ(f.report(0, 13, 0.1, 0.0), JetVerdict::none) << "isolation is reported once";
  EXPECT_TRUE(f.available(1)) << "the other jet is untouched";
}

TEST(JetFdir, StuckClosedAndDegradedAreLess) {
  JetFdir f(two_jets());
  int64_t k = 0;
  for (; k < 5; ++k) ASSERT_EQ(f.report(0, k, 0.04, 0.04), JetVerdict::none);
  JetVerdict v = JetVerdict::none;
  for (; k < 20 && v == JetVerdict::none; ++k) v = f.report(0, k, 0.0, 0.04);  // stuck closed
  EXPECT_EQ(v, JetVerdict::less);
  // Ticks 6, 7, 8 are the symptoms (at 5 the window misses 0.04 s, less than the 0.05 s floor);
  // the loop stops one past the isolating report.
  EXPECT_EQ(k, 9) << "three consecutive symptoms";
  // A valve at half thrust: 50 % missing is above the 30 % allowance.
  v = JetVerdict::none;
  for (k = 0; k < 20 && v == JetVerdict::none; ++k) v = f.report(1, k, 0.05, 0.1);
  EXPECT_EQ(v, JetVerdict::less);
}

TEST(JetFdir, AGapRestartsTheWindowAndOutsideIsolationHolds) {
  JetFdir f(two_jets());
  EXPECT_EQ(f.report(0, 0, 0.1, 0.0), JetVerdict::none);
  EXPECT_EQ(f.report(0, 1, 0.1, 0.0), JetVerdict::none);
  EXPECT_EQ(f.report(0, 5, 0.1, 0.0), JetVerdict::none) << "a gap: the window is not full";
  EXPECT_EQ(f.report(0, 6, 0.1, 0.0), JetVerdict::none);
  EXPECT_EQ(f.report(0, 7, 0.1, 0.0), JetVerdict::none);
  EXPECT_EQ(f.report(0, 8, 0.1, 0.0), JetVerdict::none);
  EXPECT_EQ(f.report(0, 9, 0.1, 0.0), JetVerdict::more);
  f.isolate(1);  // its bank's latch shut for jet 0
  EXPECT_FALSE(f.available(1));
  EXPECT_EQ(f.report(1, 0, 0.1, 0.0), JetVerdict::none);
}

TEST(JetFdir, TheLastJetOfItsKindIsReportedOncePerEpisodeAndKept) {
  JetFdirParams p = two_jets();
  p.isolable[0] = false;  // no other bank gives its torque
  JetFdir f(p);
  int verdicts = 0;
  for (int64_t k = 0; k < 20; ++k) verdicts += f.report(0, k, 0.1, 0.0) == JetVerdict::more ? 1 : 0;  // stuck open
  EXPECT_EQ(verdicts, 1) << "one verdict for one episode";
  EXPECT_TRUE(f.available(0)) << "kept: the only jet of its torque";
  for (int64_t k = 20; k < 30; ++k) EXPECT_EQ(f.report(0, k, 0.0, 0.0), JetVerdict::none);  // freed
  for (int64_t k = 30; k < 40; ++k) verdicts += f.report(0, k, 0.1, 0.0) == JetVerdict::more ? 1 : 0;
  EXPECT_EQ(verdicts, 2) << "a new episode, a new verdict";
}

TEST(JetFdir, BadParametersAreRefused) {
  JetFdirParams p;
  p.jets = 9;
  EXPECT_THROW(JetFdir{p}, std::invalid_argument);
  p.jets = 1;
  p.persistence = 0;
  EXPECT_THROW(JetFdir{p}, std::invalid_argument);
}

}  // namespace
