// Wheel FDIR (nodes/adcs/wheel_fdir.hpp) against a rotor stepped here with the drive's first-
// order torque response and bearing friction: nominal wheels raise nothing over long runs, and
// each wheel fault is isolated by the residual that should see it, after the persistence.
#include "nodes/adcs/wheel_fdir.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace hil::adcs {
namespace {

constexpr double kI = 0.01;    // [kg m^2] rotor
constexpr double kT = 0.1;     // [s] control period
constexpr double kTau = 0.015; // [s] motor time constant

WheelFdirParams params(std::size_t n = 1) {
  WheelFdirParams p;
  p.wheels = n;
  for (std::size_t i = 0; i < n; ++i) p.rotor_inertia_kg_m2[i] = kI;
  p.period_s = kT;
  return p;
}

// One wheel: the drive's torque follows the command with time constant kTau; the report of
// tick j gives h(j) and the mean torque over [j, j+1) (as the emulated drive does).
struct Rotor {
  double h = 0.2;      // [N m s]
  double torque = 0.0; // [N m] motor torque now
  double friction = 3e-4;
  double T = kT;
  // Steps one period under command c; returns the mean motor torque over it.
  double step(double c, double available = 1.0) {
    const double target = c * available;
    const double a = std::exp(-T / kTau);
    const double mean = target + (torque - target) * kTau / T * (1.0 - a);
    torque = target + (torque - target) * a;
    h += (mean - std::copysign(friction, h)) * T;
    return mean;
  }
  // The momentum as the flight software sees it: speed through the 0.01 rad/s tachometer.
  [[nodiscard]] double measured_h() const { return std::round(h / kI / 0.01) * 0.01 * kI; }
};

double command(int k) { return 0.08 * std::sin(0.05 * k) + (k % 50 == 0 ? 0.02 : 0.0); }

TEST(WheelFdir, NominalWheelsRaiseNothingOverALongRun) {
  WheelFdir f(params());
  Rotor r;
  for (int k = 0; k < 20000; ++k) {
    const double h0 = r.h;
    const double c = command(k);
    const double mean = r.step(c);
    // Report of tick k: h(k) (before the step) and the torque over [k, k+1).
    EXPECT_EQ(f.report(0, k, h0, mean, c), WheelVerdict::none) << "tick " << k;
  }
  EXPECT_TRUE(f.available(0));
  EXPECT_EQ(f.symptoms(), 0u);
}

TEST(WheelFdir, QuantisedSpeedsAtFiftyHertzRaiseNothing) {
  // 50 Hz control (seed 000's rate): one tachometer step is already 0.005 N m over a period.
  auto p = params();
  p.period_s = 0.02;
  WheelFdir f(p);
  Rotor r;
  r.T = 0.02;
  for (int k = 0; k < 20000; ++k) {
    const double h0 = r.measured_h();
    const double c = 0.09 * std::sin(0.3 * k) * std::cos(0.011 * k);  // busy, full-scale commands
    const double mean = r.step(c);
    EXPECT_EQ(f.report(0, k, h0, mean, c), WheelVerdict::none) << "tick " << k;
  }
  EXPECT_TRUE(f.available(0));
}

TEST(WheelFdir, FullScaleCommandStepsAreWithinTheDriveLagAllowance) {
  WheelFdir f(params());
  Rotor r;
  for (int k = 0; k < 200; ++k) {
    const double c = (k / 2) % 2 ? 0.1 : -0.1;  // a full-scale reversal every second tick
    const double h0 = r.h;
    const double mean = r.step(c);
    EXPECT_EQ(f.report(0, k, h0, mean, c), WheelVerdict::none) << "tick " << k;
  }
}

TEST(WheelFdir, SeizedBearingIsIsolatedByTheBearingResidualAfterThePersistence) {
  WheelFdir f(params());
  Rotor r;
  int k = 0;
  for (; k < 100; ++k) {
    const double h0 = r.h;
    ASSERT_EQ(f.report(0, k, h0, r.step(0.05), 0.05), WheelVerdict::none);
  }
  // Seized: the rotor turns with the body from now on (h ~ 0), the motor still drives.
  int isolated_at = -1;
  for (; k < 110; ++k) {
    const double mean = r.step(0.05);
    const auto v = f.report(0, k, 1e-4, mean, 0.05);
    if (v != WheelVerdict::none) {
      EXPECT_EQ(v, WheelVerdict::isolated_bearing);
      isolated_at = k;
      break;
    }
  }
  EXPECT_EQ(isolated_at, 102);  // the jump at 100, then held against the motor at 101 and 102
  EXPECT_TRUE(f.isolated(0));
  EXPECT_FALSE(f.available(0));
  // Latched: a later healthy-looking report does not bring it back, and it says nothing more.
  EXPECT_EQ(f.report(0, k + 1, 1e-4, 0.0, 0.0), WheelVerdict::none);
  EXPECT_FALSE(f.available(0));
}

TEST(WheelFdir, TorqueLossIsIsolatedByTheDriveResidual) {
  WheelFdir f(params());
  Rotor r;
  int k = 0;
  for (; k < 50; ++k) {
    const double h0 = r.h;
    ASSERT_EQ(f.report(0, k, h0, r.step(0.05), 0.05), WheelVerdict::none);
  }
  WheelVerdict v = WheelVerdict::none;
  int n = 0;
  for (; k < 60 && v == WheelVerdict::none; ++k, ++n) {
    const double h0 = r.h;
    const double mean = r.step(0.05, 0.0);  // the drive delivers nothing, and says so
    v = f.report(0, k, h0, mean, 0.05);
  }
  EXPECT_EQ(v, WheelVerdict::isolated_drive);
  EXPECT_EQ(n, 3);
}

TEST(WheelFdir, StuckTachometerIsIsolated) {
  WheelFdir f(params());
  Rotor r;
  for (int k = 0; k < 30; ++k) {
    const double h0 = r.h;
    ASSERT_EQ(f.report(0, k, h0, r.step(0.05), 0.05), WheelVerdict::none);
  }
  const double stuck = r.h;
  WheelVerdict v = WheelVerdict::none;
  for (int k = 30; k < 40 && v == WheelVerdict::none; ++k) v = f.report(0, k, stuck, r.step(0.05), 0.05);
  EXPECT_EQ(v, WheelVerdict::isolated_bearing);
}

TEST(WheelFdir, SmallCommandsOnASeizedWheelAreBelowWhatAResidualCanSee) {
  // The physics limit of the method: a seized rotor already at rest, asked for less torque than
  // the threshold, looks like a healthy one. The drive's stall EMCY is then the only witness.
  WheelFdir f(params());
  for (int k = 0; k < 100; ++k) EXPECT_EQ(f.report(0, k, 0.0, 0.005, 0.005), WheelVerdict::none);
  EXPECT_EQ(f.health(0, true, 1, 0x7121), WheelVerdict::isolated_emcy);
  EXPECT_FALSE(f.available(0));
}

TEST(WheelFdir, GapsInTheReportsAreNotResiduals) {
  WheelFdir f(params());
  Rotor r;
  double h0 = r.h;
  EXPECT_EQ(f.report(0, 0, h0, r.step(0.05), 0.05), WheelVerdict::none);
  for (int k = 1; k < 20; ++k) r.step(0.05);  // ticks 1..19 never reported
  for (int k = 20; k < 30; ++k) {
    h0 = r.h;
    EXPECT_EQ(f.report(0, k, h0, r.step(0.05), 0.05), WheelVerdict::none) << "tick " << k;
  }
}

TEST(WheelFdir, HardwareEmcysIsolateCommunicationOnesDoNot) {
  WheelFdir f(params(2));
  EXPECT_EQ(f.health(0, true, 1, 0x8240), WheelVerdict::none);  // SYNC length: communication
  EXPECT_TRUE(f.available(0));
  EXPECT_EQ(f.health(0, true, 1, 0x7121), WheelVerdict::none);  // no new EMCY: count unchanged
  EXPECT_EQ(f.health(0, true, 2, 0x7121), WheelVerdict::isolated_emcy);
  EXPECT_EQ(f.health(0, true, 3, 0x7121), WheelVerdict::none);  // once
  EXPECT_TRUE(WheelFdir::isolating_emcy(0x5000));
  EXPECT_TRUE(WheelFdir::isolating_emcy(0x2310));
  EXPECT_FALSE(WheelFdir::isolating_emcy(0x8140));
  EXPECT_FALSE(WheelFdir::isolating_emcy(0x6100));
  EXPECT_FALSE(WheelFdir::isolating_emcy(0x0000));
  EXPECT_TRUE(f.available(1));
}

TEST(WheelFdir, ASilentWheelIsUnavailableWhileSilentButNotIsolated) {
  WheelFdir f(params());
  EXPECT_EQ(f.health(0, false, 0, 0), WheelVerdict::none);
  EXPECT_FALSE(f.available(0));
  EXPECT_FALSE(f.isolated(0));
  EXPECT_EQ(f.health(0, true, 0, 0), WheelVerdict::none);
  EXPECT_TRUE(f.available(0));
}

TEST(WheelFdir, RefusesBadParameters) {
  auto p = params();
  p.period_s = 0.0;
  EXPECT_THROW(WheelFdir{p}, std::invalid_argument);
  p = params();
  p.residual_threshold_Nm = -1.0;
  EXPECT_THROW(WheelFdir{p}, std::invalid_argument);
  p = params();
  p.residual_persistence = 0;
  EXPECT_THROW(WheelFdir{p}, std::invalid_argument);
  p = params();
  p.rotor_inertia_kg_m2[0] = 0.0;
  EXPECT_THROW(WheelFdir{p}, std::invalid_argument);
  p = params();
  p.residual_persistence = WheelFdir::kMaxWindow + 1;
  EXPECT_THROW(WheelFdir{p}, std::invalid_argument);
  p = params();
  p.wheels = msg::kMaxWheels + 1;
  EXPECT_THROW(WheelFdir{p}, std::invalid_argument);
}

}  // namespace
}  // namespace hil::adcs
