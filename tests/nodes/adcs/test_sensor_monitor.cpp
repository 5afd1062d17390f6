// The flight software's sensor monitor: a spinning, slowing body seen by a noisy gyro and an
// exact star tracker. Quiet runs raise nothing; each fault gives its own detection once, at
// the tick the detector's logic says, and its "back to normal" once it is gone.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/adcs/sensor_monitor.hpp"
#include "tests/support/alloc_counter.hpp"

namespace hil::adcs {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kPeriod = 0.1;  // 10 Hz, as the skeleton scenarios

struct Event {
  uint64_t tick;
  std::string target, kind, message;
};

/// Body turning about a fixed axis at a rate falling linearly in time (the attitude is then
/// exact in closed form), sampled every tick, with what the faults do to the samples.
struct Bench {
  explicit Bench(double noise_rad_s, uint64_t seed = 7)
      : noise(noise_rad_s), monitor(SensorMonitorConfig::defaults(noise_rad_s, kPeriod)), rng(seed) {}

  double noise;
  SensorMonitor monitor;
  std::mt19937_64 rng;
  std::normal_distribution<double> unit{0.0, 1.0};
  const Eigen::Vector3d axis = Eigen::Vector3d(0.6, -0.5, 0.62).normalized();
  const double omega0 = 1.0 * kDeg, alpha = -0.002 * kDeg;  // [rad/s], [rad/s^2]
  // Fault effects of the coming ticks.
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  double extra_noise = 0.0;
  bool gyro_valid = true, gyro_sent = true, att_valid = true;
  std::vector<Event> events;
  bool record = true;  ///< keep the events (strings: the heap); false: count them only
  std::size_t popped = 0;

  void tick(uint64_t k) {
    const double t = static_cast<double>(k) * kPeriod;
    const auto t_ns = static_cast<int64_t>(k) * 100'000'000;
    msg::AttitudeSample a{};
    a.t_ns = t_ns;
    a.tick = k;
    const Eigen::Quaterniond q(Eigen::AngleAxisd(omega0 * t + 0.5 * alpha * t * t, axis));
    a.q_BN = {q.w(), q.x(), q.y(), q.z()};
    a.valid = att_valid;
    monitor.on_attitude(a, t_ns);  // the node's clock: real time
    pop();
    if (!gyro_sent) return;
    msg::GyroSample g{};
    g.t_ns = t_ns;
    g.tick = k;
    const Eigen::Vector3d w = (omega0 + alpha * t) * axis + bias;
    const double s = std::hypot(noise, extra_noise);
    for (int i = 0; i < 3; ++i) g.omega_BN_B[static_cast<std::size_t>(i)] = w[i] + s * unit(rng);
    g.valid = gyro_valid;
    if (!gyro_valid) g.omega_BN_B = {};
    monitor.on_gyro(g, t_ns);
    pop();
  }
  /// Tick k's samples as the node makes them: gyro, attitude (for batches).
  msg::GyroSample gyro_sample(uint64_t k) {
    const double t = static_cast<double>(k) * kPeriod;
    msg::GyroSample g{};
    g.t_ns = static_cast<int64_t>(k) * 100'000'000;
    g.tick = k;
    const Eigen::Vector3d w = (omega0 + alpha * t) * axis;
    for (int i = 0; i < 3; ++i) g.omega_BN_B[static_cast<std::size_t>(i)] = w[i] + noise * unit(rng);
    g.valid = true;
    return g;
  }
  msg::AttitudeSample attitude_sample(uint64_t k) const {
    const double t = static_cast<double>(k) * kPeriod;
    msg::AttitudeSample a{};
    a.t_ns = static_cast<int64_t>(k) * 100'000'000;
    a.tick = k;
    const Eigen::Quaterniond q(Eigen::AngleAxisd(omega0 * t + 0.5 * alpha * t * t, axis));
    a.q_BN = {q.w(), q.x(), q.y(), q.z()};
    a.valid = true;
    return a;
  }
  void run(uint64_t from, uint64_t to) {
    for (uint64_t k = from; k < to; ++k) tick(k);
  }
  void pop() {
    SensorDetection d;
    while (monitor.pop(d)) {
      ++popped;
      if (record) events.push_back({d.tick, d.target, d.kind, d.message.data()});
    }
  }
  [[nodiscard]] std::string list() const {
    std::string out;
    for (const auto& e : events) out += std::to_string(e.tick) + " " + e.kind + ": " + e.message + "\n";
    return out;
  }
};

constexpr double kGyroNoise = 2e-5;  // [rad/s] 1 sigma per axis, as the fault scenarios

TEST(SensorMonitor, DefaultsFollowTheRateAndTheDeclaredNoise) {
  const auto c = SensorMonitorConfig::defaults(kGyroNoise, 0.1);
  EXPECT_EQ(c.window, 20u);  // 2 s
  EXPECT_EQ(SensorMonitorConfig::defaults(0.0, 0.02).window, 100u);
  EXPECT_EQ(SensorMonitorConfig::defaults(0.0, 0.001).window, SensorMonitor::kMaxWindow);
  EXPECT_EQ(SensorMonitorConfig::defaults(0.0, 1.0).window, SensorMonitor::kMinWindow);
  // A quiet gyro: the floors. A noisy one: the thresholds scale with its noise.
  EXPECT_DOUBLE_EQ(c.noise_threshold(), c.noise_floor_rad_s);
  EXPECT_DOUBLE_EQ(c.bias_threshold(0.0), c.bias_floor_rad_s);
  const auto noisy = SensorMonitorConfig::defaults(1e-3, 0.1);
  EXPECT_DOUBLE_EQ(noisy.noise_threshold(), 3e-3);
  EXPECT_NEAR(noisy.bias_threshold(0.0), 6.0 * 1e-3 / std::sqrt(20.0), 1e-15);
  EXPECT_NEAR(noisy.bias_threshold(2e-3), 6.0 * 2e-3 / std::sqrt(20.0), 1e-15);
}

TEST(SensorMonitor, RefusesBadConfiguration) {
  auto c = SensorMonitorConfig::defaults(0.0, 0.1);
  c.window = 4;
  EXPECT_THROW(SensorMonitor{c}, std::invalid_argument);
  c = SensorMonitorConfig::defaults(0.0, 0.1);
  c.period_s = 0.0;
  EXPECT_THROW(SensorMonitor{c}, std::invalid_argument);
  c = SensorMonitorConfig::defaults(0.0, 0.1);
  c.bias_floor_rad_s = -1.0;
  EXPECT_THROW(SensorMonitor{c}, std::invalid_argument);
  c = SensorMonitorConfig::defaults(0.0, 0.1);
  c.lost_ticks = 1;
  EXPECT_THROW(SensorMonitor{c}, std::invalid_argument);
}

TEST(SensorMonitor, QuietRunsRaiseNothing) {
  for (double noise : {0.0, kGyroNoise}) {
    Bench b(noise);
    b.run(0, 3000);
    EXPECT_TRUE(b.events.empty()) << "noise " << noise << ":\n" << b.list();
    EXPECT_EQ(b.monitor.residuals(), 2999u);
    const auto& c = b.monitor.config();
    EXPECT_LT(b.monitor.residual_max(), 0.5 * c.bias_threshold(0.0));
    EXPECT_LT(b.monitor.noise_max(), 0.5 * c.noise_threshold());
    if (noise > 0.0) {
      // The median estimate finds the gyro's noise.
      EXPECT_GT(b.monitor.noise_estimate(), 0.5 * noise);
      EXPECT_LT(b.monitor.noise_estimate(), 2.0 * noise);
    } else {
      EXPECT_LT(b.monitor.residual_max(), 1e-9);  // the residual is exact for this motion
    }
  }
}

TEST(SensorMonitor, BiasStepIsAResidualOnceAndClears) {
  Bench b(kGyroNoise);
  b.run(0, 1000);
  b.bias = Eigen::Vector3d(0.05 * kDeg, 0.0, 0.0);
  b.run(1000, 1600);
  b.bias.setZero();
  b.run(1600, 2400);
  ASSERT_EQ(b.events.size(), 2u) << b.list();
  EXPECT_EQ(b.events[0].kind, "gyro_residual");
  EXPECT_EQ(b.events[0].target, "gyro");
  // Threshold max(2e-4 rad/s, 6 sigma_rms / sqrt(20)), the step's own rms about
  // 8.7e-4 / sqrt(60): the window's mean passes it once 5 biased samples are in.
  EXPECT_GE(b.events[0].tick, 1003u);
  EXPECT_LE(b.events[0].tick, 1006u);
  // The message gives the window's mean so far (5 of 20 samples biased: about a quarter of
  // the step, on x).
  EXPECT_EQ(b.events[0].message.rfind("gyro - star tracker rate (+0.01", 0), 0u) << b.events[0].message;
  EXPECT_EQ(b.events[1].kind, "gyro_residual_ok");
  EXPECT_GT(b.events[1].tick, 1600u);
  EXPECT_LE(b.events[1].tick, 1620u);  // the window (20 samples) forgets it
  EXPECT_EQ(b.monitor.detections(), 1u);
  EXPECT_EQ(b.monitor.recoveries(), 1u);
}

TEST(SensorMonitor, NoiseRiseIsNoiseNotBias) {
  Bench b(kGyroNoise);
  b.run(0, 1000);
  b.extra_noise = 0.05 * kDeg;
  b.run(1000, 1600);
  b.extra_noise = 0.0;
  b.run(1600, 2400);
  ASSERT_EQ(b.events.size(), 2u) << b.list();
  EXPECT_EQ(b.events[0].kind, "gyro_noise");
  EXPECT_EQ(b.events[0].target, "gyro");
  // The median of the differences rises once about half the window is noisy.
  EXPECT_GE(b.events[0].tick, 1005u);
  EXPECT_LE(b.events[0].tick, 1016u);
  EXPECT_EQ(b.events[1].kind, "gyro_noise_ok");
  EXPECT_GT(b.events[1].tick, 1600u);
  EXPECT_LE(b.events[1].tick, 1620u);
}

TEST(SensorMonitor, SmallBiasUnderTheFloorIsNotReported) {
  // 0.005 deg/s = 8.7e-5 rad/s, under the 2e-4 rad/s floor: nominal, not a fault.
  Bench b(kGyroNoise);
  b.bias = Eigen::Vector3d(0.0, 0.0, 0.005 * kDeg);
  b.run(0, 2000);
  EXPECT_TRUE(b.events.empty()) << b.list();
}

TEST(SensorMonitor, InvalidGyroSamples) {
  Bench b(kGyroNoise);
  b.run(0, 1000);
  b.gyro_valid = false;
  b.run(1000, 1020);
  b.gyro_valid = true;
  b.run(1020, 1500);
  ASSERT_EQ(b.events.size(), 2u) << b.list();
  EXPECT_EQ(b.events[0].kind, "gyro_invalid");
  EXPECT_EQ(b.events[0].tick, 1002u);  // the third in a row
  EXPECT_EQ(b.events[0].message, "gyro: 3 samples in a row flagged invalid (since tick 1000)");
  EXPECT_EQ(b.events[1].kind, "gyro_ok");
  EXPECT_EQ(b.events[1].tick, 1029u);  // the tenth valid one
  // The gap restarts the residual window; the residuals after it are quiet again.
  EXPECT_LT(b.monitor.residuals(), 1499u);
}

TEST(SensorMonitor, TwoInvalidSamplesAreATransient) {
  Bench b(kGyroNoise);
  b.run(0, 100);
  b.gyro_valid = false;
  b.run(100, 102);
  b.gyro_valid = true;
  b.run(102, 400);
  EXPECT_TRUE(b.events.empty()) << b.list();
}

TEST(SensorMonitor, SilentGyroIsLost) {
  Bench b(kGyroNoise);
  b.run(0, 1000);
  b.gyro_sent = false;
  b.run(1000, 1030);
  b.gyro_sent = true;
  b.run(1030, 1200);
  ASSERT_EQ(b.events.size(), 2u) << b.list();
  EXPECT_EQ(b.events[0].kind, "gyro_lost");
  // The star tracker 5 ticks past the last gyro sample (999) at 1004, and still so two periods
  // of wall time later.
  EXPECT_EQ(b.events[0].tick, 1006u);
  EXPECT_EQ(b.events[0].message, "gyro: no sample since tick 999 (7 ticks)");
  EXPECT_EQ(b.events[1].kind, "gyro_ok");
  EXPECT_EQ(b.events[1].tick, 1039u);
}

TEST(SensorMonitor, BacklogAfterAStallIsNotALoss) {
  // The node stalled for 2 s and takes the queued samples, the star tracker's first: for a
  // moment the gyro looks 20 ticks behind. Nothing is lost, and the residuals pair up.
  Bench b(kGyroNoise);
  b.run(0, 1000);
  const uint64_t residuals = b.monitor.residuals();
  const int64_t now = 120'000'000'000;
  for (uint64_t k = 1000; k < 1020; ++k) b.monitor.on_attitude(b.attitude_sample(k), now);
  for (uint64_t k = 1000; k < 1020; ++k) b.monitor.on_gyro(b.gyro_sample(k), now + 500'000);
  b.pop();
  b.run(1020, 1100);
  EXPECT_TRUE(b.events.empty()) << b.list();
  EXPECT_EQ(b.monitor.residuals(), residuals + 100);
}

TEST(SensorMonitor, SilentStarTrackerIsLost) {
  // As in lockstep when the law does not wait for the attitude: gyro ticks go on alone.
  Bench b(kGyroNoise);
  b.run(0, 500);
  for (uint64_t k = 500; k < 520; ++k) b.monitor.on_gyro(b.gyro_sample(k), static_cast<int64_t>(k) * 100'000'000);
  b.pop();
  ASSERT_EQ(b.events.size(), 1u) << b.list();
  EXPECT_EQ(b.events[0].kind, "attitude_lost");
  EXPECT_EQ(b.events[0].target, "star_tracker");
  EXPECT_EQ(b.events[0].tick, 506u);
}

TEST(SensorMonitor, BlindedStarTracker) {
  Bench b(kGyroNoise);
  b.run(0, 1000);
  b.att_valid = false;
  b.run(1000, 1050);
  b.att_valid = true;
  b.run(1050, 1300);
  ASSERT_EQ(b.events.size(), 2u) << b.list();
  EXPECT_EQ(b.events[0].kind, "attitude_invalid");
  EXPECT_EQ(b.events[0].target, "star_tracker");
  EXPECT_EQ(b.events[0].tick, 1002u);
  EXPECT_EQ(b.events[1].kind, "attitude_ok");
  EXPECT_EQ(b.events[1].target, "star_tracker");
  EXPECT_EQ(b.events[1].tick, 1059u);
}

TEST(SensorMonitor, NoHeapWhileMonitoring) {
  Bench b(kGyroNoise);
  b.record = false;
  b.run(0, 100);
  const long before = hil::test::allocations();
  b.bias = Eigen::Vector3d(0.0, 0.1 * kDeg, 0.0);
  b.run(100, 200);
  b.bias.setZero();
  b.att_valid = false;
  b.run(200, 230);
  b.att_valid = true;
  b.run(230, 400);
  const long allocated = hil::test::allocations() - before;
  // Detections were made (residual, its end, attitude invalid, attitude ok), without the heap.
  EXPECT_EQ(b.popped, 4u);
  EXPECT_EQ(allocated, 0);
}

}  // namespace
}  // namespace hil::adcs
