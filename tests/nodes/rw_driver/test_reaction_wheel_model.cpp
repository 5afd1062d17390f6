// The reaction-wheel device model behind a real canopen::Node built from
// config/devices/reaction_wheel.eds: torque lag, limits, friction, tachometer, thermal model,
// speed mode, EMCYs (exact frames), stopped drive, a frame-level trace, the yaml loader, and no
// allocation in step(). Truths are computed independently in the tests (closed forms or the
// test's own rotor integration).
#include <gtest/gtest.h>
#include <linux/can.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "bus/canopen/eds.hpp"
#include "bus/canopen/node.hpp"
#include "nodes/common/yaml_reader.hpp"
#include "nodes/rw_driver/reaction_wheel_model.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/temp_dir.hpp"

using hil::canopen::AbortCode;
using hil::canopen::NmtState;
using hil::canopen::Node;
using hil::canopen::NodeConfig;
using hil::canopen::WriteOrigin;
using hil::config::ConfigError;
using hil::config::YamlReader;
using hil::rw_driver::ReactionWheelCounters;
using hil::rw_driver::ReactionWheelModel;
using hil::rw_driver::ReactionWheelParams;
namespace od = hil::rw_driver::rw_od;

namespace {

constexpr uint8_t kId = 0x11;
constexpr double kTight = 1e-12;  // [relative] closed forms evaluated the same way
constexpr double kTurning = 1.0;  // [rad/s] a rotor speed outside the stall band

// Frame builders and the frame-exact comparison of the CANopen stack's own tests.
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;
using hil::canopen::test::hex;

std::string eds_path() { return hil::test::source_path("config/devices/reaction_wheel.eds"); }

/// Explicit parameters (not the yaml: the tests pin the physics, not the tuning).
ReactionWheelParams base_params() {
  ReactionWheelParams p;
  p.max_torque_Nm = 0.1;
  p.max_speed_rad_s = 628.0;
  p.torque_constant_Nm_A = 0.05;
  p.max_current_A = 5.0;
  p.winding_resistance_ohm = 0.6;
  p.motor_time_constant_s = 0.015;
  p.coulomb_friction_Nm = 3e-4;
  p.viscous_friction_Nm_s_rad = 1e-6;
  p.friction_smoothing_rad_s = 0.05;
  p.tach_resolution_rad_s = 0.01;
  p.current_resolution_A = 0.001;
  p.speed_kp_Nm_s_rad = 0.02;
  p.speed_ki_Nm_rad = 0.01;
  p.thermal_capacity_J_K = 150.0;
  p.thermal_resistance_K_W = 4.0;
  p.ambient_temperature_C = 20.0;
  p.friction_heat_fraction = 0.5;
  p.overtemperature_C = 80.0;
  p.overtemperature_hysteresis_K = 10.0;
  p.overspeed_factor = 1.05;
  p.overcurrent_time_s = 0.2;
  p.rotor_inertia_kg_m2 = 0.01;
  p.seizure_time_constant_s = 0.02;
  p.stall_torque_Nm = 0.01;
  p.stall_speed_rad_s = 0.01;
  p.stall_time_s = 0.1;
  return p;
}

ReactionWheelParams frictionless(ReactionWheelParams p) {
  p.coulomb_friction_Nm = 0.0;
  p.viscous_friction_Nm_s_rad = 0.0;
  return p;
}

/// A model in a real Node from the real EDS, driven the way the runtime drives it.
struct Rig {
  explicit Rig(const ReactionWheelParams& p, double dt = 0.1)
      : dt_s(dt),
        model(p, dt),
        node(hil::canopen::load_object_dictionary(eds_path(), kId), NodeConfig{kId, 256}, &model) {
    model.attach(node);
    model.configure();
    node.boot(0);
    boot_frames = drain();
  }

  std::vector<can_frame> drain() {
    std::vector<can_frame> v;
    can_frame f{};
    while (node.tx().pop(f)) v.push_back(f);
    return v;
  }
  /// NMT command to this node; its frames (boot-up) stay queued.
  void nmt(uint8_t cmd) {
    if (power.on()) (void)node.on_frame(F(0x000, {cmd, kId}), now);
  }
  void start() { nmt(0x01); }
  /// One SYNC with the plant's rotor speed `w`: SYNC frame, and step(false) if the node
  /// did not process it (stopped).
  void sync(double w) {
    now += static_cast<int64_t>(dt_s * 1e9);
    sync_now(w);
  }
  /// The SYNC at `now`, as the device runtime handles it (nodes/common/canopen_device.cpp):
  /// through the node when powered, the physics alone while the supply is cut.
  void sync_now(double w) {
    ++tick;
    model.set_rotor_speed(w);
    if (power.on()) {
      model.begin_sync(tick);
      (void)node.on_frame(F(0x080, {}), now);
      if (!model.synced()) model.step(tick, false, now);
      if (!power.update(now)) (void)power.discard_tx();
    } else {
      power.sync_while_off(tick, now);
      (void)power.discard_tx();
    }
  }
  /// Any other frame at `now`, as the runtime gives it to the node (a dead device drops it).
  /// Returns what the device sent.
  std::vector<can_frame> frame(const can_frame& f) {
    if (!power.on()) return {};
    (void)node.on_frame(f, now);
    if (!power.update(now)) (void)power.discard_tx();
    return drain();
  }
  /// Expedited SDO download of `size` bytes (1, 2, 4) of `v`; returns the device's frames.
  std::vector<can_frame> sdo_write(uint16_t index, uint8_t sub, uint32_t v, int size) {
    const uint8_t cmd = size == 1 ? 0x2F : size == 2 ? 0x2B : 0x23;
    return frame(F(0x600 + kId, {cmd, static_cast<uint8_t>(index), static_cast<uint8_t>(index >> 8),
                                 sub, static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                                 static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)}));
  }
  /// Expedited SDO upload; returns the device's frames.
  std::vector<can_frame> sdo_read(uint16_t index, uint8_t sub) {
    return frame(F(0x600 + kId, {0x40, static_cast<uint8_t>(index),
                                 static_cast<uint8_t>(index >> 8), sub, 0, 0, 0, 0}));
  }
  /// Runs `ms` of the runtime's loop in 1 ms steps: the node's timers (heartbeat, TPDO event
  /// timers) every ms, a SYNC every control period (plant speed from `plant`, which may
  /// integrate the rotor), the supply switch after each. Appends the frames sent, with their
  /// time, to `out`.
  template <typename Plant>
  void run_ms(int ms, Plant&& plant, std::vector<std::pair<int64_t, can_frame>>& out) {
    const auto period = static_cast<int64_t>(dt_s * 1e9);
    if (next_sync_ns == 0) next_sync_ns = now + period;
    for (int i = 0; i < ms; ++i) {
      now += 1'000'000;
      if (now >= next_sync_ns) {
        next_sync_ns += period;
        sync_now(plant());
        for (const can_frame& f : drain()) out.emplace_back(now, f);
      }
      if (power.update(now)) {
        node.on_tick(now);
        for (const can_frame& f : drain()) out.emplace_back(now, f);
      } else {
        (void)power.discard_tx();
      }
    }
  }
  /// Local (device-side) writes, as an SDO download would leave them.
  void torque(double Nm) {
    ASSERT_EQ(
        node.od().set<int32_t>(od::kTorqueCommand, 0, static_cast<int32_t>(std::lround(Nm * 1e6))),
        AbortCode::none);
  }
  void speed_mode(double w_cmd) {
    ASSERT_EQ(node.od().set<uint8_t>(od::kControlMode, 0, 1), AbortCode::none);
    ASSERT_EQ(node.od().set<int32_t>(od::kSpeedCommand, 0,
                                     static_cast<int32_t>(std::lround(w_cmd * 1e3))),
              AbortCode::none);
  }
  template <typename T>
  T get(uint16_t index) const {
    return node.od().get<T>(index, 0).value();
  }

  double dt_s;
  ReactionWheelModel model;
  Node node;
  hil::node::DevicePower power{node, model};
  std::vector<can_frame> boot_frames;
  uint64_t tick = 0;
  int64_t now = 0;
  int64_t next_sync_ns = 0;  // run_ms's SYNC schedule
};

}  // namespace

// ---- Torque lag -------------------------------------------------------------------------------

TEST(RwModel, TorqueStepReaches63PercentAtTauExactly) {
  // dt = tau / 4: four periods after the step the lag's state is d (1 - 1/e).
  auto p = frictionless(base_params());
  p.motor_time_constant_s = 0.02;
  Rig r(p, 0.005);
  const double d = 0.08;
  r.torque(d);
  double impulse = 0.0;
  for (int k = 0; k < 4; ++k) {
    r.sync(0.0);
    impulse += r.model.motor_torque_Nm() * r.dt_s;
    if (k == 0) {
      // Mean over the first period: (1/dt) int_0^dt d (1 - e^{-s/tau}) ds.
      const double mean = d * (1.0 - 0.02 / 0.005 * (1.0 - std::exp(-0.25)));
      EXPECT_NEAR(r.model.motor_torque_Nm(), mean, kTight * d);
      EXPECT_NEAR(r.model.rotor_torque_Nm(), mean, kTight * d);  // no friction at rest
    }
  }
  EXPECT_NEAR(r.model.motor_torque_state_Nm(), d * (1.0 - std::exp(-1.0)), kTight * d);
  EXPECT_NEAR(r.model.motor_torque_state_Nm() / d, 0.6321205588285577, 1e-12);
  // Angular impulse over T = tau: d (T - tau (1 - e^{-1})).
  EXPECT_NEAR(impulse, d * (0.02 - 0.02 * (1.0 - std::exp(-1.0))), 1e-15);
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), d);
}

TEST(RwModel, TorqueStepOnePeriodOfTau) {
  auto p = frictionless(base_params());
  p.motor_time_constant_s = 0.1;
  Rig r(p, 0.1);
  r.torque(-0.05);
  r.sync(0.0);
  EXPECT_NEAR(r.model.motor_torque_state_Nm(), -0.05 * (1.0 - std::exp(-1.0)), 1e-15);
  EXPECT_NEAR(r.model.motor_torque_Nm(), -0.05 * std::exp(-1.0), 1e-15);  // 1 - (1 - 1/e)
  // Release: decays from the state with the same constant.
  const double x1 = r.model.motor_torque_state_Nm();
  r.torque(0.0);
  r.sync(0.0);
  EXPECT_NEAR(r.model.motor_torque_state_Nm(), x1 * std::exp(-1.0), 1e-15);
}

// ---- Limits -----------------------------------------------------------------------------------

TEST(RwModel, ClipsToMaxTorqueAndCountsIt) {
  Rig r(base_params());
  r.torque(0.5);
  r.sync(0.0);
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.1);
  EXPECT_TRUE(r.model.status_word() & hil::rw_driver::kStatusTorqueSaturated);
  EXPECT_EQ(r.get<uint16_t>(od::kStatusWord) & hil::rw_driver::kStatusTorqueSaturated, 2);
  r.torque(-0.5);
  r.sync(0.0);
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), -0.1);
  r.torque(0.05);
  r.sync(0.0);
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.05);
  EXPECT_FALSE(r.model.status_word() & hil::rw_driver::kStatusTorqueSaturated);
  EXPECT_EQ(r.model.counters().torque_limited, 2u);
  EXPECT_EQ(r.model.counters().saturations, 2u);
  EXPECT_EQ(r.get<uint32_t>(od::kSaturationCount), 2u);

  // 0x2200 is read at every SYNC: an SDO download lowering it acts at the next one.
  const uint8_t v[4] = {0x50, 0xC3, 0x00, 0x00};  // 50000 uN m
  ASSERT_EQ(r.node.od().write(od::kMaxTorque, 0, v, WriteOrigin::sdo), AbortCode::none);
  r.torque(0.08);
  r.sync(0.0);
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.05);
}

TEST(RwModel, ClipsToCurrentLimit) {
  auto p = base_params();
  p.max_current_A = 1.6;  // kt i_max = 0.08 N m < max torque 0.1
  Rig r(p);
  r.torque(0.09);
  r.sync(0.0);
  EXPECT_NEAR(r.model.demand_torque_Nm(), 0.08, 1e-15);
  EXPECT_TRUE(r.model.status_word() & hil::rw_driver::kStatusTorqueSaturated);
  EXPECT_EQ(r.model.counters().current_limited, 1u);
  EXPECT_EQ(r.model.counters().torque_limited, 0u);
  for (int k = 0; k < 5; ++k) r.sync(0.0);
  EXPECT_NEAR(r.model.current_A(), 1.6, 1e-12);  // settled at the limit
  r.torque(-0.5);                                // torque limit first (0.1), then the current limit
  r.sync(0.0);
  EXPECT_NEAR(r.model.demand_torque_Nm(), -0.08, 1e-15);
  EXPECT_EQ(r.model.counters().torque_limited, 1u);
  EXPECT_EQ(r.model.counters().current_limited, 7u);
}

TEST(RwModel, NoTorqueBeyondMaxSpeed) {
  Rig r(frictionless(base_params()));
  r.torque(0.05);
  r.sync(627.99);  // below the limit: passes
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.05);
  EXPECT_FALSE(r.model.status_word() & hil::rw_driver::kStatusSpeedLimit);
  r.sync(628.0);  // at the limit: no torque spinning it further
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.0);
  EXPECT_TRUE(r.model.status_word() & hil::rw_driver::kStatusSpeedLimit);
  // The motor torque falls through the lag (no jump).
  EXPECT_GT(r.model.motor_torque_Nm(), 0.0);
  for (int k = 0; k < 5; ++k) r.sync(630.0);
  EXPECT_LT(std::abs(r.model.motor_torque_state_Nm()), 1e-15);
  r.torque(-0.05);  // slowing down is allowed
  r.sync(630.0);
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), -0.05);
  r.sync(-628.0);  // and the same the other way
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.0);
  r.torque(0.05);
  r.sync(-628.0);
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.05);
  EXPECT_EQ(r.model.counters().speed_limited, 7u);
  EXPECT_EQ(r.get<uint32_t>(od::kSaturationCount), 7u);
}

// ---- Friction -------------------------------------------------------------------------------

TEST(RwModel, FreeWheelSpinDownMatchesAnalytic) {
  // J dw/dt = -c - b w (w > 0): w(t) = (w0 + c/b) e^{-b t / J} - c/b, at rest at
  // t_s = (J/b) ln(1 + b w0 / c). The test integrates the rotor with the torque the model
  // gives for each period (zero-order hold, as the plant does).
  const auto p = base_params();
  const double J = 0.01, c = p.coulomb_friction_Nm, b = p.viscous_friction_Nm_s_rad;
  const double dt = 0.1, w0 = 100.0;
  Rig r(p, dt);
  double w = w0;
  auto analytic = [&](double t) { return (w0 + c / b) * std::exp(-b * t / J) - c / b; };
  for (int k = 1; k <= 10000; ++k) {
    r.sync(w);
    w += dt / J * r.model.rotor_torque_Nm();
  }
  EXPECT_NEAR(w, analytic(1000.0), 1e-3);  // ZOH error ~ (w0 + c/b) n (b dt/J)^2 / 2 = 2e-4
  EXPECT_NEAR(r.model.friction_torque_Nm(), c + b * analytic(1000.0), 1e-7);

  // Time to pass 1 rad/s (tanh(20) = 1: still pure Coulomb + viscous) against the closed form.
  const double t1 = J / b * std::log((w0 + c / b) / (1.0 + c / b));
  double t = 1000.0;
  while (w > 1.0) {
    r.sync(w);
    w += dt / J * r.model.rotor_torque_Nm();
    t += dt;
  }
  EXPECT_NEAR(t, t1, 0.11);
  const double t_s = J / b * std::log(1.0 + b * w0 / c);
  EXPECT_NEAR(t1, t_s, 40.0);  // sanity of the closed forms (1 rad/s is ~33 s before rest)
  // Coming to rest: monotone, never through zero (no chatter), and at rest stays there.
  double prev = w;
  for (int k = 0; k < 2000; ++k) {
    r.sync(w);
    w += dt / J * r.model.rotor_torque_Nm();
    ASSERT_GE(w, 0.0) << "step " << k;
    ASSERT_LE(w, prev) << "step " << k;
    prev = w;
  }
  EXPECT_LT(w, 1e-6);
  EXPECT_EQ(r.get<int32_t>(od::kMeasuredSpeed), 0);
}

// ---- Measurements ---------------------------------------------------------------------------

TEST(RwModel, TachometerQuantisesTheSpeed) {
  Rig r(base_params());
  struct Case {
    double w;
    int32_t raw;
  };
  for (const Case c : {Case{1.23456, 1230}, Case{-0.004, 0}, Case{-0.006, -10},
                       Case{627.996, 628000}, Case{-100.0149, -100010}, Case{0.0, 0}}) {
    r.sync(c.w);
    EXPECT_EQ(r.get<int32_t>(od::kMeasuredSpeed), c.raw) << c.w;
    EXPECT_NEAR(r.model.measured_speed_rad_s(), c.raw * 1e-3, 1e-9) << c.w;
  }
}

TEST(RwModel, CurrentAndReportedTorqueQuantised) {
  auto p = frictionless(base_params());
  p.current_resolution_A = 0.004;  // coarser than the mA unit, to see it
  Rig r(p);
  r.torque(0.05);
  r.sync(0.0);
  // Mean motor torque of the first period and its current, quantised to 4 mA.
  const double mean = 0.05 * (1.0 - 0.15 * (1.0 - std::exp(-0.1 / 0.015)));
  const double i = 0.004 * std::round(mean / 0.05 / 0.004);
  EXPECT_NEAR(r.model.current_A(), i, 1e-12);
  EXPECT_EQ(r.get<int16_t>(od::kCurrent), static_cast<int16_t>(std::lround(i * 1e3)));
  EXPECT_EQ(r.get<int16_t>(od::kCurrent), 852);          // 0.8502 A -> 0.852
  EXPECT_EQ(r.get<int32_t>(od::kAppliedTorque), 42600);  // kt x 0.852 A
  // The plant still gets the exact mean (the measurement does not act on the rotor).
  EXPECT_NEAR(r.model.rotor_torque_Nm(), mean, 1e-15);
}

// ---- Thermal ---------------------------------------------------------------------------------

TEST(RwModel, CopperLossHeatsToAnalyticSteadyState) {
  // Constant torque d, at rest: P = R (d/kt)^2, T(t) = T_amb + R_th P (1 - e^{-t/(R_th C)}).
  const auto p = frictionless(base_params());
  const double dt = 0.1, tau_th = p.thermal_resistance_K_W * p.thermal_capacity_J_K;  // 600 s
  Rig r(p, dt);
  r.torque(0.1);
  const double P = p.winding_resistance_ohm * 2.0 * 2.0;  // 2 A
  const double rise = p.thermal_resistance_K_W * P;       // 9.6 K
  EXPECT_NEAR(rise, 9.6, 1e-12);
  const int n_tau = static_cast<int>(std::lround(tau_th / dt));
  for (int k = 0; k < n_tau; ++k) r.sync(0.0);
  // The first period's lag makes its loss smaller by ~0.22 x 2.4 W x 0.1 s: 4e-4 K at most.
  EXPECT_NEAR(r.model.temperature_C(), 20.0 + rise * (1.0 - std::exp(-1.0)), 5e-4);
  for (int k = 0; k < 9 * n_tau; ++k) r.sync(0.0);
  EXPECT_NEAR(r.model.temperature_C(), 20.0 + rise * (1.0 - std::exp(-10.0)), 1e-6);
  for (int k = 0; k < 10 * n_tau; ++k) r.sync(0.0);
  EXPECT_NEAR(r.model.temperature_C(), 20.0 + rise, 1e-6);  // steady state
  EXPECT_EQ(r.get<int16_t>(od::kTemperature), 296);         // 29.6 degC in 0.1 degC
  EXPECT_FALSE(r.model.derating());
}

TEST(RwModel, BearingLossHeatsByItsShare) {
  // No motor torque, 500 rad/s: P = f_h (c tanh(w/w_s) + b w) w.
  const auto p = base_params();
  Rig r(p, 0.1);
  const double w = 500.0;
  const double P = p.friction_heat_fraction * (p.coulomb_friction_Nm + 1e-6 * w) * w;  // 0.2 W
  for (int k = 0; k < 60000; ++k) r.sync(w);  // 10 thermal time constants
  EXPECT_NEAR(r.model.temperature_C(), 20.0 + p.thermal_resistance_K_W * P, 1e-4);
  EXPECT_NEAR(r.model.temperature_C(), 20.8, 1e-4);
}

// ---- EMCY ------------------------------------------------------------------------------------
// The node is pre-operational after boot: SYNC and EMCY run, PDOs do not, so tx holds only
// the EMCY frames.

TEST(RwModel, OverSpeedEmcyFrameAndClear) {
  Rig r(base_params());
  ASSERT_EQ(r.node.state(), NmtState::pre_operational);
  r.sync(659.39);  // just below 1.05 x 628 = 659.4
  EXPECT_TRUE(r.drain().empty());
  r.sync(660.0);
  auto tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  // 0x8400 LE, register 0x81 (generic + manufacturer), speed 660000 = 0x000A1220 LE, 0.
  EXPECT_TRUE(FrameIs(tx[0], 0x091, {0x00, 0x84, 0x81, 0x20, 0x12, 0x0A, 0x00, 0x00}));
  EXPECT_EQ(r.get<uint8_t>(0x1001), 0x81);
  r.sync(661.0);  // still over: no repeat
  EXPECT_TRUE(r.drain().empty());
  r.sync(-600.0);
  tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(FrameIs(tx[0], 0x091, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(r.get<uint8_t>(0x1001), 0x00);
  r.sync(-700.0);  // negative over-speed: speed -700000 = 0xFFF551A0 LE
  tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(FrameIs(tx[0], 0x091, {0x00, 0x84, 0x81, 0xA0, 0x51, 0xF5, 0xFF, 0x00}));
  EXPECT_EQ(r.model.counters().overspeed_emcys, 2u);
}

TEST(RwModel, OverCurrentEmcyAfterItsTimeAndClear) {
  auto p = base_params();
  p.max_current_A = 1.6;       // kt i_max = 0.08 N m
  p.overcurrent_time_s = 0.2;  // dt 0.05: raised in the 5th consecutive period (0.25 s > 0.2 s)
  Rig r(p, 0.05);
  // The rotor turns (held at rest under this torque it would be a stall, EMCY 0x7121).
  r.torque(0.09);  // i_dem = 1.8 A
  for (int k = 1; k <= 4; ++k) {
    r.sync(kTurning);
    EXPECT_TRUE(r.drain().empty()) << k;
  }
  r.sync(kTurning);
  auto tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  // 0x2310 LE, register 0x03 (generic + current), i_dem 1800 mA = 0x0708, i_max 1600 = 0x0640.
  EXPECT_TRUE(FrameIs(tx[0], 0x091, {0x10, 0x23, 0x03, 0x08, 0x07, 0x40, 0x06, 0x00}));
  r.sync(kTurning);
  EXPECT_TRUE(r.drain().empty());
  r.torque(0.07);
  r.sync(kTurning);
  tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(FrameIs(tx[0], 0x091, {0, 0, 0, 0, 0, 0, 0, 0}));
  // A run shorter than the time does not raise it; the timer restarts after a gap.
  r.torque(-0.09);
  for (int k = 0; k < 4; ++k) r.sync(kTurning);
  r.torque(0.0);
  r.sync(kTurning);
  r.torque(-0.09);
  for (int k = 0; k < 4; ++k) r.sync(kTurning);
  EXPECT_TRUE(r.drain().empty());
  r.sync(kTurning);
  tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);  // -1800 mA = 0xF8F8
  EXPECT_TRUE(FrameIs(tx[0], 0x091, {0x10, 0x23, 0x03, 0xF8, 0xF8, 0x40, 0x06, 0x00}));
  EXPECT_EQ(r.model.counters().overcurrent_emcys, 2u);
}

TEST(RwModel, OverTemperatureEmcyDeratesAndClears) {
  // A small thermal mass so the limit is reached quickly: P = 1 ohm x (2 A)^2 = 4 W,
  // T_ss = 20 + 10 x 4 = 60 degC > 50 degC limit, tau_th = 10 s.
  auto p = frictionless(base_params());
  p.winding_resistance_ohm = 1.0;
  p.thermal_capacity_J_K = 1.0;
  p.thermal_resistance_K_W = 10.0;
  p.overtemperature_C = 50.0;
  p.overtemperature_hysteresis_K = 5.0;
  Rig r(p, 0.1);
  r.torque(0.1);  // frictionless: the (turning) rotor's speed does not heat it
  double before = r.model.temperature_C();
  int k = 0;
  for (; k < 1000 && !r.model.derating(); ++k) {
    before = r.model.temperature_C();
    r.sync(kTurning);
    if (!r.model.derating()) {
      EXPECT_TRUE(r.drain().empty());
    }
  }
  ASSERT_TRUE(r.model.derating());
  const double T = r.model.temperature_C();
  EXPECT_LE(before, 50.0);
  EXPECT_GT(T, 50.0);
  // Crossing time against the closed form: 50 = 20 + 40 (1 - e^{-t/10}) -> t = 10 ln 4.
  EXPECT_NEAR(k * 0.1, 10.0 * std::log(4.0), 0.11);
  auto tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  const auto t_raw = static_cast<uint16_t>(std::lround(T * 10.0));
  // 0x4210 LE, register 0x09 (generic + temperature), T [0.1 degC] LE, limit 500 = 0x01F4.
  EXPECT_TRUE(FrameIs(tx[0], 0x091,
                      {0x10, 0x42, 0x09, static_cast<uint8_t>(t_raw & 0xFF),
                       static_cast<uint8_t>(t_raw >> 8), 0xF4, 0x01, 0x00}));
  EXPECT_TRUE(r.model.status_word() & hil::rw_driver::kStatusOverTemperature);
  EXPECT_FALSE(r.model.status_word() & hil::rw_driver::kStatusReady);
  // Derated: no torque although 0.1 N m is commanded; it cools to below 45 degC.
  int cooling = 0;
  while (r.model.derating() && cooling < 1000) {
    r.sync(kTurning);
    ++cooling;
    EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.0);
    if (r.model.derating()) {
      EXPECT_TRUE(r.drain().empty());
      EXPECT_GE(r.model.temperature_C(), 45.0);
    }
  }
  ASSERT_FALSE(r.model.derating());
  EXPECT_LT(r.model.temperature_C(), 45.0);
  tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(FrameIs(tx[0], 0x091, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(r.model.counters().derated, static_cast<uint64_t>(cooling));
  r.sync(kTurning);  // the drive follows the command again
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.1);
  EXPECT_TRUE(r.model.status_word() & hil::rw_driver::kStatusReady);
}

// ---- Speed mode --------------------------------------------------------------------------------

struct SpeedCase {
  double J;    // [kg m^2] rotor inertia (the plant's)
  double dt;   // [s] SYNC period
  double w0;   // [rad/s] initial speed
  double cmd;  // [rad/s] commanded speed
};

class RwSpeedMode : public ::testing::TestWithParam<SpeedCase> {};

TEST_P(RwSpeedMode, HoldsTheCommandedSpeed) {
  const SpeedCase c = GetParam();
  Rig r(base_params(), c.dt);
  r.speed_mode(c.cmd);
  double w = c.w0;
  const int n = static_cast<int>(std::lround(300.0 / c.dt));
  for (int k = 0; k < n; ++k) {
    r.sync(w);
    w += c.dt / c.J * r.model.rotor_torque_Nm();
  }
  // Within the tachometer's resolution.
  EXPECT_NEAR(w, c.cmd, 0.02);
  EXPECT_EQ(r.model.counters().speed_mode_syncs, static_cast<uint64_t>(n));
  // And keeps it, the integral carrying the friction: on average the motor torque equals it.
  double worst = 0.0, motor = 0.0, friction = 0.0;
  const int m = static_cast<int>(std::lround(30.0 / c.dt));
  for (int k = 0; k < m; ++k) {
    r.sync(w);
    w += c.dt / c.J * r.model.rotor_torque_Nm();
    worst = std::max(worst, std::abs(w - c.cmd));
    motor += r.model.motor_torque_Nm() / m;
    friction += r.model.friction_torque_Nm() / m;
  }
  EXPECT_LT(worst, 0.02);
  EXPECT_NEAR(motor, friction, 2e-5);
  if (c.cmd != 0.0) {
    EXPECT_GT(std::abs(friction), 3e-4);  // the test means something: friction is there
  }
}

INSTANTIATE_TEST_SUITE_P(Wheels, RwSpeedMode,
                         ::testing::Values(SpeedCase{0.01, 0.1, 0.0, 100.0},
                                           SpeedCase{0.01, 0.02, 50.0, -200.0},
                                           SpeedCase{0.05, 0.1, 150.0, 0.0},
                                           SpeedCase{0.05, 0.02, 100.0, 300.0}));

TEST(RwModel, SpeedCommandClippedToMaxSpeed) {
  Rig r(base_params(), 0.1);
  r.speed_mode(900.0);
  double w = 600.0;
  double peak = 0.0;
  for (int k = 0; k < 2000; ++k) {
    r.sync(w);
    w += 0.1 / 0.01 * r.model.rotor_torque_Nm();
    peak = std::max(peak, w);
  }
  EXPECT_NEAR(w, 628.0, 0.05);
  EXPECT_LT(peak, 628.5);
  EXPECT_TRUE(r.drain().empty());  // no over-speed EMCY
}

TEST(RwModel, SwitchToSpeedModeIsBumpless) {
  Rig r(frictionless(base_params()), 0.1);
  r.torque(0.04);
  for (int k = 0; k < 10; ++k) r.sync(50.0);
  const double x = r.model.motor_torque_state_Nm();
  r.speed_mode(50.0);  // no speed error: the loop takes over the torque it finds
  r.sync(50.0);
  EXPECT_NEAR(r.model.demand_torque_Nm(), x, 1e-12);
}

// ---- Stopped node ----------------------------------------------------------------------------

TEST(RwModel, StoppedDriveDecaysThroughTheLagAndFrictionActs) {
  const auto p = base_params();
  Rig r(p, 0.1);
  r.start();
  r.torque(0.05);
  for (int k = 0; k < 5; ++k) r.sync(100.0);
  (void)r.drain();
  EXPECT_TRUE(r.model.status_word() & hil::rw_driver::kStatusReady);
  r.nmt(0x02);  // stop
  ASSERT_EQ(r.node.state(), NmtState::stopped);
  (void)r.drain();
  const double a = std::exp(-0.1 / p.motor_time_constant_s);
  const double f = p.coulomb_friction_Nm * std::tanh(100.0 / 0.05) + 1e-6 * 100.0;
  double x = r.model.motor_torque_state_Nm();
  for (int k = 0; k < 3; ++k) {
    r.sync(100.0);
    EXPECT_FALSE(r.model.synced());  // the node did not process the SYNC: the runtime stepped
    const double mean = x * 0.015 / 0.1 * (1.0 - a);
    x *= a;
    EXPECT_NEAR(r.model.motor_torque_state_Nm(), x, 1e-15);
    EXPECT_NEAR(r.model.rotor_torque_Nm(), mean - f, 1e-15);
    EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.0);
    EXPECT_FALSE(r.model.status_word() & hil::rw_driver::kStatusReady);
  }
  EXPECT_TRUE(r.drain().empty());  // stopped: no PDO, no EMCY frames
  EXPECT_EQ(r.model.counters().disabled_syncs, 3u);
  for (int k = 0; k < 5; ++k) r.sync(100.0);
  EXPECT_NEAR(r.model.rotor_torque_Nm(), -f, 1e-18);  // the motor torque is gone, friction is not
  // Started again, the command still in 0x2001 applies.
  r.start();
  r.sync(100.0);
  EXPECT_TRUE(r.model.synced());
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.05);
}

// ---- Frame trace through the node ------------------------------------------------------------

TEST(RwModel, FrameTraceThroughNodeFromEds) {
  Rig r(frictionless(base_params()), 0.1);
  ASSERT_EQ(r.boot_frames.size(), 1u);
  EXPECT_TRUE(FrameIs(r.boot_frames[0], 0x711, {0x00}));
  EXPECT_EQ(r.get<int32_t>(od::kMaxTorque), 100000);
  EXPECT_EQ(r.get<int32_t>(od::kMaxSpeed), 628000);

  (void)r.node.on_frame(F(0x000, {0x01, kId}), 0);  // NMT start
  ASSERT_EQ(r.node.state(), NmtState::operational);
  EXPECT_TRUE(r.drain().empty());
  // RPDO1: 0.05 N m = 50000 uN m = 0x0000C350 LE, 4 reserved bytes.
  (void)r.node.on_frame(F(0x211, {0x50, 0xC3, 0x00, 0x00, 0, 0, 0, 0}), 0);
  r.model.set_rotor_speed(12.3456);
  r.model.begin_sync(1);
  (void)r.node.on_frame(F(0x080, {}), 100'000'000);
  ASSERT_TRUE(r.model.synced());
  auto tx = r.drain();
  ASSERT_EQ(tx.size(), 2u);
  // TPDO2 (status changed 0 -> ready): mean torque of the first period 0.05 (1 - 0.15 (1 -
  // e^{-6.67})) = 0.0425095 N m -> 850 mA = 0x0352; 20.0 degC = 200 = 0x00C8; status 0x0001;
  // error register 0.
  EXPECT_TRUE(FrameIs(tx[0], 0x291, {0x52, 0x03, 0xC8, 0x00, 0x01, 0x00, 0x00}));
  // TPDO1: speed 12.35 rad/s = 12350 = 0x303E; torque kt x 0.850 A = 42500 uN m = 0xA604.
  EXPECT_TRUE(FrameIs(tx[1], 0x191, {0x3E, 0x30, 0x00, 0x00, 0x04, 0xA6, 0x00, 0x00}));

  // Next SYNC: the lag has settled (0.99981 A -> 1000 mA, 50000 uN m); status unchanged, so
  // only TPDO1.
  r.model.set_rotor_speed(12.3456);
  r.model.begin_sync(2);
  (void)r.node.on_frame(F(0x080, {}), 200'000'000);
  tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(FrameIs(tx[0], 0x191, {0x3E, 0x30, 0x00, 0x00, 0x50, 0xC3, 0x00, 0x00}));

  // An over-speed then comes out as EMCY, TPDO2 (status / error register changed), TPDO1.
  r.model.set_rotor_speed(700.0);
  r.model.begin_sync(3);
  (void)r.node.on_frame(F(0x080, {}), 300'000'000);
  tx = r.drain();
  ASSERT_EQ(tx.size(), 3u);
  EXPECT_TRUE(FrameIs(tx[0], 0x091, {0x00, 0x84, 0x81, 0x60, 0xAE, 0x0A, 0x00, 0x00}));
  EXPECT_EQ(tx[1].can_id, 0x291u);
  EXPECT_EQ(tx[1].data[4], 0x05);  // ready + speed limit
  EXPECT_EQ(tx[1].data[6], 0x81);  // error register
  EXPECT_EQ(tx[2].can_id, 0x191u);
}

TEST(RwModel, ResetNodeKeepsTheConfiguredLimitsAndReRaisesEmcy) {
  auto p = base_params();
  p.max_torque_Nm = 0.2;
  p.max_speed_rad_s = 418.9;
  Rig r(p, 0.1);
  EXPECT_EQ(r.get<int32_t>(od::kMaxTorque), 200000);
  EXPECT_EQ(r.get<int32_t>(od::kMaxSpeed), 418900);
  r.sync(500.0);  // > 1.05 x 418.9 = 439.8
  ASSERT_EQ(r.drain().size(), 1u);
  r.nmt(0x81);  // reset node: EDS defaults (100000 / 600000) restored, then the model's
  auto tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(FrameIs(tx[0], 0x711, {0x00}));
  EXPECT_EQ(r.get<int32_t>(od::kMaxTorque), 200000);
  EXPECT_EQ(r.get<int32_t>(od::kMaxSpeed), 418900);
  EXPECT_EQ(r.get<int16_t>(od::kTemperature), 200);
  r.sync(500.0);  // still over-speed: raised again (the producer forgot it at the reset)
  tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_EQ(tx[0].data[1], 0x84);
}

// ---- Fault injection (0x2203, by SDO frames through the node) --------------------------------

namespace {
constexpr uint16_t kFault = 0x2203;

/// The expedited download confirmation for index/sub.
can_frame sdo_ok(uint16_t index, uint8_t sub) {
  return F(0x580 + kId,
           {0x60, static_cast<uint8_t>(index), static_cast<uint8_t>(index >> 8), sub, 0, 0, 0, 0});
}

::testing::AssertionResult SameFrame(const can_frame& a, const can_frame& b) {
  if (hex(a) == hex(b)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "frame " << hex(a) << ", expected " << hex(b);
}

/// Reads index/sub by an SDO upload through the node (expedited, 1..4 bytes).
uint32_t sdo_value(Rig& r, uint16_t index, uint8_t sub) {
  const auto tx = r.sdo_read(index, sub);
  EXPECT_EQ(tx.size(), 1u);
  if (tx.size() != 1 || (tx[0].data[0] & 0xE3) != 0x43) {
    ADD_FAILURE() << "no expedited upload answer for " << std::hex << index << "sub" << +sub
                  << (tx.empty() ? std::string() : ": " + hex(tx[0]));
    return 0xDEADBEEF;
  }
  const int n = 4 - ((tx[0].data[0] >> 2) & 3);
  uint32_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<uint32_t>(tx[0].data[4 + i]) << (8 * i);
  return v;
}

bool has_id(const std::vector<can_frame>& v, uint32_t id) {
  for (const can_frame& f : v) {
    if (f.can_id == id) return true;
  }
  return false;
}
}  // namespace

TEST(RwFault, SeizedBearingStopsTheRotorAndRaisesMotorBlocked) {
  auto p = base_params();
  const double J = 0.01, dt = 0.02;  // 50 Hz: 100 ms of stall = 5 periods
  p.rotor_inertia_kg_m2 = J;
  Rig r(p, dt);
  r.torque(0.05);
  double w = 600.0;
  // The plant: the rotor integrated with the torque the model gives for each period.
  auto step = [&] {
    r.sync(w);
    w += dt / J * r.model.rotor_torque_Nm();
  };
  for (int k = 0; k < 5; ++k) step();
  EXPECT_GT(w, 600.0);  // healthy: the torque spins it up
  EXPECT_TRUE(r.drain().empty());

  auto tx = r.sdo_write(kFault, 1, 1, 1);
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(SameFrame(tx[0], sdo_ok(kFault, 1)));
  EXPECT_EQ(r.model.counters().fault_seized, 1u);
  EXPECT_EQ(r.model.counters().faults_injected, 1u);

  // From the next SYNC the rotor decays by a_s = exp(-dt / tau_s) per period, whatever the
  // motor does (it still pushes 0.05 N m).
  const double a = std::exp(-dt / p.seizure_time_constant_s);
  const double w0 = w;
  const double T0 = r.model.temperature_C();
  for (int k = 1; k <= 5; ++k) {
    const double before = w;
    step();
    EXPECT_NEAR(w, before * a, 1e-12 * w0) << k;
    EXPECT_TRUE(r.model.seized());
    EXPECT_NEAR(r.model.motor_torque_Nm(), 0.05, 1e-4);
    EXPECT_NEAR(r.model.friction_torque_Nm(),
                r.model.delivered_torque_Nm() - r.model.rotor_torque_Nm(), 1e-15);
  }
  // 0.1 s (5 tau_s) after the seizure: 0.7 % of the speed it had.
  EXPECT_NEAR(w / w0, std::exp(-5.0), 1e-12);

  // Stalled: the first SYNC that reads below the stall speed starts the stall timer; 0x7121
  // comes 5 periods (100 ms) later.
  int slow_at = -1, raised_at = -1;
  std::vector<can_frame> emcy;
  for (int k = 0; k < 200 && emcy.empty(); ++k) {
    step();
    if (slow_at < 0 && std::abs(r.model.measured_speed_rad_s()) < p.stall_speed_rad_s) slow_at = k;
    emcy = r.drain();
    if (!emcy.empty()) raised_at = k;
  }
  ASSERT_GE(slow_at, 0);
  ASSERT_GE(raised_at, 0);
  EXPECT_EQ(raised_at - slow_at, 5);
  ASSERT_EQ(emcy.size(), 1u);
  // 0x7121 LE, register 0x03 (generic + current), demand 1 A = 1000 mA = 0x03E8, speed 0.
  EXPECT_TRUE(FrameIs(emcy[0], 0x091, {0x21, 0x71, 0x03, 0xE8, 0x03, 0x00, 0x00, 0x00}));
  EXPECT_EQ(r.get<uint8_t>(0x1001), 0x03);
  EXPECT_TRUE(r.model.stalled());
  EXPECT_EQ(r.model.counters().stall_emcys, 1u);
  // The bearing took the rotor's kinetic energy: f_h of it heats the node (the copper loss and
  // the motor's work over the ~12 rad the rotor still turned are below 0.2 %).
  const double dT = r.model.temperature_C() - T0;
  const double expected = p.friction_heat_fraction * 0.5 * J * w0 * w0 / p.thermal_capacity_J_K;
  EXPECT_NEAR(dT, expected, 0.01 * expected);
  for (int k = 0; k < 10; ++k) step();
  EXPECT_TRUE(r.drain().empty());  // raised once
  // Locked: the motor torque no longer turns it.
  EXPECT_LT(std::abs(w), 1e-6);
  EXPECT_LT(std::abs(r.model.rotor_torque_Nm()), 1e-6);
  EXPECT_NEAR(r.model.motor_torque_Nm(), 0.05, 1e-9);

  // Released: the torque turns the rotor again and the stall clears as it leaves the band.
  tx = r.sdo_write(kFault, 1, 0, 1);
  ASSERT_EQ(tx.size(), 1u);
  int cleared = -1;
  for (int k = 0; k < 5 && cleared < 0; ++k) {
    step();
    const auto f = r.drain();
    if (!f.empty()) {
      EXPECT_TRUE(FrameIs(f[0], 0x091, {0, 0, 0, 0, 0, 0, 0, 0}));
      cleared = k;
    }
  }
  EXPECT_EQ(cleared, 1);  // the first period spins it out of the band, the next SYNC sees it
  EXPECT_GT(w, 0.05);
  EXPECT_EQ(r.model.counters().fault_seized, 1u);  // clearing is no injection
}

TEST(RwFault, SeizedInSpeedModeWindsUpAndStalls) {
  auto p = base_params();
  const double J = 0.05, dt = 0.1;  // 10 Hz: one period of stall
  p.rotor_inertia_kg_m2 = J;
  Rig r(p, dt);
  r.speed_mode(0.0);
  double w = 0.0;
  (void)r.sdo_write(kFault, 1, 1, 1);
  (void)r.sdo_write(0x2002, 0, 100000, 4);  // 100 rad/s commanded, the rotor cannot follow
  bool raised = false;
  for (int k = 0; k < 100 && !raised; ++k) {
    r.sync(w);
    w += dt / J * r.model.rotor_torque_Nm();
    raised = has_id(r.drain(), 0x091);
  }
  EXPECT_TRUE(raised);
  EXPECT_LT(std::abs(w), 1e-9);
  EXPECT_GT(std::abs(r.model.demand_torque_Nm()), p.stall_torque_Nm);
}

TEST(RwFault, HealthyWheelCrossingZeroIsNoStall) {
  // Just above the stall torque, the heaviest rotor of the spacecraft files, every SYNC rate:
  // crossing zero speed (or starting from rest) never looks like 100 ms of stall.
  for (const double J : {0.01, 0.02, 0.05}) {
    for (const double dt : {0.01, 0.02, 0.05, 0.1}) {
      for (const double w0 : {-0.2, 0.0}) {
        auto p = base_params();
        p.rotor_inertia_kg_m2 = J;
        Rig r(p, dt);
        r.torque(1.01 * p.stall_torque_Nm);
        double w = w0;
        bool emcy = false;
        for (int k = 0; k < static_cast<int>(std::lround(5.0 / dt)); ++k) {
          r.sync(w);
          w += dt / J * r.model.rotor_torque_Nm();
          emcy = emcy || has_id(r.drain(), 0x091);
        }
        EXPECT_GT(w, 0.3) << J << " " << dt << " " << w0;  // it crossed / left zero
        EXPECT_FALSE(emcy) << J << " " << dt << " " << w0;
        EXPECT_EQ(r.model.counters().stall_emcys, 0u);
      }
    }
  }
}

TEST(RwFault, FrictionFactorScalesTheFriction) {
  const auto p = base_params();
  const double c = p.coulomb_friction_Nm, b = p.viscous_friction_Nm_s_rad;
  Rig r(p, 0.1);
  r.sync(100.0);
  const double f0 = c * std::tanh(100.0 / 0.05) + b * 100.0;
  EXPECT_NEAR(r.model.friction_torque_Nm(), f0, 1e-18);
  auto tx = r.sdo_write(kFault, 2, 5000, 2);
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(SameFrame(tx[0], sdo_ok(kFault, 2)));
  r.sync(100.0);
  EXPECT_DOUBLE_EQ(r.model.friction_factor(), 5.0);
  EXPECT_NEAR(r.model.friction_torque_Nm(), 5.0 * f0, 1e-15);
  EXPECT_NEAR(r.model.rotor_torque_Nm(), -5.0 * f0, 1e-15);
  // Near rest the Coulomb fade widens with the factor: 5 c tanh(w / (5 w_s)).
  r.sync(0.01);
  EXPECT_NEAR(r.model.friction_torque_Nm(), 5.0 * (c * std::tanh(0.01 / 0.25) + b * 0.01), 1e-18);

  // Spin-down against the closed form with 5 c and 5 b (see FreeWheelSpinDownMatchesAnalytic).
  const double J = 0.01, dt = 0.1, w0 = 100.0, c5 = 5.0 * c, b5 = 5.0 * b;
  double w = w0;
  for (int k = 0; k < 2000; ++k) {
    r.sync(w);
    w += dt / J * r.model.rotor_torque_Nm();
  }
  const double analytic = (w0 + c5 / b5) * std::exp(-b5 * 200.0 / J) - c5 / b5;
  EXPECT_NEAR(w, analytic, 2e-3);  // ZOH error ~ (w0 + c/b) n (b dt / J)^2 / 2 = 1e-3

  // The largest factor (60) still brings a light rotor at the slowest SYNC to rest without
  // chattering: monotone, never through zero.
  tx = r.sdo_write(kFault, 2, 60000, 2);
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(SameFrame(tx[0], sdo_ok(kFault, 2)));
  w = 5.0;
  double prev = w;
  for (int k = 0; k < 2000; ++k) {
    r.sync(w);
    w += dt / J * r.model.rotor_torque_Nm();
    ASSERT_GE(w, 0.0) << k;
    ASSERT_LE(w, prev) << k;
    prev = w;
  }
  EXPECT_LT(w, 1e-6);
  // Back to nominal.
  tx = r.sdo_write(kFault, 2, 1000, 2);
  r.sync(100.0);
  EXPECT_NEAR(r.model.friction_torque_Nm(), f0, 1e-18);
  EXPECT_EQ(r.model.counters().fault_friction, 2u);
  EXPECT_EQ(r.model.counters().faults_injected, 2u);
}

TEST(RwFault, TorqueAvailableScalesTheDeliveredTorque) {
  Rig r(frictionless(base_params()), 0.1);
  r.torque(0.08);
  for (int k = 0; k < 10; ++k) r.sync(kTurning);
  EXPECT_NEAR(r.model.rotor_torque_Nm(), 0.08, 1e-9);
  const auto current = r.get<int16_t>(od::kCurrent);
  const auto reported = r.get<int32_t>(od::kAppliedTorque);
  EXPECT_EQ(current, 1600);

  auto tx = r.sdo_write(kFault, 3, 250, 2);
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(SameFrame(tx[0], sdo_ok(kFault, 3)));
  r.sync(kTurning);
  EXPECT_DOUBLE_EQ(r.model.torque_available(), 0.25);
  EXPECT_NEAR(r.model.delivered_torque_Nm(), 0.25 * r.model.motor_torque_Nm(), 1e-18);
  EXPECT_NEAR(r.model.rotor_torque_Nm(), 0.02, 1e-9);
  // The electronics see nothing: current and reported torque as healthy.
  EXPECT_EQ(r.get<int16_t>(od::kCurrent), current);
  EXPECT_EQ(r.get<int32_t>(od::kAppliedTorque), reported);
  // 0: no torque at all.
  (void)r.sdo_write(kFault, 3, 0, 2);
  r.sync(kTurning);
  EXPECT_EQ(r.model.rotor_torque_Nm(), 0.0);
  // Limited first, then scaled: 0.5 N m commanded, 0.1 N m after 0x2200, half of it arrives.
  (void)r.sdo_write(kFault, 3, 500, 2);
  r.torque(0.5);
  for (int k = 0; k < 10; ++k) r.sync(kTurning);
  EXPECT_NEAR(r.model.rotor_torque_Nm(), 0.05, 1e-9);
  EXPECT_DOUBLE_EQ(r.model.demand_torque_Nm(), 0.1);
  EXPECT_EQ(r.model.counters().fault_torque, 3u);
}

TEST(RwFault, StuckTachometerFreezesTheReportedSpeed) {
  const auto p = base_params();
  const double J = 0.01, dt = 0.1;
  Rig r(p, dt);
  r.start();
  (void)r.drain();
  r.torque(0.05);
  double w = 10.0;
  double w_sync = w;  // the speed the model saw at the last SYNC
  auto step = [&] {
    w_sync = w;
    r.sync(w);
    w += dt / J * r.model.rotor_torque_Nm();
    return r.drain();
  };
  for (int k = 0; k < 5; ++k) (void)step();
  const int32_t held = r.get<int32_t>(od::kMeasuredSpeed);  // 0x2100 when the fault is set
  EXPECT_EQ(held, static_cast<int32_t>(std::lround(std::round(w_sync / 0.01) * 10.0)));
  auto tx = r.sdo_write(kFault, 4, 1, 1);
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(SameFrame(tx[0], sdo_ok(kFault, 4)));
  const double w_set = w;
  for (int k = 0; k < 20; ++k) {
    tx = step();
    EXPECT_EQ(r.get<int32_t>(od::kMeasuredSpeed), held) << k;
    EXPECT_NEAR(r.model.measured_speed_rad_s(), held * 1e-3, 1e-12);
    // TPDO1 carries the frozen value; no EMCY (the electronics cannot know).
    bool tpdo1 = false;
    for (const can_frame& f : tx) {
      EXPECT_NE(f.can_id, 0x091u) << hex(f);
      if (f.can_id == 0x191u) {
        tpdo1 = true;
        int32_t v = 0;
        std::memcpy(&v, f.data, 4);  // little-endian host
        EXPECT_EQ(v, held);
      }
    }
    EXPECT_TRUE(tpdo1);
    // The physics goes on at the true speed.
    EXPECT_NEAR(r.model.friction_torque_Nm(),
                p.coulomb_friction_Nm * std::tanh(w_sync / 0.05) +
                    p.viscous_friction_Nm_s_rad * w_sync,
                1e-15);
  }
  EXPECT_TRUE(r.model.tach_stuck());
  EXPECT_GT(w - w_set, 9.0);  // 0.05 N m on 0.01 kg m^2 for 2 s: +10 rad/s less friction
  // Released: the reading follows the rotor again.
  (void)r.sdo_write(kFault, 4, 0, 1);
  (void)step();
  EXPECT_EQ(r.get<int32_t>(od::kMeasuredSpeed),
            static_cast<int32_t>(std::lround(std::round(w_sync / 0.01) * 10.0)));
  EXPECT_EQ(r.model.counters().fault_tach_stuck, 1u);
}

TEST(RwFault, PowerOffSilencesEveryFrameThenBootsPreOperational) {
  const auto p = base_params();
  const double J = 0.01, dt = 0.01;  // 100 Hz SYNC
  Rig r(p, dt);
  ASSERT_EQ(r.boot_frames.size(), 1u);
  r.start();
  r.torque(0.05);
  ASSERT_EQ(r.sdo_write(kFault, 2, 2000, 2).size(), 1u);  // a fault the power cycle clears
  double w = 50.0;
  double forced = 0.0;  // != 0: the plant reports this speed (an over-speed while dead)
  auto plant = [&] {
    w += dt / J * r.model.rotor_torque_Nm();
    return forced != 0.0 ? forced : w;
  };
  std::vector<std::pair<int64_t, can_frame>> out;
  r.run_ms(300, plant, out);
  int heartbeats = 0, tpdo1 = 0;
  for (const auto& [t, f] : out) {
    if (f.can_id == 0x711u) ++heartbeats;
    if (f.can_id == 0x191u) ++tpdo1;
  }
  EXPECT_EQ(heartbeats, 3);  // 0x1017 = 100 ms
  EXPECT_EQ(tpdo1, 30);
  EXPECT_GT(r.model.motor_torque_Nm(), 0.04);

  // The cut: not even the answer to the write leaves the device.
  const int64_t t_cut = r.now;
  EXPECT_TRUE(r.sdo_write(kFault, 5, 500, 4).empty());
  EXPECT_FALSE(r.power.on());
  EXPECT_EQ(r.model.counters().fault_power_off, 1u);

  out.clear();
  // Coasting: from the second SYNC after the cut (the first still integrates the last powered
  // period) the rotor slows by the (injected 2 x) friction alone.
  r.run_ms(10, plant, out);
  const double w_a = w;
  r.run_ms(200, plant, out);  // 20 SYNCs, each integrating an unpowered period
  EXPECT_EQ(r.model.motor_torque_Nm(), 0.0);
  EXPECT_EQ(r.model.current_A(), 0.0);
  EXPECT_DOUBLE_EQ(r.model.rotor_torque_Nm(), -r.model.friction_torque_Nm());
  EXPECT_NEAR(r.model.friction_torque_Nm(), 2.0 * (p.coulomb_friction_Nm + 1e-6 * w), 1e-9);
  EXPECT_NEAR(w - w_a, -20 * dt / J * 2.0 * (p.coulomb_friction_Nm + 1e-6 * w), 1e-5);
  EXPECT_LT(w, w_a);
  // Whatever it is sent, it answers nothing: SDO, NMT, RPDO, and an over-speed raises no EMCY.
  EXPECT_TRUE(r.sdo_read(0x1000, 0).empty());
  r.nmt(0x81);
  EXPECT_TRUE(r.frame(F(0x211, {0x50, 0xC3, 0, 0, 0, 0, 0, 0})).empty());
  forced = 700.0;
  r.run_ms(30, plant, out);
  forced = 0.0;
  r.run_ms(259, plant, out);
  EXPECT_EQ(r.now, t_cut + 499'000'000);
  EXPECT_TRUE(out.empty()) << out.size() << " frames, first " << hex(out.front().second);
  EXPECT_FALSE(r.power.on());
  EXPECT_EQ(r.model.counters().powered_off_syncs, 49u);  // 310 .. 790 ms

  // Exactly 500 ms after the cut: the boot-up message, then pre-operational heartbeats only.
  r.run_ms(301, plant, out);
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out[0].first, t_cut + 500'000'000);
  EXPECT_TRUE(FrameIs(out[0].second, 0x711, {0x00}));
  EXPECT_TRUE(r.power.on());
  EXPECT_EQ(r.node.state(), NmtState::pre_operational);
  ASSERT_EQ(out.size(), 4u);
  for (std::size_t i = 1; i < out.size(); ++i) {
    EXPECT_TRUE(FrameIs(out[i].second, 0x711, {0x7F}));
    EXPECT_EQ(out[i].first, t_cut + 500'000'000 + static_cast<int64_t>(i) * 100'000'000);
  }
  // Dictionary defaults as after power-on: the fault object cleared, no command, the
  // configured limits (as the first boot left them).
  EXPECT_EQ(sdo_value(r, kFault, 5), 0u);
  EXPECT_EQ(sdo_value(r, kFault, 2), 1000u);
  EXPECT_EQ(sdo_value(r, 0x2001, 0), 0u);
  EXPECT_EQ(sdo_value(r, od::kMaxTorque, 0), 100000u);
  EXPECT_EQ(sdo_value(r, od::kMaxSpeed, 0), 628000u);
  EXPECT_DOUBLE_EQ(r.model.friction_factor(), 1.0);
  EXPECT_EQ(r.power.cuts(), 1u);
  EXPECT_EQ(r.power.cycles(), 1u);
  EXPECT_EQ(r.model.counters().power_ups, 1u);
  EXPECT_EQ(r.model.counters().powered_off_syncs, 50u);  // and the SYNC at 800 ms, before power-up
  EXPECT_EQ(r.model.counters().faults_injected, 2u);
  EXPECT_EQ(r.model.counters().overspeed_emcys, 0u);
  EXPECT_EQ(r.node.counters().boot_ups, 2u);
  // Started again, it runs as before.
  r.start();
  r.torque(0.05);
  out.clear();
  r.run_ms(20, plant, out);
  bool tpdo = false;
  for (const auto& [t, f] : out) tpdo = tpdo || f.can_id == 0x191u;
  EXPECT_TRUE(tpdo);
  EXPECT_GT(r.model.motor_torque_Nm(), 0.0);
}

TEST(RwFault, OutOfRangeWritesAbortAndChangeNothing) {
  using hil::canopen::test::abort_frame;
  Rig r(base_params(), 0.1);
  r.sync(100.0);
  const double f0 = r.model.friction_torque_Nm();
  struct Case {
    uint8_t sub;
    uint32_t value;
    int size;
  };
  for (const Case c : {Case{1, 2, 1}, Case{1, 255, 1}, Case{2, 60001, 2}, Case{2, 65535, 2},
                       Case{3, 1001, 2}, Case{3, 65535, 2}, Case{4, 2, 1}, Case{4, 0xFF, 1}}) {
    const auto tx = r.sdo_write(kFault, c.sub, c.value, c.size);
    ASSERT_EQ(tx.size(), 1u) << +c.sub;
    EXPECT_TRUE(SameFrame(tx[0], abort_frame(kId, kFault, c.sub, AbortCode::value_range)))
        << +c.sub << " = " << c.value;
  }
  // Wrong sizes and the constant sub-index are refused too.
  EXPECT_TRUE(SameFrame(r.sdo_write(kFault, 2, 50, 1).at(0),
                        abort_frame(kId, kFault, 2, AbortCode::length_mismatch)));
  EXPECT_TRUE(SameFrame(r.sdo_write(kFault, 0, 3, 1).at(0),
                        abort_frame(kId, kFault, 0, AbortCode::read_only)));
  // Nothing changed: the values read back, the physics nominal, nothing counted.
  EXPECT_EQ(sdo_value(r, kFault, 0), 5u);
  EXPECT_EQ(sdo_value(r, kFault, 1), 0u);
  EXPECT_EQ(sdo_value(r, kFault, 2), 1000u);
  EXPECT_EQ(sdo_value(r, kFault, 3), 1000u);
  EXPECT_EQ(sdo_value(r, kFault, 4), 0u);
  EXPECT_EQ(sdo_value(r, kFault, 5), 0u);
  r.sync(100.0);
  EXPECT_EQ(r.model.friction_torque_Nm(), f0);
  EXPECT_FALSE(r.model.seized());
  EXPECT_FALSE(r.model.tach_stuck());
  EXPECT_EQ(r.model.counters().faults_injected, 0u);
  // The range ends are accepted.
  for (const Case c : {Case{2, 60000, 2}, Case{2, 0, 2}, Case{3, 0, 2}, Case{3, 1000, 2},
                       Case{1, 1, 1}, Case{4, 1, 1}}) {
    const auto tx = r.sdo_write(kFault, c.sub, c.value, c.size);
    ASSERT_EQ(tx.size(), 1u);
    EXPECT_TRUE(SameFrame(tx[0], sdo_ok(kFault, c.sub))) << +c.sub << " = " << c.value;
  }
}

TEST(RwFault, FaultsSurviveResetNodeAndNotAPowerCycle) {
  Rig r(base_params(), 0.1);
  r.sync(5.0);
  ASSERT_EQ(r.sdo_write(kFault, 1, 1, 1).size(), 1u);
  ASSERT_EQ(r.sdo_write(kFault, 2, 3000, 2).size(), 1u);
  ASSERT_EQ(r.sdo_write(kFault, 3, 400, 2).size(), 1u);
  ASSERT_EQ(r.sdo_write(kFault, 4, 1, 1).size(), 1u);
  r.sync(7.0);
  EXPECT_EQ(r.get<int32_t>(od::kMeasuredSpeed), 5000);  // frozen at the reading when set
  r.nmt(0x81);                                          // reset node: physical faults stay
  auto tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(FrameIs(tx[0], 0x711, {0x00}));
  EXPECT_EQ(sdo_value(r, kFault, 1), 1u);
  EXPECT_EQ(sdo_value(r, kFault, 2), 3000u);
  EXPECT_EQ(sdo_value(r, kFault, 3), 400u);
  EXPECT_EQ(sdo_value(r, kFault, 4), 1u);
  r.sync(9.0);
  EXPECT_TRUE(r.model.seized());
  EXPECT_TRUE(r.model.tach_stuck());
  EXPECT_EQ(r.get<int32_t>(od::kMeasuredSpeed), 5000);
  EXPECT_DOUBLE_EQ(r.model.friction_factor(), 3.0);
  EXPECT_DOUBLE_EQ(r.model.torque_available(), 0.4);
  // A power cycle clears them all.
  EXPECT_TRUE(r.sdo_write(kFault, 5, 20, 4).empty());
  r.now += 20'000'000;
  EXPECT_TRUE(r.power.update(r.now));
  tx = r.drain();
  ASSERT_EQ(tx.size(), 1u);
  EXPECT_TRUE(FrameIs(tx[0], 0x711, {0x00}));
  for (uint8_t sub = 1; sub <= 5; ++sub) {
    const uint32_t nominal = sub == 2 || sub == 3 ? 1000u : 0u;
    EXPECT_EQ(sdo_value(r, kFault, sub), nominal) << +sub;
  }
  r.sync(9.0);
  EXPECT_FALSE(r.model.seized());
  EXPECT_FALSE(r.model.tach_stuck());
  EXPECT_EQ(r.get<int32_t>(od::kMeasuredSpeed), 9000);
  EXPECT_EQ(r.model.counters().faults_injected, 5u);
}

TEST(RwFault, FaultPathsDoNotAllocate) {
  Rig r(base_params(), 0.02);
  r.start();
  (void)r.drain();
  auto write = [&](uint8_t sub, uint32_t v, uint8_t cmd) {
    (void)r.node.on_frame(F(0x611, {cmd, 0x03, 0x22, sub, static_cast<uint8_t>(v),
                                    static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v >> 16),
                                    static_cast<uint8_t>(v >> 24)}),
                          r.now);
    if (!r.power.update(r.now)) (void)r.power.discard_tx();
  };
  r.torque(0.1);
  double w = 100.0;
  can_frame f{};
  const long before = hil::test::allocations();
  for (int k = 0; k < 1000; ++k) {
    if (k == 100) write(1, 1, 0x2F);
    if (k == 200) write(1, 0, 0x2F);
    if (k == 300) write(2, 5000, 0x2B);
    if (k == 400) write(3, 500, 0x2B);
    if (k == 500) write(4, 1, 0x2F);
    if (k == 600) write(5, 100, 0x23);  // 100 ms off, then the node boots
    if (k == 800) r.start();
    r.sync(w);
    w += 0.02 / 0.01 * r.model.rotor_torque_Nm();
    if (r.power.update(r.now)) {
      r.node.on_tick(r.now);
      while (r.node.tx().pop(f)) {
      }
    } else {
      (void)r.power.discard_tx();
    }
  }
  const long after = hil::test::allocations();
  EXPECT_EQ(after - before, 0) << "allocations in 1000 SYNCs with faults and a power cycle";
  EXPECT_EQ(r.power.cycles(), 1u);
  EXPECT_EQ(r.model.counters().faults_injected, 5u);
  EXPECT_GT(r.model.counters().stall_emcys + r.model.counters().seized_syncs, 0u);
}

// ---- Configuration errors ----------------------------------------------------------------------

TEST(RwModel, RejectsBadParametersAndMisuse) {
  auto p = base_params();
  p.max_torque_Nm = 2.0;  // beyond 0x2200's 1 N m
  EXPECT_THROW(ReactionWheelModel(p, 0.1), std::invalid_argument);
  p = base_params();
  p.motor_time_constant_s = 0.0;
  EXPECT_THROW(ReactionWheelModel(p, 0.1), std::invalid_argument);
  p = base_params();
  p.overtemperature_hysteresis_K = 60.0;  // >= 80 - 20
  EXPECT_THROW(ReactionWheelModel(p, 0.1), std::invalid_argument);
  EXPECT_THROW(ReactionWheelModel(base_params(), 0.0), std::invalid_argument);
  ReactionWheelModel m(base_params(), 0.1);
  EXPECT_THROW(m.configure(), std::logic_error);  // not attached
}

TEST(RwModel, NonFiniteRotorSpeedIsIgnored) {
  Rig r(base_params());
  r.sync(10.0);
  r.sync(std::nan(""));
  EXPECT_EQ(r.get<int32_t>(od::kMeasuredSpeed), 10000);
  EXPECT_EQ(r.model.counters().invalid_rotor_speed, 1u);
}

TEST(RwModel, EdsParsesAndCarriesTheModelObjects) {
  const auto eds = hil::canopen::parse_eds(eds_path());
  for (uint16_t i : {od::kControlMode, od::kTorqueCommand, od::kSpeedCommand, od::kMeasuredSpeed,
                     od::kAppliedTorque, od::kCurrent, od::kTemperature, od::kStatusWord,
                     od::kSaturationCount, od::kMaxTorque, od::kMaxSpeed,
                     od::kFaultInjection}) {
    EXPECT_NE(eds.find(i), nullptr) << std::hex << i;
  }
  auto dict = hil::canopen::build_object_dictionary(eds, kId);
  EXPECT_TRUE(hil::canopen::check_against_eds(dict, eds, kId).empty());
}

// ---- yaml ------------------------------------------------------------------------------------

TEST(RwParams, LoadsTheRepositoryFile) {
  const auto root =
      YamlReader::load_file(hil::test::source_path("config/devices/reaction_wheel.yaml"));
  const ReactionWheelParams p = hil::rw_driver::load_reaction_wheel_params(root.at("model"));
  // The values the brief's criteria depend on.
  EXPECT_GE(p.torque_constant_Nm_A * p.max_current_A, 0.2);  // the 0.2 N m wheel keeps its torque
  EXPECT_GE(p.coulomb_friction_Nm, 1e-4);
  EXPECT_LE(p.coulomb_friction_Nm, 5e-4);
  EXPECT_LE(p.viscous_friction_Nm_s_rad, 2e-6);
  EXPECT_GE(p.motor_time_constant_s, 0.01);
  EXPECT_LE(p.motor_time_constant_s, 0.02);
  EXPECT_LE(p.tach_resolution_rad_s, 0.01);
  // The spacecraft fields are not in the file: defaults, for the runtime to fill.
  EXPECT_DOUBLE_EQ(p.max_torque_Nm, ReactionWheelParams{}.max_torque_Nm);
  // Continuous 0.2 N m does not reach the over-temperature limit.
  const double i = 0.2 / p.torque_constant_Nm_A;
  EXPECT_LT(p.ambient_temperature_C + p.thermal_resistance_K_W * p.winding_resistance_ohm * i * i,
            p.overtemperature_C);
  EXPECT_NO_THROW(ReactionWheelModel(p, 0.1));
}

namespace {
const char* kYaml = R"(model:
  torque_constant_Nm_A: 0.05
  max_current_A: 5.0
  winding_resistance_ohm: 0.6
  motor_time_constant_s: 0.015
  coulomb_friction_Nm: 3.0e-4
  viscous_friction_Nm_s_rad: 1.0e-6
  friction_smoothing_rad_s: 0.05
  tach_resolution_rad_s: 0.01
  current_resolution_A: 0.001
  speed_kp_Nm_s_rad: 0.02
  speed_ki_Nm_rad: 0.01
  thermal_capacity_J_K: 150.0
  thermal_resistance_K_W: 4.0
  ambient_temperature_C: 20.0
  friction_heat_fraction: 0.5
  overtemperature_C: 80.0
  overtemperature_hysteresis_K: 10.0
  overspeed_factor: 1.05
  overcurrent_time_s: 0.2
  seizure_time_constant_s: 0.02
  stall_torque_Nm: 0.01
  stall_speed_rad_s: 0.01
  stall_time_s: 0.1
)";

std::string load_error(const std::string& text, std::string* file) {
  hil::test::TempDir dir;
  const auto path = dir.write("rw.yaml", text);
  *file = path.string();
  try {
    const auto root = YamlReader::load_file(path);
    (void)hil::rw_driver::load_reaction_wheel_params(root.at("model"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}
}  // namespace

TEST(RwParams, MinimalFileLoadsWithItsValues) {
  std::string file;
  EXPECT_EQ(load_error(kYaml, &file), "no error");
  hil::test::TempDir dir;
  const auto root = YamlReader::load_file(dir.write("rw.yaml", replace(kYaml, "0.015", "0.012")));
  EXPECT_DOUBLE_EQ(
      hil::rw_driver::load_reaction_wheel_params(root.at("model")).motor_time_constant_s, 0.012);
}

TEST(RwParams, UnknownKeyNamesFileAndLine) {
  std::string file;
  const std::string msg =
      load_error(replace(kYaml, "coulomb_friction_Nm", "coulomb_fricton_Nm"), &file);
  EXPECT_NE(msg.find(file + ":6: key 'model.coulomb_fricton_Nm': unknown key"), std::string::npos)
      << msg;
}

TEST(RwParams, OutOfRangeNamesFileLineAndKey) {
  std::string file;
  std::string msg = load_error(replace(kYaml, "0.015", "-0.015"), &file);
  EXPECT_NE(msg.find(file + ":5: key 'model.motor_time_constant_s': value -0.015 outside (0"),
            std::string::npos)
      << msg;
  msg = load_error(replace(kYaml, "friction_heat_fraction: 0.5", "friction_heat_fraction: 1.5"),
                   &file);
  EXPECT_NE(msg.find(file + ":16: key 'model.friction_heat_fraction': value 1.5 outside"),
            std::string::npos)
      << msg;
  msg = load_error(
      replace(kYaml, "overtemperature_hysteresis_K: 10.0", "overtemperature_hysteresis_K: 70.0"),
      &file);
  EXPECT_NE(msg.find(file + ":18: key 'model.overtemperature_hysteresis_K': must be below"),
            std::string::npos)
      << msg;
  msg = load_error(replace(kYaml, "max_current_A: 5.0", "max_current_A: lots"), &file);
  EXPECT_NE(msg.find(file + ":3: key 'model.max_current_A': expected a number"), std::string::npos)
      << msg;
}

TEST(RwParams, MissingKeyIsAnError) {
  std::string file;
  const std::string msg = load_error(replace(kYaml, "  overcurrent_time_s: 0.2\n", ""), &file);
  EXPECT_NE(msg.find("missing required key 'model.overcurrent_time_s'"), std::string::npos) << msg;
}

// ---- Real time -----------------------------------------------------------------------------

TEST(RwModel, StepDoesNotAllocate) {
  Rig r(base_params(), 0.02);
  r.start();
  (void)r.drain();
  double w = 0.0;
  can_frame f{};
  uint64_t frames = 0;
  const long before = hil::test::allocations();
  for (int k = 0; k < 1000; ++k) {
    // RPDO1 torque commands of both signs, a speed-mode stretch, over-speed EMCYs on and off.
    const auto cmd = static_cast<int32_t>((k % 200 < 100 ? 1 : -1) * 150000);
    const can_frame rpdo =
        F(0x211, {static_cast<uint8_t>(cmd), static_cast<uint8_t>(cmd >> 8),
                  static_cast<uint8_t>(cmd >> 16), static_cast<uint8_t>(cmd >> 24), 0, 0, 0, 0});
    (void)r.node.on_frame(rpdo, r.now);
    if (k == 500) (void)r.node.od().set<uint8_t>(od::kControlMode, 0, 1);
    if (k == 700) (void)r.node.od().set<uint8_t>(od::kControlMode, 0, 0);
    const double w_plant = (k % 50 == 10) ? 700.0 : w;
    r.sync(w_plant);
    w += 0.02 / 0.01 * r.model.rotor_torque_Nm();
    r.node.on_tick(r.now);
    while (r.node.tx().pop(f)) ++frames;
  }
  const long after = hil::test::allocations();
  EXPECT_EQ(after - before, 0) << "allocations in 1000 SYNCs";
  EXPECT_EQ(r.model.counters().syncs, 1000u);
  EXPECT_GE(frames, 1000u);
  EXPECT_GE(r.model.counters().overspeed_emcys, 10u);
  EXPECT_GT(r.model.counters().torque_limited, 0u);
  EXPECT_EQ(r.model.counters().speed_mode_syncs, 200u);
}
