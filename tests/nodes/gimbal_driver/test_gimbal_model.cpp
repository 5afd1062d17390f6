// Tests of the gimbal drive device model (nodes/gimbal_driver/gimbal_model.hpp) on a real
// canopen::Node built from config/devices/gimbal_motor.eds. The joint is integrated here
// (J theta'' = tau, torque held over the SYNC period, exactly), independently of the model.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "bus/canopen/eds.hpp"
#include "nodes/gimbal_driver/gimbal_model.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using hil::canopen::AbortCode;
using hil::canopen::NmtState;
using hil::canopen::Node;
using hil::canopen::NodeConfig;
using hil::canopen::test::drain;
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;
using hil::canopen::test::hex;
using namespace hil::gimbal_driver;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr uint8_t kId = 0x32;
constexpr double kDt = 0.02;  // [s] SYNC period (50 Hz, the gou_li scenarios)
constexpr int64_t kDtNs = 20'000'000;
const double kLsb = 2.0 * kPi / 524288.0;  // 19-bit encoder, computed independently
constexpr double kTol = 1e-12;

std::string source_path(const std::string& rel) { return std::string(HIL_SOURCE_DIR) + "/" + rel; }
std::string eds_path() { return source_path("config/devices/gimbal_motor.eds"); }

/// Clean, round numbers for the physics tests (no stepper, no backlash unless a test sets them).
GimbalParams test_params() {
  GimbalParams p;
  p.axis_count = 2;
  p.step_rad = 0.0;
  p.backlash_rad = 0.0;
  p.encoder_bits = 19;
  p.torque_constant_Nm_per_A = 0.1;
  p.gear_ratio = 100.0;
  p.gear_efficiency = 0.6;  // kt = 6 N m/A
  p.rate_limit_rad_s = 3.0 * kDeg;
  p.accel_limit_rad_s2 = 1.0 * kDeg;
  p.servo_bandwidth_rad_s = 3.0;
  p.servo_damping = 1.0;
  p.in_position_window_rad = 0.02 * kDeg;
  p.soft_limit_margin_rad = 2.0 * kDeg;
  p.hard_stop_bandwidth_rad_s = 10.0;
  p.hard_stop_damping = 0.7;
  for (AxisParams& a : p.axes) {
    a.max_torque_Nm = 0.1;
    a.min_rad = -kPi / 2;
    a.max_rad = kPi / 2;
    a.inertia_kg_m2 = 1.0;
  }
  return p;
}

/// Exact zero-order-hold integration of J theta'' = tau + external.
struct Joint {
  double J = 1.0;
  double theta = 0.0;
  double omega = 0.0;
  void advance(double tau, double dt) {
    const double acc = tau / J;
    theta += omega * dt + 0.5 * acc * dt * dt;
    omega += acc * dt;
  }
};

/// Model + node from the real EDS, configured and booted, as the runtime builds them.
struct Rig {
  explicit Rig(const GimbalParams& p = test_params())
      : model(p, kDt),
        node(hil::canopen::load_object_dictionary(eds_path(), kId), NodeConfig{kId, 256}, &model) {
    model.attach(node);
    model.configure();
    node.boot(0);
    boot_frames = drain(node.tx());
  }
  hil::canopen::RxResult push(const can_frame& f) { return node.on_frame(f, now); }
  void nmt(uint8_t cmd) { (void)push(F(0x000, {cmd, kId})); }
  void start() {
    nmt(0x01);
    EXPECT_EQ(node.state(), NmtState::operational);
  }
  /// One SYNC as the runtime does it: the stopped node does not step, so the runtime does.
  void sync() {
    model.begin_sync(tick);
    (void)push(F(0x080, {}));
    if (!model.synced()) model.step(tick, false, now);
    ++tick;
    now += kDtNs;
  }
  /// SYNC with the joints given to the model before and integrated after.
  void sync(Joint* joints, std::size_t n) {
    for (std::size_t a = 0; a < n; ++a) model.set_joint_state(a, joints[a].theta, joints[a].omega);
    sync();
    for (std::size_t a = 0; a < n; ++a) joints[a].advance(model.joint_torque_Nm(a), kDt);
  }
  template <typename T>
  void set(uint16_t index, uint8_t sub, T v) {
    ASSERT_EQ(node.od().set<T>(index, sub, v), AbortCode::none) << std::hex << index;
  }
  template <typename T>
  T get(uint16_t index, uint8_t sub) {
    return node.od().get<T>(index, sub).value();
  }
  std::vector<can_frame> frames() { return drain(node.tx()); }
  std::vector<can_frame> frames_with(uint32_t id) {
    std::vector<can_frame> out;
    for (const can_frame& f : frames()) {
      if (f.can_id == id) out.push_back(f);
    }
    return out;
  }

  GimbalMotorModel model;
  Node node;
  std::vector<can_frame> boot_frames;
  uint64_t tick = 0;
  int64_t now = 0;
};

std::array<uint8_t, 4> le32(int32_t v) {
  const auto u = static_cast<uint32_t>(v);
  return {static_cast<uint8_t>(u), static_cast<uint8_t>(u >> 8), static_cast<uint8_t>(u >> 16),
          static_cast<uint8_t>(u >> 24)};
}

can_frame pair_frame(uint32_t id, int32_t a, int32_t b) {
  const auto x = le32(a);
  const auto y = le32(b);
  return F(id, {x[0], x[1], x[2], x[3], y[0], y[1], y[2], y[3]});
}

int32_t urad(double rad) { return static_cast<int32_t>(std::llround(rad * 1e6)); }
/// The encoder reading an independent computation expects [rad].
double encoder_truth(double theta) { return std::round(theta / kLsb) * kLsb; }

// ---- Building blocks -------------------------------------------------------------------------

TEST(GimbalBlocks, PlayOperatorHasADeadBandOfItsWidth) {
  const double b = 0.2;
  double y = 0.0;
  y = play(y, 0.05, b);  // inside the band: output does not move
  EXPECT_EQ(y, 0.0);
  y = play(y, 0.5, b);  // pushes the upper edge: output follows 0.1 behind
  EXPECT_DOUBLE_EQ(y, 0.4);
  y = play(y, 0.35, b);  // reversal by less than b: dead band
  EXPECT_DOUBLE_EQ(y, 0.4);
  y = play(y, 0.25, b);  // reversal by 0.25 > b: output moves 0.05
  EXPECT_DOUBLE_EQ(y, 0.35);
  EXPECT_DOUBLE_EQ(play(1.0, 3.0, 0.0), 3.0);  // no play: identity
}

TEST(GimbalBlocks, QuantiseAndEncoderCounts) {
  const double step = 0.018 * kDeg;
  EXPECT_DOUBLE_EQ(quantise(0.1 * kDeg, step), 6 * step);
  EXPECT_DOUBLE_EQ(quantise(-0.1 * kDeg, step), -6 * step);
  EXPECT_EQ(quantise(0.123, 0.0), 0.123);
  EXPECT_EQ(encoder_counts(100.4 * kLsb, 19), 100);
  EXPECT_EQ(encoder_counts(-100.6 * kLsb, 19), -101);
  // One turn: pi reads as the most negative count, pi + 10 lsb wraps to -2^18 + 10.
  EXPECT_EQ(encoder_counts(kPi, 19), -262144);
  EXPECT_EQ(encoder_counts(kPi + 10.2 * kLsb, 19), -262144 + 10);
  EXPECT_EQ(encoder_counts(2 * kPi + 3.1 * kLsb, 19), 3);
}

TEST(GimbalBlocks, TrapezoidalReferenceRespectsRateAndAccelLimits) {
  const double v_max = 3.0 * kDeg, a_max = 1.0 * kDeg;
  for (const double target : {10.0 * kDeg, -10.0 * kDeg, 2.0 * kDeg, 0.004 * kDeg}) {
    Reference r{};
    double peak = 0.0;
    int steps = 0;
    double prev_v = 0.0;
    for (; steps < 5000 && !(r.angle_rad == target && r.rate_rad_s == 0.0); ++steps) {
      r = position_reference_step(r, target, v_max, a_max, kDt);
      ASSERT_LE(std::abs(r.rate_rad_s), v_max * (1 + kTol)) << steps;
      ASSERT_LE(std::abs(r.rate_rad_s - prev_v), a_max * kDt * (1 + 1e-9)) << steps;
      ASSERT_LE(r.angle_rad * std::copysign(1.0, target), std::abs(target) * (1 + kTol))
          << "overshoot at step " << steps;
      peak = std::max(peak, std::abs(r.rate_rad_s));
      prev_v = r.rate_rad_s;
    }
    ASSERT_LT(steps, 5000) << "never landed on " << target;
    const double d = std::abs(target);
    if (d > v_max * v_max / a_max) {
      // Trapezoid: reaches the rate limit; time d/v + v/a (+ one step per phase, discrete).
      EXPECT_DOUBLE_EQ(peak, v_max);
      EXPECT_NEAR(steps * kDt, d / v_max + v_max / a_max, 3 * kDt);
    } else {
      // Triangle: the peak is sqrt(a d) at most.
      EXPECT_LE(peak, std::sqrt(a_max * d) + a_max * kDt);
      EXPECT_NEAR(steps * kDt, 2 * std::sqrt(d / a_max), 3 * kDt);
    }
  }
}

TEST(GimbalBlocks, RateReferenceBrakesOntoTheLimitAhead) {
  const double v_max = 3.0 * kDeg, a_max = 1.0 * kDeg, hi = 5.0 * kDeg;
  Reference r{};
  bool braking = false;
  bool ever_braked = false;
  double prev_v = 0.0;
  for (int k = 0; k < 1500; ++k) {
    r = rate_reference_step(r, 2.0 * kDeg, -hi, hi, v_max, a_max, kDt, &braking);
    ever_braked |= braking;
    ASSERT_LE(r.angle_rad, hi * (1 + kTol));
    ASSERT_LE(std::abs(r.rate_rad_s - prev_v), a_max * kDt * (1 + 1e-9));
    prev_v = r.rate_rad_s;
  }
  EXPECT_TRUE(ever_braked);
  EXPECT_TRUE(braking);
  EXPECT_NEAR(r.angle_rad, hi, 1e-9);
  EXPECT_EQ(r.rate_rad_s, 0.0);
  // Commanding away from the limit is not cut.
  r = rate_reference_step(r, -2.0 * kDeg, -hi, hi, v_max, a_max, kDt, &braking);
  EXPECT_FALSE(braking);
  EXPECT_LT(r.rate_rad_s, 0.0);
}

// ---- EDS -------------------------------------------------------------------------------------

TEST(GimbalEds, ParsesWithTheTorqueModeObjectsAndPdos) {
  const hil::canopen::Eds eds = hil::canopen::parse_eds(eds_path());
  EXPECT_EQ(eds.device_info.nr_rx_pdo, 3u);
  EXPECT_EQ(eds.device_info.nr_tx_pdo, 4u);
  Rig r;
  const auto& od = r.node.od();
  EXPECT_TRUE(hil::canopen::check_against_eds(od, eds, kId).empty());
  EXPECT_EQ(r.node.pdo().rpdo_count(), 3u);
  EXPECT_EQ(r.node.pdo().tpdo_count(), 4u);
  using hil::canopen::Access;
  using hil::canopen::DataType;
  for (uint8_t sub = 1; sub <= 2; ++sub) {
    EXPECT_EQ(od.find(0x2003, sub)->type(), DataType::integer32);
    EXPECT_EQ(od.find(0x2003, sub)->access(), Access::rww);
    EXPECT_TRUE(od.find(0x2003, sub)->pdo_mappable());
    EXPECT_EQ(od.find(0x2104, sub)->access(), Access::ro);
    EXPECT_TRUE(od.find(0x2104, sub)->pdo_mappable());
    EXPECT_FALSE(od.find(0x2202, sub)->pdo_mappable());
    EXPECT_FALSE(od.find(0x2203, sub)->pdo_mappable());
    EXPECT_EQ(od.find(0x2203, sub)->access(), Access::rw);
    EXPECT_EQ(od.find(0x2000, sub)->high_limit(), 2.0);
  }
  EXPECT_EQ(od.get<uint32_t>(0x1402, 1), 0x400u + kId);
  EXPECT_EQ(od.get<uint8_t>(0x1402, 2), 1);
  EXPECT_EQ(od.get<uint32_t>(0x1602, 1), 0x20030120u);
  EXPECT_EQ(od.get<uint32_t>(0x1602, 2), 0x20030220u);
  EXPECT_EQ(od.get<uint32_t>(0x1803, 1), 0x480u + kId);
  EXPECT_EQ(od.get<uint8_t>(0x1803, 2), 1);
  EXPECT_EQ(od.get<uint32_t>(0x1A03, 1), 0x21040120u);
  EXPECT_EQ(od.get<uint32_t>(0x1A03, 2), 0x21040220u);
  EXPECT_EQ(od.get<uint8_t>(0x2000, 1), 0);  // position mode by default
}

// ---- Configuration ---------------------------------------------------------------------------

TEST(GimbalConfigure, WritesLimitsAndRewritesThemAfterResetNode) {
  GimbalParams p = test_params();
  p.axes[0].min_rad = -60 * kDeg;
  p.axes[0].max_rad = 60 * kDeg;
  p.axes[1].max_torque_Nm = 0.05;
  Rig r(p);
  const auto check = [&] {
    EXPECT_EQ(r.get<int32_t>(0x2200, 1), static_cast<int32_t>(std::floor(58 * kDeg * 1e6)));
    EXPECT_EQ(r.get<int32_t>(0x2200, 2), static_cast<int32_t>(std::floor(88 * kDeg * 1e6)));
    EXPECT_EQ(r.get<int32_t>(0x2201, 1), 52360);  // 3 deg/s
    EXPECT_EQ(r.get<int32_t>(0x2202, 1), 100000);
    EXPECT_EQ(r.get<int32_t>(0x2202, 2), 50000);
  };
  check();  // boot() restored the EDS defaults; on_reset wrote the configured values again
  ASSERT_EQ(r.boot_frames.size(), 1u);
  EXPECT_TRUE(FrameIs(r.boot_frames[0], 0x700 + kId, {0x00}));
  r.set<int32_t>(0x2202, 1, 1234);
  r.nmt(0x81);  // reset node
  const auto out = r.frames();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x700 + kId, {0x00}));
  check();
}

TEST(GimbalConfigure, Errors) {
  // Not attached.
  GimbalMotorModel loose(test_params(), kDt);
  EXPECT_THROW(loose.configure(), std::logic_error);
  // A value the EDS limits refuse (0x2202 is at most 10 N m).
  GimbalParams p = test_params();
  p.axes[0].max_torque_Nm = 20.0;
  GimbalMotorModel big(p, kDt);
  Node n(hil::canopen::load_object_dictionary(eds_path(), kId), NodeConfig{kId, 64}, &big);
  big.attach(n);
  try {
    big.configure();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0x2202sub1"), std::string::npos) << e.what();
  }
  // A dictionary without the model's objects.
  GimbalMotorModel other(test_params(), kDt);
  Node t(hil::canopen::test::make_test_od(kId), NodeConfig{kId, 64}, &other);
  other.attach(t);
  try {
    other.configure();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lacks 0x2000sub1"), std::string::npos) << e.what();
  }
}

TEST(GimbalConfigure, ConstructorRefusesInconsistentParams) {
  const auto refuses = [](GimbalParams p, double dt, const char* what) {
    try {
      GimbalMotorModel m(p, dt);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  GimbalParams p = test_params();
  EXPECT_NO_THROW(GimbalMotorModel(p, kDt));
  p.axis_count = 3;
  refuses(p, kDt, "axis_count");
  p = test_params();
  refuses(p, 0.0, "control period");
  p.servo_bandwidth_rad_s = 30.0;  // 30 x 0.02 = 0.6
  refuses(p, kDt, "servo_bandwidth_rad_s");
  p = test_params();
  p.hard_stop_bandwidth_rad_s = 26.0;
  refuses(p, kDt, "hard_stop_bandwidth_rad_s");
  p = test_params();
  p.axes[1].min_rad = 0.01;
  refuses(p, kDt, "axis 2: hard stops");
  p = test_params();
  p.axes[0].max_torque_Nm = std::numeric_limits<double>::infinity();
  refuses(p, kDt, "axis 1: max_torque_Nm");
}

// ---- Params file -----------------------------------------------------------------------------

std::string yaml_text() {
  std::ifstream in(source_path("config/devices/gimbal_motor.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

GimbalParams load_text(const std::string& text) {
  YAML::Node root = YAML::Load(text);
  return load_gimbal_params(hil::config::YamlReader(root["model"], "gimbal.yaml", "model"));
}

std::string load_error(const std::string& text) {
  try {
    (void)load_text(text);
  } catch (const hil::config::ConfigError& e) {
    return e.what();
  }
  return "no error";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(GimbalParamsFile, LoadsTheDeviceFile) {
  const auto root =
      hil::config::YamlReader::load_file(source_path("config/devices/gimbal_motor.yaml"));
  const GimbalParams p = load_gimbal_params(root.at("model"));
  EXPECT_DOUBLE_EQ(p.step_rad, 0.018 * kDeg);
  EXPECT_DOUBLE_EQ(p.backlash_rad, 0.01 * kDeg);
  EXPECT_EQ(p.encoder_bits, 19u);
  EXPECT_DOUBLE_EQ(p.encoder_lsb_rad(), kLsb);
  EXPECT_DOUBLE_EQ(p.output_torque_constant(), 6.0);
  EXPECT_DOUBLE_EQ(p.rate_limit_rad_s, 3.0 * kDeg);
  EXPECT_DOUBLE_EQ(p.axes[1].max_torque_Nm, 0.1);
  EXPECT_DOUBLE_EQ(p.axes[0].max_rad, 90 * kDeg);
  EXPECT_DOUBLE_EQ(p.axes[0].min_rad, -90 * kDeg);
  EXPECT_DOUBLE_EQ(p.soft_limit_margin_rad, 2 * kDeg);
  // Usable at the scenarios' SYNC rate, and its configured values fit the EDS.
  GimbalParams q = p;
  q.axis_count = 2;
  Rig r(q);
  EXPECT_EQ(r.get<int32_t>(0x2200, 1), 1535889);  // = the EDS default (88 deg)
}

TEST(GimbalParamsFile, ErrorsNameFileLineAndKey) {
  const std::string good = yaml_text();
  EXPECT_NO_THROW((void)load_text(good));
  std::string e = load_error(replaced(good, "  step_deg: 0.018", "  steps_deg: 0.018"));
  EXPECT_NE(e.find("gimbal.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("key 'model.steps_deg': unknown key"), std::string::npos) << e;
  e = load_error(replaced(good, "gear_efficiency: 0.6", "gear_efficiency: 1.5"));
  EXPECT_NE(e.find("key 'model.gear_efficiency': must be in (0, 1], got 1.5"), std::string::npos)
      << e;
  // The line of the offending value.
  const std::string bad = replaced(good, "gear_efficiency: 0.6", "gear_efficiency: 1.5");
  int line = 1;
  for (std::size_t i = 0; i < bad.find("gear_efficiency: 1.5"); ++i) line += bad[i] == '\n';
  EXPECT_NE(e.find("gimbal.yaml:" + std::to_string(line) + ":"), std::string::npos) << e;
  e = load_error(replaced(good, "encoder_bits: 19", "encoder_bits: 30"));
  EXPECT_NE(e.find("key 'model.encoder_bits': must be an integer in [8, 24], got 30"),
            std::string::npos)
      << e;
  e = load_error(replaced(good, "  hard_stop_damping: 0.7\n", ""));
  EXPECT_NE(e.find("missing required key 'model.hard_stop_damping'"), std::string::npos) << e;
  e = load_error(replaced(good, "soft_limit_margin_deg: 2.0", "soft_limit_margin_deg: 90"));
  EXPECT_NE(e.find("key 'model.soft_limit_margin_deg': must be in [0, 90)"), std::string::npos)
      << e;
  e = load_error(replaced(good, "max_torque_Nm: 0.1", "max_torque_Nm: fast"));
  EXPECT_NE(e.find("model.max_torque_Nm"), std::string::npos) << e;
}

// ---- Torque mode -----------------------------------------------------------------------------

TEST(GimbalTorqueMode, ClipsAtMaxTorqueAndIsCleanBelowIt) {
  Rig r;
  r.start();
  r.set<uint8_t>(0x2000, 1, 2);
  r.set<uint8_t>(0x2000, 2, 2);
  r.set<int32_t>(0x2003, 1, 50000);
  r.set<int32_t>(0x2003, 2, -250000);
  r.model.set_joint_state(0, 0.1, 0.0);
  r.model.set_joint_state(1, -0.2, 0.0);
  r.sync();
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(0), 0.05);
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(1), -0.1);
  EXPECT_EQ(r.get<int32_t>(0x2104, 1), 50000);
  EXPECT_EQ(r.get<int32_t>(0x2104, 2), -100000);
  EXPECT_EQ(r.get<int16_t>(0x2103, 1), 8);    // 0.05 / 6 A = 8.3 mA
  EXPECT_EQ(r.get<int16_t>(0x2103, 2), -17);  // -16.7 mA
  EXPECT_NEAR(r.model.current_A(0), 0.05 / 6.0, 1e-15);
  EXPECT_EQ(r.model.counters().torque_limited, 1u);
  // 0x2202 lowered by the gateway: clips there; raised above the motor rating: the rating.
  r.set<int32_t>(0x2202, 1, 20000);
  r.sync();
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(0), 0.02);
  r.set<int32_t>(0x2202, 2, 1000000);
  r.sync();
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(1), -0.1);
  // Clean path: a torque-commanded slew below the rate limit gets exactly its command, every
  // SYNC (no servo, no backlash, no quantisation in between).
  r.set<int32_t>(0x2202, 1, 100000);
  Joint j[2] = {{1.3, 0.0, 0.0}, {0.7, 0.0, 0.0}};
  for (int k = 0; k < 1500; ++k) {
    const double t = k * kDt;
    // Rate amplitudes c / (J w): 0.004 / (1.3 x 0.2) x 2 = 0.031, 0.005 / (0.7 x 0.3) = 0.024
    // rad/s: below the 0.052 rad/s limit, like the gou_li slews (2 deg/s).
    const int32_t c0 = static_cast<int32_t>(std::lround(4000.0 * std::sin(0.2 * t)));
    const int32_t c1 = static_cast<int32_t>(std::lround(-5000.0 * std::cos(0.3 * t)));
    r.set<int32_t>(0x2003, 1, c0);
    r.set<int32_t>(0x2003, 2, c1);
    r.sync(j, 2);
    ASSERT_EQ(r.model.joint_torque_Nm(0), c0 * 1e-6) << k;
    ASSERT_EQ(r.model.joint_torque_Nm(1), c1 * 1e-6) << k;
    ASSERT_LT(std::abs(j[0].omega), 3.0 * kDeg);
    ASSERT_LT(std::abs(j[1].omega), 3.0 * kDeg);
  }
  EXPECT_EQ(r.model.counters().rate_cut, 0u);
}

TEST(GimbalTorqueMode, NoTorqueDrivingFurtherPastTheRateLimit) {
  Rig r;
  r.start();
  r.set<uint8_t>(0x2000, 1, 2);
  r.set<int32_t>(0x2003, 1, 50000);
  const double w_lim = 3.0 * kDeg;
  const double dtheta = 1.2 * w_lim * kDt;  // measured rate 1.2 x the limit
  double theta = 0.0;
  r.model.set_joint_state(0, theta, 1.2 * w_lim);
  r.sync();
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(0), 0.05);  // first reading: rate 0
  theta += dtheta;
  r.model.set_joint_state(0, theta, 1.2 * w_lim);
  r.sync();
  EXPECT_NEAR(r.model.measured_rate_rad_s(0), 1.2 * w_lim, kLsb / kDt);
  EXPECT_EQ(r.model.joint_torque_Nm(0), 0.0);
  EXPECT_EQ(r.model.counters().rate_cut, 1u);
  // Braking torque passes.
  r.set<int32_t>(0x2003, 1, -50000);
  theta += dtheta;
  r.model.set_joint_state(0, theta, 1.2 * w_lim);
  r.sync();
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(0), -0.05);
  // Just below the limit: passes.
  r.set<int32_t>(0x2003, 1, 50000);
  theta += 0.9 * w_lim * kDt;
  r.model.set_joint_state(0, theta, 0.9 * w_lim);
  r.sync();
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(0), 0.05);
  EXPECT_EQ(r.model.counters().rate_cut, 1u);
}

// ---- Position and rate modes -----------------------------------------------------------------

TEST(GimbalPositionMode, ProfileRespectsLimitsAndTheLoopSettlesOnTheCommand) {
  Rig r;
  r.start();
  const double target = 10.0 * kDeg;
  r.set<int32_t>(0x2001, 1, urad(target));
  r.set<int32_t>(0x2001, 2, urad(-4.0 * kDeg));
  Joint j[2] = {{1.3, 0.0, 0.0}, {0.7, 0.0, 0.0}};    // J_est = 1: both mismatched
  const double v_max = 52360e-6, a_max = 1.0 * kDeg;  // 0x2201 as configured
  double prev_v = 0.0, peak_v = 0.0, peak_joint = 0.0;
  for (int k = 0; k < 750; ++k) {
    r.sync(j, 2);
    const Reference ref = r.model.reference(0);
    ASSERT_LE(std::abs(ref.rate_rad_s), v_max * (1 + kTol)) << k;
    ASSERT_LE(std::abs(ref.rate_rad_s - prev_v), a_max * kDt * (1 + 1e-9)) << k;
    prev_v = ref.rate_rad_s;
    peak_v = std::max(peak_v, std::abs(ref.rate_rad_s));
    peak_joint = std::max(peak_joint, std::abs(j[0].omega));
    ASSERT_LE(std::abs(r.model.motor_torque_Nm(0)), 0.1 + kTol);
  }
  EXPECT_DOUBLE_EQ(peak_v, v_max);
  // The joint follows the profile; with J 30 % above the gain inertia the loop is a little
  // under-damped and overshoots the cruise rate by ~5 %.
  EXPECT_LT(peak_joint, 1.10 * v_max);
  EXPECT_EQ(r.model.reference(0).angle_rad, urad(target) * 1e-6);
  // 15 s: settled within a few encoder counts, in position.
  EXPECT_NEAR(j[0].theta, urad(target) * 1e-6, 3 * kLsb);
  EXPECT_NEAR(j[1].theta, urad(-4.0 * kDeg) * 1e-6, 3 * kLsb);
  EXPECT_EQ(r.get<uint16_t>(0x2102, 1), status::kReady | status::kInPosition | status::kHomed);
  EXPECT_EQ(r.model.counters().position_limited, 0u);
  // A new command: no longer in position while moving.
  r.set<int32_t>(0x2001, 1, urad(9.0 * kDeg));
  r.sync(j, 2);
  EXPECT_EQ(r.get<uint16_t>(0x2102, 1) & status::kInPosition, 0);
}

TEST(GimbalPositionMode, SoftLimitClipsTheCommandAndSetsBit2) {
  Rig r;
  r.start();
  // 0x2200 sub1 = 5 deg by SDO.
  const auto v = le32(urad(5.0 * kDeg));
  (void)r.push(F(0x600 + kId, {0x23, 0x00, 0x22, 0x01, v[0], v[1], v[2], v[3]}));
  auto out = r.frames();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x580 + kId, {0x60, 0x00, 0x22, 0x01, 0, 0, 0, 0}));
  r.set<int32_t>(0x2001, 1, urad(20.0 * kDeg));
  Joint j[2] = {{1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}};
  for (int k = 0; k < 600; ++k) r.sync(j, 2);
  EXPECT_EQ(r.model.reference(0).angle_rad, urad(5.0 * kDeg) * 1e-6);
  EXPECT_NEAR(j[0].theta, urad(5.0 * kDeg) * 1e-6, 3 * kLsb);
  EXPECT_NE(r.get<uint16_t>(0x2102, 1) & status::kAtLimit, 0);
  EXPECT_EQ(r.get<uint16_t>(0x2102, 1) & status::kInPosition, 0);  // not at the command
  EXPECT_GT(r.model.counters().position_limited, 0u);
  r.set<int32_t>(0x2001, 1, urad(4.0 * kDeg));
  r.sync(j, 2);
  EXPECT_EQ(r.get<uint16_t>(0x2102, 1) & status::kAtLimit, 0);
}

TEST(GimbalRateMode, FollowsTheRateAndBrakesAtTheSoftLimit) {
  Rig r;
  r.start();
  r.set<uint8_t>(0x2000, 1, 1);
  const double hi = 10.0 * kDeg;
  r.set<int32_t>(0x2200, 1, urad(hi));
  r.set<int32_t>(0x2002, 1, urad(2.0 * kDeg));
  Joint j[2] = {{1.2, 0.0, 0.0}, {1.0, 0.0, 0.0}};
  // 4 s: 2 s ramp (2 deg) and 2 s cruise; braking for the limit starts at 8 deg (t = 5 s).
  for (int k = 0; k < 200; ++k) r.sync(j, 2);
  EXPECT_DOUBLE_EQ(r.model.reference(0).rate_rad_s, urad(2.0 * kDeg) * 1e-6);
  EXPECT_NEAR(j[0].omega, 2.0 * kDeg, 0.05 * kDeg);
  EXPECT_EQ(r.get<uint16_t>(0x2102, 1) & status::kAtLimit, 0);
  bool braked = false;
  for (int k = 0; k < 400; ++k) {
    r.sync(j, 2);
    braked |= (r.get<uint16_t>(0x2102, 1) & status::kAtLimit) != 0;
    ASSERT_LE(r.model.reference(0).angle_rad, urad(hi) * 1e-6 * (1 + kTol));
  }
  EXPECT_TRUE(braked);
  EXPECT_EQ(r.model.reference(0).rate_rad_s, 0.0);
  EXPECT_NEAR(j[0].theta, urad(hi) * 1e-6, 3 * kLsb);
  // Rate command beyond the rate limit: the reference holds the limit.
  r.set<int32_t>(0x2002, 1, -174533);
  for (int k = 0; k < 160; ++k) r.sync(j, 2);  // 3 s ramp, not yet braking for -10 deg
  EXPECT_DOUBLE_EQ(r.model.reference(0).rate_rad_s, -52360 * 1e-6);
}

TEST(GimbalPositionMode, StepperQuantisesTheReference) {
  GimbalParams p = test_params();
  const double step = 0.018 * kDeg;
  p.step_rad = step;
  Rig r(p);
  r.start();
  r.set<int32_t>(0x2001, 1, urad(0.1 * kDeg));  // between steps 5 (0.09) and 6 (0.108)
  Joint j[2] = {{1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}};
  for (int k = 0; k < 300; ++k) {
    r.sync(j, 2);
    const double y = r.model.output_target_rad(0);
    ASSERT_NEAR(y / step, std::round(y / step), 1e-9) << "target off the step grid at " << k;
  }
  EXPECT_DOUBLE_EQ(r.model.output_target_rad(0), 6 * step);
  EXPECT_NEAR(j[0].theta, 6 * step, 3 * kLsb);
  EXPECT_NE(r.get<uint16_t>(0x2102, 1) & status::kInPosition, 0);  // 0.008 deg < window
}

TEST(GimbalPositionMode, BacklashReversalShowsTheDeadBand) {
  GimbalParams p = test_params();
  const double b = 0.2 * kDeg;
  p.backlash_rad = b;
  p.in_position_window_rad = 0.15 * kDeg;
  Rig r(p);
  r.start();
  Joint j[2] = {{1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}};
  const auto settle = [&](double cmd) {
    r.set<int32_t>(0x2001, 1, urad(cmd));
    for (int k = 0; k < 400; ++k) r.sync(j, 2);
  };
  settle(2.0 * kDeg);  // approached from below: b/2 short
  const double from_below = j[0].theta;
  EXPECT_NEAR(from_below, urad(2.0 * kDeg) * 1e-6 - b / 2, 3 * kLsb);
  const double enc_before = r.model.encoder_angle_rad(0);
  settle(1.85 * kDeg);  // reversal by 0.15 deg < b: the output does not move
  EXPECT_NEAR(r.model.encoder_angle_rad(0), enc_before, 2 * kLsb);
  EXPECT_NEAR(j[0].theta, from_below, 3 * kLsb);
  settle(1.0 * kDeg);  // approached from above: b/2 beyond
  EXPECT_NEAR(j[0].theta, urad(1.0 * kDeg) * 1e-6 + b / 2, 3 * kLsb);
  settle(2.0 * kDeg);  // the same command from the other side: b apart... from below again
  EXPECT_NEAR(j[0].theta, from_below, 3 * kLsb);
  // Backlash growth (0x2204) widens the band at run time.
  r.set<int32_t>(0x2204, 1, urad(0.2 * kDeg));
  settle(1.0 * kDeg);
  EXPECT_NEAR(j[0].theta, urad(1.0 * kDeg) * 1e-6 + b, 3 * kLsb);
}

TEST(GimbalEncoder, QuantisedReadingAndDifferencedRate) {
  GimbalParams p = test_params();
  p.axes[0].min_rad = -kPi - 0.1;  // travel beyond one turn, to see the encoder wrap
  p.axes[0].max_rad = kPi + 0.1;
  Rig r(p);
  r.start();
  r.set<uint8_t>(0x2000, 1, 2);  // torque mode, no torque: only the encoder matters
  const int n = 41234;
  r.model.set_joint_state(0, (n + 0.1) * kLsb, 0.0);
  r.sync();
  EXPECT_EQ(r.get<int32_t>(0x2100, 1), urad(n * kLsb));
  EXPECT_EQ(r.get<int32_t>(0x2101, 1), 0);
  r.model.set_joint_state(0, (n + 0.45) * kLsb, 0.0);  // same count
  r.sync();
  EXPECT_EQ(r.get<int32_t>(0x2100, 1), urad(n * kLsb));
  EXPECT_EQ(r.get<int32_t>(0x2101, 1), 0);
  r.model.set_joint_state(0, (n + 5.3) * kLsb, 0.0);
  r.sync();
  EXPECT_EQ(r.get<int32_t>(0x2100, 1), urad((n + 5) * kLsb));
  EXPECT_EQ(r.get<int32_t>(0x2101, 1), urad(5 * kLsb / kDt));
  EXPECT_DOUBLE_EQ(r.model.encoder_angle_rad(0), encoder_truth((n + 5.3) * kLsb));
  // Across the +-pi seam the difference is wrapped: +3 counts, not -2^19 + 3.
  r.model.set_joint_state(0, kPi - 1.2 * kLsb, 0.0);
  r.sync();
  r.model.set_joint_state(0, kPi + 1.8 * kLsb, 0.0);
  r.sync();
  EXPECT_EQ(r.get<int32_t>(0x2101, 1), urad(3 * kLsb / kDt));
  EXPECT_EQ(r.get<int32_t>(0x2100, 1), urad((-262144 + 2) * kLsb));
  // Encoder glitch (0x2203 bit1): the reading freezes, the rate reads 0, no EMCY.
  r.frames();
  r.set<uint8_t>(0x2203, 1, fault::kEncoderGlitch);
  r.model.set_joint_state(0, 0.3, 0.0);
  r.sync();
  EXPECT_EQ(r.get<int32_t>(0x2100, 1), urad((-262144 + 2) * kLsb));
  EXPECT_EQ(r.get<int32_t>(0x2101, 1), 0);
  EXPECT_TRUE(r.frames_with(0x080 + kId).empty());
  EXPECT_EQ(r.model.counters().encoder_glitched, 1u);
  r.set<uint8_t>(0x2203, 1, 0);
  r.sync();
  EXPECT_EQ(r.get<int32_t>(0x2100, 1), urad(encoder_truth(0.3)));
}

// ---- Hard stops, faults, stopped -------------------------------------------------------------

TEST(GimbalHardStop, SpringDamperPushesBackAndEmcyRaisesAndClears) {
  Rig r;
  r.start();
  r.set<uint8_t>(0x2000, 1, 2);
  r.set<uint8_t>(0x2000, 2, 2);  // torque mode, zero commands: only the stop acts
  r.frames();
  const double up = kPi / 2 + 0.01;
  r.model.set_joint_state(0, up, 0.02);
  r.model.set_joint_state(1, 0.0, 0.0);
  r.sync();
  // -J (w_s^2 p + 2 zeta_s w_s omega) = -(100 x 0.01 + 14 x 0.02)
  EXPECT_NEAR(r.model.joint_torque_Nm(0), -1.28, 1e-12);
  EXPECT_EQ(r.model.motor_torque_Nm(0), 0.0);
  EXPECT_NE(r.get<uint16_t>(0x2102, 1) & status::kAtLimit, 0);
  const auto mrad = static_cast<uint16_t>(std::lround(encoder_truth(up) * 1e3));
  auto emcy = r.frames_with(0x080 + kId);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_TRUE(FrameIs(emcy[0], 0x080 + kId,
                      {0x10, 0xFF, 0x81, 0x01, 0x01, 0x01, static_cast<uint8_t>(mrad & 0xFF),
                       static_cast<uint8_t>(mrad >> 8)}));
  EXPECT_EQ(r.node.od().get<uint8_t>(0x1001, 0), 0x81);
  // Moving back out of the stop quickly: the stop does not pull.
  r.model.set_joint_state(0, up, -0.2);
  r.sync();
  EXPECT_EQ(r.model.joint_torque_Nm(0), 0.0);
  EXPECT_TRUE(r.frames_with(0x080 + kId).empty());  // still active: no new frame
  // Axis 2 at its lower stop as well: the EMCY is sent again with both in the mask.
  const double down = -kPi / 2 - 0.02;
  r.model.set_joint_state(1, down, 0.0);
  r.sync();
  EXPECT_NEAR(r.model.joint_torque_Nm(1), 2.0, 1e-12);
  const auto mrad2 =
      static_cast<uint16_t>(static_cast<int16_t>(std::lround(encoder_truth(down) * 1e3)));
  emcy = r.frames_with(0x080 + kId);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_TRUE(FrameIs(emcy[0], 0x080 + kId,
                      {0x10, 0xFF, 0x81, 0x02, 0x03, 0x02, static_cast<uint8_t>(mrad2 & 0xFF),
                       static_cast<uint8_t>(mrad2 >> 8)}));
  // Axis 1 back inside: axis 2 still at its stop, no reset yet.
  r.model.set_joint_state(0, kPi / 2 - 0.01, 0.0);
  r.sync();
  EXPECT_EQ(r.model.joint_torque_Nm(0), 0.0);
  EXPECT_EQ(r.get<uint16_t>(0x2102, 1) & status::kAtLimit, 0);
  EXPECT_TRUE(r.frames_with(0x080 + kId).empty());
  // Both inside: error reset.
  r.model.set_joint_state(1, -kPi / 2 + 0.01, 0.0);
  r.sync();
  emcy = r.frames_with(0x080 + kId);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_TRUE(FrameIs(emcy[0], 0x080 + kId, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(r.node.od().get<uint8_t>(0x1001, 0), 0);
  EXPECT_EQ(r.model.counters().emcy_raised, 2u);
  EXPECT_EQ(r.model.counters().emcy_cleared, 1u);
  EXPECT_EQ(r.model.counters().at_hard_stop, 5u);  // axis-periods: 1, 1, 2, 1
}

TEST(GimbalHardStop, ATorqueIntoTheStopIsHeldThere) {
  Rig r;
  r.start();
  r.set<uint8_t>(0x2000, 1, 2);
  r.set<int32_t>(0x2003, 1, 100000);  // full torque toward the upper stop
  Joint j[2] = {{1.0, kPi / 2 - 0.01, 0.0}, {1.0, 0.0, 0.0}};
  double max_theta = 0.0;
  for (int k = 0; k < 2000; ++k) {
    r.sync(j, 2);
    max_theta = std::max(max_theta, j[0].theta);
  }
  // Static penetration tau / (J w_s^2) = 0.1 / 100 = 1 mrad; the approach overshoots a little.
  EXPECT_NEAR(j[0].theta, kPi / 2 + 0.001, 1e-4);
  EXPECT_LT(max_theta, kPi / 2 + 0.01);
  EXPECT_LT(std::abs(j[0].omega), 1e-4);
  EXPECT_LE(std::abs(j[0].omega), 3.0 * kDeg);
}

TEST(GimbalFaults, JammedAxisHoldsItsAngleAndRaisesEmcy5000) {
  Rig r;
  r.start();
  Joint j[2] = {{1.3, 0.05, 0.0}, {1.0, 0.0, 0.0}};
  r.set<int32_t>(0x2001, 1, urad(0.05));
  for (int k = 0; k < 50; ++k) r.sync(j, 2);
  r.frames();
  // Fault injection by SDO: 0x2203 sub1 = 1 (expedited, 1 byte).
  (void)r.push(F(0x600 + kId, {0x2F, 0x03, 0x22, 0x01, 0x01, 0, 0, 0}));
  auto out = r.frames();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x580 + kId, {0x60, 0x03, 0x22, 0x01, 0, 0, 0, 0}));
  // The command moves on; an external torque pushes the joint: the seized gear holds.
  r.set<int32_t>(0x2001, 1, urad(0.5));
  const double jam_angle = j[0].theta;
  r.model.set_joint_state(0, j[0].theta, j[0].omega);
  r.sync();
  const auto mrad = static_cast<uint16_t>(std::lround(encoder_truth(jam_angle) * 1e3));
  auto emcy = r.frames_with(0x080 + kId);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_TRUE(FrameIs(emcy[0], 0x080 + kId,
                      {0x00, 0x50, 0x01, 0x01, 0x01, 0x00, static_cast<uint8_t>(mrad & 0xFF),
                       static_cast<uint8_t>(mrad >> 8)}));
  EXPECT_EQ(r.get<uint16_t>(0x2102, 1), status::kFault | status::kHomed);  // not ready
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    for (std::size_t a = 0; a < 2; ++a) r.model.set_joint_state(a, j[a].theta, j[a].omega);
    r.sync();
    j[0].advance(r.model.joint_torque_Nm(0) + 0.05, kDt);  // 0.05 N m disturbance
    j[1].advance(r.model.joint_torque_Nm(1), kDt);
    worst = std::max(worst, std::abs(j[0].theta - jam_angle));
  }
  // Held to about disturbance / (J w_s^2) = 0.05 / 100 (the motor torque never reaches it).
  EXPECT_LT(worst, 1.5 * 0.05 / 100.0);
  EXPECT_NEAR(j[0].theta - jam_angle, 0.05 / 100.0, 1e-4);
  EXPECT_DOUBLE_EQ(std::abs(r.model.motor_torque_Nm(0)), 0.1);  // servo saturated, stalled
  EXPECT_NE(r.get<int16_t>(0x2103, 1), 0);
  EXPECT_EQ(r.model.counters().jammed, 501u);
  // Released: error reset, the axis moves again.
  r.set<uint8_t>(0x2203, 1, 0);
  r.frames();
  r.sync(j, 2);
  emcy = r.frames_with(0x080 + kId);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_TRUE(FrameIs(emcy[0], 0x080 + kId, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_NE(r.get<uint16_t>(0x2102, 1) & status::kReady, 0);
}

// A jam the drive does not notice (0x2203 bits 0 and 2): the gear holds as before, but no EMCY,
// no fault bit, and the drive still says ready; its encoder shows the axis standing still.
TEST(GimbalFaults, AnUnflaggedJamHoldsTheAxisAndRaisesNothing) {
  Rig r;
  r.start();
  Joint j[2] = {{1.3, 0.05, 0.0}, {1.0, 0.0, 0.0}};
  r.set<int32_t>(0x2001, 1, urad(0.05));
  for (int k = 0; k < 50; ++k) r.sync(j, 2);
  r.frames();
  (void)r.push(F(0x600 + kId, {0x2F, 0x03, 0x22, 0x01, 0x05, 0, 0, 0}));
  auto out = r.frames();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x580 + kId, {0x60, 0x03, 0x22, 0x01, 0, 0, 0, 0}));  // accepted
  r.set<int32_t>(0x2001, 1, urad(0.5));
  const double jam_angle = j[0].theta;
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    r.sync(j, 2);
    worst = std::max(worst, std::abs(j[0].theta - jam_angle));
  }
  EXPECT_LT(worst, 1e-3);  // held, while the command asks for 0.45 rad more
  EXPECT_TRUE(r.frames_with(0x080 + kId).empty());  // no EMCY
  const auto st = r.get<uint16_t>(0x2102, 1);
  EXPECT_EQ(st & status::kFault, 0);
  EXPECT_NE(st & status::kReady, 0);
  EXPECT_EQ(r.model.counters().jammed, 200u);
  r.frames();
  (void)r.push(F(0x600 + kId, {0x2F, 0x03, 0x22, 0x01, 0x08, 0, 0, 0}));  // beyond 0..7
  out = r.frames();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].data[0], 0x80);  // SDO abort
}

TEST(GimbalStopped, NoMotorTorqueButTheStopStillActs) {
  Rig r;
  r.start();
  r.set<uint8_t>(0x2000, 1, 2);
  r.set<int32_t>(0x2003, 1, 80000);
  r.model.set_joint_state(0, 0.2, 0.0);
  r.sync();
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(0), 0.08);
  r.nmt(0x02);  // NMT stop
  ASSERT_EQ(r.node.state(), NmtState::stopped);
  r.frames();
  r.model.set_joint_state(0, 0.2, 0.0);
  r.sync();
  EXPECT_FALSE(r.model.synced());
  EXPECT_EQ(r.model.joint_torque_Nm(0), 0.0);
  EXPECT_EQ(r.model.motor_torque_Nm(0), 0.0);
  EXPECT_EQ(r.get<int16_t>(0x2103, 1), 0);
  EXPECT_EQ(r.get<uint16_t>(0x2102, 1), status::kHomed);  // not ready
  EXPECT_EQ(r.model.counters().stopped_steps, 1u);
  // At the stop: the mechanism reacts; the EMCY goes to the history only (no frame stopped).
  r.model.set_joint_state(0, kPi / 2 + 0.005, 0.0);
  r.sync();
  EXPECT_NEAR(r.model.joint_torque_Nm(0), -0.5, 1e-12);
  EXPECT_TRUE(r.frames().empty());
  EXPECT_EQ(r.node.od().get<uint32_t>(0x1003, 1), 0xFF10u);
  // Started again: the torque command applies again.
  r.start();
  r.model.set_joint_state(0, 0.2, 0.0);
  r.sync();
  EXPECT_TRUE(r.model.synced());
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(0), 0.08);
  // Position mode after a stop starts from where the output is (bumpless).
  r.set<uint8_t>(0x2000, 1, 0);
  r.set<int32_t>(0x2001, 1, urad(0.2));
  r.nmt(0x02);
  r.model.set_joint_state(0, 0.3, 0.0);
  r.sync();
  r.start();
  r.sync();
  EXPECT_NEAR(r.model.reference(0).angle_rad, encoder_truth(0.3), 1e-3);
}

TEST(GimbalAxes, OneAxisDeviceLeavesAxis2Alone) {
  GimbalParams p = test_params();
  p.axis_count = 1;
  Rig r(p);
  r.start();
  r.set<uint8_t>(0x2000, 2, 2);
  r.set<int32_t>(0x2003, 2, 50000);
  r.model.set_joint_state(1, 0.4, 0.1);  // ignored
  r.model.set_joint_state(0, 0.1, 0.0);
  r.sync();
  EXPECT_EQ(r.model.joint_torque_Nm(1), 0.0);
  EXPECT_EQ(r.get<int32_t>(0x2100, 2), 0);
  EXPECT_EQ(r.get<uint16_t>(0x2102, 2), 0);
  EXPECT_EQ(r.get<int32_t>(0x2104, 2), 0);
  EXPECT_EQ(r.get<int32_t>(0x2100, 1), urad(encoder_truth(0.1)));
  r.model.set_joint_state(0, std::nan(""), 0.0);
  EXPECT_EQ(r.model.counters().bad_inputs, 1u);
}

// ---- Frame trace through the node ------------------------------------------------------------

TEST(GimbalFrames, TorqueModeTraceFromTheRealEds) {
  Rig r;
  ASSERT_EQ(r.boot_frames.size(), 1u);
  EXPECT_TRUE(FrameIs(r.boot_frames[0], 0x700 + kId, {0x00}));
  EXPECT_EQ(r.node.state(), NmtState::pre_operational);
  // The gateway sets torque mode by SDO in pre-operational.
  for (uint8_t sub = 1; sub <= 2; ++sub) {
    (void)r.push(F(0x600 + kId, {0x2F, 0x00, 0x20, sub, 0x02, 0, 0, 0}));
    const auto out = r.frames();
    ASSERT_EQ(out.size(), 1u);
    EXPECT_TRUE(FrameIs(out[0], 0x580 + kId, {0x60, 0x00, 0x20, sub, 0, 0, 0, 0}));
  }
  EXPECT_EQ(r.get<uint8_t>(0x2000, 2), 2);
  // Mode 3 does not exist: value range abort.
  (void)r.push(F(0x600 + kId, {0x2F, 0x00, 0x20, 0x01, 0x03, 0, 0, 0}));
  auto out = r.frames();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x580 + kId, {0x80, 0x00, 0x20, 0x01, 0x30, 0x00, 0x09, 0x06}));
  // NMT start.
  (void)r.push(F(0x000, {0x01, kId}));
  EXPECT_EQ(r.node.state(), NmtState::operational);
  EXPECT_TRUE(r.frames().empty());
  // RPDO3: 0.05 N m, -0.25 N m (clipped to -0.1).
  (void)r.push(pair_frame(0x400 + kId, 50000, -250000));
  EXPECT_TRUE(r.frames().empty());
  const double th0 = 0.1, th1 = -0.2;
  r.model.set_joint_state(0, th0, 0.0);
  r.model.set_joint_state(1, th1, 0.0);
  r.sync();
  EXPECT_TRUE(r.model.synced());
  out = r.frames();
  ASSERT_EQ(out.size(), 3u);
  const auto enc = [](double th) { return urad(encoder_truth(th)); };
  const auto e0 = le32(enc(th0));
  const auto e1 = le32(enc(th1));
  EXPECT_TRUE(
      FrameIs(out[0], 0x180 + kId, {e0[0], e0[1], e0[2], e0[3], e1[0], e1[1], e1[2], e1[3]}));
  EXPECT_TRUE(FrameIs(out[1], 0x280 + kId, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(out[2], 0x480 + kId, {0x50, 0xC3, 0x00, 0x00, 0x60, 0x79, 0xFE, 0xFF}));
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(0), 0.05);
  EXPECT_DOUBLE_EQ(r.model.joint_torque_Nm(1), -0.1);
  // Next SYNCs: the joints moved 20 counts / -7 counts; TPDO3 (status, current) on the 10th.
  int tpdo3_at = -1;
  for (int k = 2; k <= 10; ++k) {
    const double a0 = th0 + (k - 1) * 20 * kLsb, a1 = th1 - (k - 1) * 7 * kLsb;
    r.model.set_joint_state(0, a0, 0.0);
    r.model.set_joint_state(1, a1, 0.0);
    r.sync();
    out = r.frames();
    for (const can_frame& f : out) {
      if (f.can_id == 0x380u + kId) {
        tpdo3_at = k;
        // status: ready | homed; current 8 mA, -17 mA
        EXPECT_TRUE(FrameIs(f, 0x380 + kId, {0x11, 0x00, 0x11, 0x00, 0x08, 0x00, 0xEF, 0xFF}));
      }
      if (f.can_id == 0x280u + kId) {
        const int32_t r0 =
            urad((std::round(a0 / kLsb) - std::round((a0 - 20 * kLsb) / kLsb)) * kLsb / kDt);
        const int32_t r1 =
            urad((std::round(a1 / kLsb) - std::round((a1 + 7 * kLsb) / kLsb)) * kLsb / kDt);
        const auto x = le32(r0);
        const auto y = le32(r1);
        EXPECT_TRUE(FrameIs(f, 0x280 + kId, {x[0], x[1], x[2], x[3], y[0], y[1], y[2], y[3]})) << k;
      }
    }
  }
  EXPECT_EQ(tpdo3_at, 10);
  // Applied torque stays until a new RPDO3 changes it.
  (void)r.push(pair_frame(0x400 + kId, -1, 99999));
  r.sync();
  out = r.frames_with(0x480 + kId);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x480 + kId, {0xFF, 0xFF, 0xFF, 0xFF, 0x9F, 0x86, 0x01, 0x00}));
}

// ---- Real time -------------------------------------------------------------------------------

TEST(GimbalRealTime, NoAllocationInStepOverManySyncs) {
  GimbalParams p = test_params();
  p.step_rad = 0.018 * kDeg;
  p.backlash_rad = 0.01 * kDeg;
  Rig r(p);
  r.start();
  Joint j[2] = {{1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}};
  can_frame f{};
  const long before = hil::test::allocations();
  for (int k = 0; k < 3000; ++k) {
    const auto mode = static_cast<uint8_t>((k / 250) % 3);
    if (k % 250 == 0) {
      (void)r.push(F(0x600 + kId, {0x2F, 0x00, 0x20, 0x01, mode, 0, 0, 0}));
      (void)r.push(F(0x600 + kId, {0x2F, 0x00, 0x20, 0x02, mode, 0, 0, 0}));
    }
    if (k % 400 == 100) (void)r.push(F(0x600 + kId, {0x2F, 0x03, 0x22, 0x01, 0x01, 0, 0, 0}));
    if (k % 400 == 200) (void)r.push(F(0x600 + kId, {0x2F, 0x03, 0x22, 0x01, 0x00, 0, 0, 0}));
    (void)r.push(pair_frame(0x200 + kId, (k % 2 ? 1 : -1) * 1000000, 300000));
    (void)r.push(pair_frame(0x300 + kId, 50000, -50000));
    (void)r.push(pair_frame(0x400 + kId, 80000, -120000));
    // Every 500th SYNC one axis is thrown against its stop (EMCY raise and clear).
    if (k % 500 == 0) j[1].theta = -kPi / 2 - 0.01;
    if (k % 700 == 0) r.nmt(0x02);
    if (k % 700 == 3) r.nmt(0x01);
    r.sync(j, 2);
    while (r.node.tx().pop(f)) {
    }
  }
  const long after = hil::test::allocations();
  EXPECT_EQ(after - before, 0) << "allocations in step()";
  EXPECT_EQ(r.model.counters().steps, 3000u);
  EXPECT_GT(r.model.counters().emcy_raised, 5u);
  EXPECT_GT(r.model.counters().emcy_cleared, 5u);
  EXPECT_GT(r.model.counters().mode_changes, 5u);
  EXPECT_GT(r.model.counters().stopped_steps, 5u);
}

}  // namespace
