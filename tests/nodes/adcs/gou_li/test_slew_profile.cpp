// Fig. 2 command generator (seed 000): the trapezoidal rate profile, its triangular and
// cruise-less variants and the jerk-limited corners, checked for continuity, piecewise
// structure, exact end angles, and rate/acceleration integrating to angle/rate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "nodes/adcs/gou_li/slew_profile.hpp"

namespace hil::adcs::gou_li {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kExact = 1e-12;          // absolute [rad], [rad/s], closed-form identities
constexpr double kContinuityStep = 1e-7;  // [s] probe to the left of a boundary
constexpr unsigned kSeed = 20040509u;     // fixed: the paper's revision date

// Simpson's rule on [a, b] is exact for cubics, and between boundaries the rate is at most
// quadratic (the angle cubic), so integrating segment by segment is exact to rounding.
template <class F>
double integrate_piecewise(const SlewProfile& p, F f, double t_from, double t_to) {
  std::vector<double> cuts{t_from};
  for (std::size_t i = 0; i <= p.segment_count(); ++i) {
    const double b = p.segment_start_s(i);
    if (b > t_from && b < t_to) cuts.push_back(b);
  }
  cuts.push_back(t_to);
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double a = cuts[i], b = cuts[i + 1];
    const double m = 0.5 * (a + b);
    // The right end is sampled just inside [a, b) so each panel sees one polynomial piece.
    sum += (b - a) / 6.0 * (f(a) + 4.0 * f(m) + f(std::nextafter(b, a)));
  }
  return sum;
}

// Checks every structural property of one profile; returns the worst integral residual.
double check_profile(const SlewProfile& p) {
  const SlewParams& prm = p.params();
  const double t0 = prm.start_time_s;
  double worst = 0.0;
  // Holds before and after.
  const AxisSetpoint before = p.at(t0 - 1.0);
  EXPECT_EQ(before.angle_rad, prm.start_angle_rad);
  EXPECT_EQ(before.rate_rad_s, 0.0);
  EXPECT_EQ(before.accel_rad_s2, 0.0);
  const AxisSetpoint after = p.at(p.end_time_s() + 1.0);
  EXPECT_NEAR(after.angle_rad, prm.start_angle_rad + prm.total_angle_rad, kExact);
  EXPECT_EQ(after.rate_rad_s, 0.0);
  // Continuity of angle and rate (and of acceleration with jerk-limited corners) at every
  // boundary including the start and the end.
  const double jerk = prm.corner_time_s > 0.0 ? prm.accel_rad_s2 / prm.corner_time_s : 0.0;
  for (std::size_t i = 0; i <= p.segment_count(); ++i) {
    const double tb = p.segment_start_s(i);
    const AxisSetpoint l = p.at(tb - kContinuityStep);
    const AxisSetpoint r = p.at(tb);
    EXPECT_LE(std::abs(r.angle_rad - l.angle_rad), p.peak_rate_rad_s() * kContinuityStep + kExact)
        << "boundary " << i;
    EXPECT_LE(std::abs(r.rate_rad_s - l.rate_rad_s),
              p.peak_accel_rad_s2() * kContinuityStep + kExact)
        << "boundary " << i;
    if (prm.corner_time_s > 0.0) {
      EXPECT_LE(std::abs(r.accel_rad_s2 - l.accel_rad_s2), jerk * kContinuityStep + kExact);
    }
  }
  // Limits.
  for (int n = 0; n <= 2000; ++n) {
    const double t = t0 - 1.0 + (p.end_time_s() - t0 + 2.0) * n / 2000.0;
    const AxisSetpoint s = p.at(t);
    EXPECT_LE(std::abs(s.rate_rad_s), prm.max_rate_rad_s * (1 + 1e-12) + kExact);
    EXPECT_LE(std::abs(s.accel_rad_s2), prm.accel_rad_s2 * (1 + 1e-12));
  }
  // Integral of rate equals angle, integral of acceleration equals rate, at several end times.
  auto rate = [&](double t) { return p.at(t).rate_rad_s; };
  auto acc = [&](double t) { return p.at(t).accel_rad_s2; };
  for (int n = 0; n <= 20; ++n) {
    const double t = t0 - 0.5 + (p.end_time_s() - t0 + 1.0) * n / 20.0;
    const double from = t0 - 1.0;
    const double d_angle = p.at(t).angle_rad - p.at(from).angle_rad;
    const double d_rate = p.at(t).rate_rad_s - p.at(from).rate_rad_s;
    const double r1 = std::abs(integrate_piecewise(p, rate, from, t) - d_angle);
    const double r2 = std::abs(integrate_piecewise(p, acc, from, t) - d_rate);
    EXPECT_LT(r1, kExact) << "t = " << t;
    EXPECT_LT(r2, kExact) << "t = " << t;
    worst = std::max({worst, r1, r2});
  }
  return worst;
}

TEST(GouLiSlew, Fig2TrapezoidTimesAndAmplitudes) {
  const SlewProfile p(paper_fig2_slew());
  EXPECT_EQ(p.segment_count(), 3u);  // accelerate, cruise, decelerate
  EXPECT_NEAR(p.segment_start_s(0), 10.0, kExact);
  EXPECT_NEAR(p.segment_start_s(1), 20.0, 1e-9);
  EXPECT_NEAR(p.segment_start_s(2), 40.0, 1e-9);
  EXPECT_NEAR(p.end_time_s(), 50.0, 1e-9);
  EXPECT_NEAR(p.peak_rate_rad_s(), 2.0 * kDeg, kExact);
  EXPECT_NEAR(p.accel_phase_s(), 10.0, 1e-9);
  EXPECT_NEAR(p.cruise_s(), 20.0, 1e-9);
  EXPECT_NEAR(p.end_angle_rad(), 60.0 * kDeg, kExact);
  // Closed form at a few instants: 1/2 a t^2 during acceleration, then linear.
  EXPECT_NEAR(p.at(15.0).angle_rad, 0.5 * 0.2 * kDeg * 25.0, kExact);
  EXPECT_NEAR(p.at(30.0).angle_rad, (10.0 + 2.0 * 10.0) * kDeg, kExact);
  EXPECT_NEAR(p.at(45.0).angle_rad, (60.0 - 0.5 * 0.2 * 25.0) * kDeg, kExact);
  EXPECT_NEAR(p.at(30.0).rate_rad_s, 2.0 * kDeg, kExact);
  const double worst = check_profile(p);
  std::printf("[ slew ] Fig. 2: worst integral residual %.3g\n", worst);
}

TEST(GouLiSlew, AccelerationIsPiecewiseConstantForTheSharpTrapezoid) {
  const SlewProfile p(paper_fig2_slew());
  const double a = paper_fig2_slew().accel_rad_s2;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> t(0.0, 60.0);
  for (int n = 0; n < 5000; ++n) {
    const double tt = t(rng);
    const double acc = p.at(tt).accel_rad_s2;
    ASSERT_TRUE(acc == 0.0 || acc == a || acc == -a) << tt;
    // Same value anywhere in the same piece (boundaries 10, 20, 40, 50 s; holds outside).
    const double cuts[] = {-1e9, 10.0, 20.0, 40.0, 50.0, 1e9};
    std::size_t k = 0;
    while (tt >= cuts[k + 1]) ++k;
    const double mid = k == 0 ? 5.0 : (k == 4 ? 55.0 : 0.5 * (cuts[k] + cuts[k + 1]));
    ASSERT_EQ(p.at(mid).accel_rad_s2, acc) << tt;
  }
  EXPECT_EQ(p.at(12.0).accel_rad_s2, a);
  EXPECT_EQ(p.at(30.0).accel_rad_s2, 0.0);
  EXPECT_EQ(p.at(44.0).accel_rad_s2, -a);
}

TEST(GouLiSlew, TriangularVariantReachesTheSameEndAngle) {
  const SlewParams base = paper_fig2_slew();
  const SlewProfile trap(base);
  const SlewProfile tri(triangular(base));
  EXPECT_EQ(tri.segment_count(), 2u);
  EXPECT_EQ(tri.cruise_s(), 0.0);
  EXPECT_NEAR(tri.end_angle_rad(), trap.end_angle_rad(), kExact);
  EXPECT_NEAR(tri.at(1e3).angle_rad, trap.at(1e3).angle_rad, kExact);
  const double D = base.total_angle_rad, a = base.accel_rad_s2;
  EXPECT_NEAR(tri.peak_rate_rad_s(), std::sqrt(a * D), kExact);
  EXPECT_NEAR(tri.end_time_s() - base.start_time_s, 2.0 * std::sqrt(D / a), 1e-9);
  check_profile(tri);
}

TEST(GouLiSlew, WithoutCruiseIsThePapersXAntennaCommand) {
  const SlewParams base = paper_fig2_slew();
  const SlewProfile full(base);
  const SlewProfile x(without_cruise(base));
  EXPECT_EQ(x.cruise_s(), 0.0);
  EXPECT_NEAR(x.peak_rate_rad_s(), full.peak_rate_rad_s(), kExact);
  EXPECT_NEAR(x.accel_phase_s(), full.accel_phase_s(), 1e-9);
  EXPECT_NEAR(x.end_angle_rad(), 20.0 * kDeg, kExact);  // 60 deg minus 20 s at 2 deg/s
  EXPECT_NEAR(x.end_time_s(), 30.0, 1e-9);
  // Identical to the full slew while accelerating.
  for (double t : {10.0, 13.0, 17.5, 19.999}) {
    EXPECT_NEAR(x.at(t).angle_rad, full.at(t).angle_rad, kExact);
    EXPECT_NEAR(x.at(t).rate_rad_s, full.at(t).rate_rad_s, kExact);
  }
  check_profile(x);
}

TEST(GouLiSlew, ShortSlewFallsBackToTriangular) {
  SlewParams p = paper_fig2_slew();
  p.total_angle_rad = 5.0 * kDeg;  // < v^2 / a = 20 deg
  const SlewProfile s(p);
  EXPECT_EQ(s.cruise_s(), 0.0);
  EXPECT_NEAR(s.peak_rate_rad_s(), std::sqrt(p.accel_rad_s2 * p.total_angle_rad), kExact);
  EXPECT_LT(s.peak_rate_rad_s(), p.max_rate_rad_s);
  EXPECT_NEAR(s.end_angle_rad(), 5.0 * kDeg, kExact);
  check_profile(s);
}

TEST(GouLiSlew, NegativeSlewMirrorsThePositiveOne) {
  SlewParams p = paper_fig2_slew();
  p.start_angle_rad = 0.3;
  const SlewProfile up(p);
  const SlewProfile down(with_end_angle(p, 0.3 - p.total_angle_rad));
  for (double t = 0.0; t < 60.0; t += 0.37) {
    EXPECT_NEAR(down.at(t).angle_rad - 0.3, -(up.at(t).angle_rad - 0.3), kExact);
    EXPECT_NEAR(down.at(t).rate_rad_s, -up.at(t).rate_rad_s, kExact);
    EXPECT_EQ(down.at(t).accel_rad_s2, -up.at(t).accel_rad_s2);
  }
  check_profile(down);
}

TEST(GouLiSlew, ZeroAngleHoldsAndDefaultHoldsZero) {
  SlewParams p = paper_fig2_slew();
  p.start_angle_rad = -0.2;
  p.total_angle_rad = 0.0;
  const SlewProfile s(p);
  EXPECT_EQ(s.segment_count(), 0u);
  for (double t : {-5.0, 10.0, 30.0, 100.0}) {
    EXPECT_EQ(s.at(t).angle_rad, -0.2);
    EXPECT_EQ(s.at(t).rate_rad_s, 0.0);
  }
  const SlewProfile d;
  EXPECT_EQ(d.at(3.0).angle_rad, 0.0);
}

TEST(GouLiSlew, JerkLimitedCornersKeepAngleRateLimitAndAcceleration) {
  SlewParams p = paper_fig2_slew();
  p.corner_time_s = 2.0;
  const SlewProfile s(p);
  EXPECT_EQ(s.segment_count(), 7u);
  EXPECT_NEAR(s.end_angle_rad(), 60.0 * kDeg, kExact);
  EXPECT_NEAR(s.peak_rate_rad_s(), 2.0 * kDeg, kExact);
  EXPECT_NEAR(s.peak_accel_rad_s2(), 0.2 * kDeg, kExact);
  EXPECT_NEAR(s.accel_phase_s(), 10.0 + 2.0, 1e-9);  // v/a + t_j
  EXPECT_NEAR(s.end_time_s(), 50.0 + 2.0, 1e-9);     // one t_j longer than the trapezoid
  // The jerk is a / t_j on the ramps.
  const double j = p.accel_rad_s2 / p.corner_time_s;
  EXPECT_NEAR((s.at(11.0).accel_rad_s2 - s.at(10.5).accel_rad_s2) / 0.5, j, 1e-12);
  check_profile(s);
}

TEST(GouLiSlew, JerkLimitedShortSlewsWhereTheRampsMeet) {
  SlewParams p = paper_fig2_slew();
  p.corner_time_s = 4.0;
  p.total_angle_rad = 2.0 * p.accel_rad_s2 * 16.0 * 0.5;  // below 2 a t_j^2
  const SlewProfile s(p);
  EXPECT_LT(s.peak_accel_rad_s2(), p.accel_rad_s2);
  EXPECT_EQ(s.cruise_s(), 0.0);
  EXPECT_EQ(s.segment_count(), 4u);
  check_profile(s);
  // Rate-limited with meeting ramps: v_max below a t_j gives a cruise at v_max.
  SlewParams q = paper_fig2_slew();
  q.corner_time_s = 20.0;  // a t_j = 4 deg/s > v_max = 2 deg/s
  const SlewProfile r(q);
  EXPECT_NEAR(r.peak_rate_rad_s(), q.max_rate_rad_s, kExact);
  EXPECT_LT(r.peak_accel_rad_s2(), q.accel_rad_s2);
  EXPECT_GT(r.cruise_s(), 0.0);
  check_profile(r);
  check_profile(SlewProfile(without_cruise(q)));
}

// Random parameters (fixed seed) through every branch.
class GouLiSlewSweep : public ::testing::TestWithParam<int> {};

TEST_P(GouLiSlewSweep, InvariantsHold) {
  std::mt19937 rng(kSeed + static_cast<unsigned>(GetParam()));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SlewParams p;
  p.start_time_s = -5.0 + 20.0 * u(rng);
  p.start_angle_rad = -1.0 + 2.0 * u(rng);
  p.total_angle_rad = (u(rng) < 0.5 ? -1.0 : 1.0) * (0.01 + 2.0 * u(rng));
  p.max_rate_rad_s = 0.005 + 0.1 * u(rng);
  p.accel_rad_s2 = 0.001 + 0.02 * u(rng);
  p.corner_time_s = GetParam() % 3 == 0 ? 0.0 : 10.0 * u(rng);
  const SlewProfile s(p);
  check_profile(s);
  EXPECT_NEAR(s.end_angle_rad(), p.start_angle_rad + p.total_angle_rad, kExact);
  const SlewProfile t(triangular(p));
  check_profile(t);
  EXPECT_NEAR(t.at(t.end_time_s()).angle_rad, s.at(s.end_time_s()).angle_rad, kExact);
  EXPECT_LE(t.end_time_s(), s.end_time_s() + 1e-9);  // no rate limit: never slower
  const SlewProfile x(without_cruise(p));
  check_profile(x);
  EXPECT_EQ(x.cruise_s(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Random, GouLiSlewSweep, ::testing::Range(0, 24));

TEST(GouLiSlew, BadParametersAreRejectedByName) {
  auto expect_rejected = [](SlewParams p, const std::string& field) {
    try {
      const SlewProfile s(p);
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const SlewParams good = paper_fig2_slew();
  SlewParams p = good;
  p.accel_rad_s2 = 0.0;
  expect_rejected(p, "accel_rad_s2");
  p = good;
  p.accel_rad_s2 = std::numeric_limits<double>::infinity();
  expect_rejected(p, "accel_rad_s2");
  p = good;
  p.max_rate_rad_s = -1.0;
  expect_rejected(p, "max_rate_rad_s");
  p = good;
  p.max_rate_rad_s = std::nan("");
  expect_rejected(p, "max_rate_rad_s");
  p = good;
  p.corner_time_s = -0.1;
  expect_rejected(p, "corner_time_s");
  p = good;
  p.total_angle_rad = std::nan("");
  expect_rejected(p, "total_angle_rad");
  p = good;
  p.start_time_s = std::numeric_limits<double>::infinity();
  expect_rejected(p, "start_time_s");
  p = good;
  p.start_angle_rad = std::nan("");
  expect_rejected(p, "start_angle_rad");
  p = good;
  p.accel_rad_s2 = -1.0;
  EXPECT_THROW((void)without_cruise(p), std::invalid_argument);
  std::array<SlewParams, kDof> axes = paper_section3_command();
  axes[kBetaZ].accel_rad_s2 = 0.0;
  try {
    const CommandGenerator g(axes);
    ADD_FAILURE() << "accepted a bad axis";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("axis 6"), std::string::npos) << e.what();
  }
}

TEST(GouLiSlew, Section3CommandForAllSevenAxes) {
  const CommandGenerator g(paper_section3_command());
  EXPECT_NEAR(g.end_time_s(), 50.0, 1e-9);
  for (double t = 0.0; t <= 60.0; t += 0.25) {
    const GeneralizedSetpoint c = g.at(t);
    EXPECT_EQ(c.q_rad.head<3>(), Eigen::Vector3d::Zero());  // the body holds zero attitude
    EXPECT_EQ(c.qdd_rad_s2.head<3>(), Eigen::Vector3d::Zero());
    EXPECT_EQ(c.q_rad(kAlphaX), c.q_rad(kBetaX));
    EXPECT_EQ(c.q_rad(kAlphaZ), c.q_rad(kBetaZ));
    EXPECT_EQ(c.q_rad(kAlphaZ), g.axis(kAlphaZ).at(t).angle_rad);
    EXPECT_EQ(c.qd_rad_s(kAlphaX), g.axis(kAlphaX).at(t).rate_rad_s);
  }
  EXPECT_NEAR(g.at(100.0).q_rad(kAlphaX), 20.0 * kDeg, kExact);
  EXPECT_NEAR(g.at(100.0).q_rad(kBetaZ), 60.0 * kDeg, kExact);
}

}  // namespace
}  // namespace hil::adcs::gou_li
