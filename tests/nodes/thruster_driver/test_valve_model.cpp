// Thruster-valve bank model on the CANopen stack (nodes/thruster_driver/valve_model.hpp):
// pulse impulse against a closed form and an independent ODE integration, minimum on-time,
// clipping, tail carried across windows, cycles, propellant and blow-down, depletion, latch
// valve, each fault mode with its EMCY frame and clear, stopped state, NMT reset, a frame trace
// through a real Node from config/devices/thruster_valve.eds, YAML loader errors, and no
// allocation in step().
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

#include "bus/canopen/eds.hpp"
#include "bus/canopen/node.hpp"
#include "nodes/common/yaml_reader.hpp"
#include "nodes/thruster_driver/valve_model.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"
#include "tests/support/alloc_counter.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hil;
using thruster_driver::ThrusterValveModel;
using thruster_driver::ValveParams;
using thruster_driver::ValveSpec;

namespace {

constexpr uint8_t kId = 0x21;
constexpr double kDt = 0.1;    // [s] SYNC window (10 Hz control)
constexpr double kTol = 1e-9;  // [s] equivalent on-time against the truth
constexpr uint32_t kEmcyCob = 0x80 + kId;

std::filesystem::path source(const char* rel) {
  return std::filesystem::path(HIL_SOURCE_DIR) / rel;
}

// Frame builders and the frame-exact comparison of the CANopen stack's own tests.
using hil::canopen::test::F;
using hil::canopen::test::FrameIs;
using hil::canopen::test::hex;

/// Distinct delays and time constants so that nothing cancels by accident; an (almost)
/// infinite pressurant volume keeps the feed pressure constant to 1e-10.
ValveParams physics_params() {
  ValveParams p;
  p.opening_delay_s = 0.003;
  p.closing_delay_s = 0.006;
  p.rise_time_constant_s = 0.005;
  p.decay_time_constant_s = 0.001;
  p.nominal_thrust_N = 1.0;
  p.isp_s = 200.0;
  p.min_on_time_s = 0.002;
  p.propellant_mass_kg = 1.0;
  p.tank_pressure_Pa = 2.0e6;
  p.pressurant_volume_m3 = 1.0e3;
  p.propellant_density_kg_m3 = 1000.0;
  p.fault_detect_fraction = 0.1;
  p.fault_detect_min_s = 0.0005;
  p.latch_open_at_power_on = true;
  p.valve_count = 4;
  for (auto& v : p.valves) v = ValveSpec{0.5, 1, 0.0, 0.0};
  return p;
}

/// Truth: the chamber level l' = (u - l) / tau integrated with RK4 on a 1 us grid (every
/// switching instant is on the grid), together with its integral. Independent of the model's
/// closed form.
class Truth {
 public:
  Truth(double tau_rise, double tau_decay) : tr_(tau_rise), td_(tau_decay) {}
  /// Poppet open over [t0, t1) [s, absolute], target u_open while open.
  void open(double t0, double t1, double u_open = 1.0) {
    open_.push_back({us(t0), us(t1), u_open});
  }
  /// Integral of l from the current time to t_end [s, absolute].
  double run_to(double t_end) {
    const int64_t end = us(t_end);
    double area = 0.0;
    const double h = 1e-6;
    for (; t_us_ < end; ++t_us_) {
      double u = 0.0;
      for (const auto& o : open_) {
        if (t_us_ >= o.t0 && t_us_ < o.t1) u = o.u;
      }
      const double tau = u >= l_ ? tr_ : td_;
      auto f = [&](double l) { return (u - l) / tau; };
      const double k1 = f(l_), k2 = f(l_ + h / 2 * k1), k3 = f(l_ + h / 2 * k2),
                   k4 = f(l_ + h * k3);
      // Integral of l over the step with the same stages (Simpson on the RK4 trajectory).
      const double l_mid = l_ + h / 2 * (k1 + k2) / 2;  // second-order midpoint estimate
      const double l_new = l_ + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      area += h / 6 * (l_ + 4 * l_mid + l_new);
      l_ = l_new;
    }
    return area;
  }

 private:
  struct Open {
    int64_t t0, t1;
    double u;
  };
  static int64_t us(double t) { return std::llround(t * 1e6); }
  double tr_, td_;
  double l_ = 0.0;
  int64_t t_us_ = 0;
  std::vector<Open> open_;
};

/// Closed form of an isolated pulse from rest: poppet open for T, then a tail of length `tail`
/// (to the end of the window). I / F_nom.
double pulse_closed_form(double T, double tail, double tr, double td) {
  const double reached = 1.0 - std::exp(-T / tr);
  return T - tr * reached + reached * td * (1.0 - std::exp(-tail / td));
}

/// A model on a real Node from the real EDS, started (operational).
struct Bench {
  explicit Bench(const ValveParams& p, double dt = kDt, bool start = true)
      : model(p, dt),
        node(canopen::load_object_dictionary(source("config/devices/thruster_valve.eds"), kId),
             config(), &model) {
    model.attach(node);
    model.configure();
    node.boot(0);
    if (start) (void)node.on_frame(F(0x000, {0x01, kId}), 0);
    drain();
  }
  static canopen::NodeConfig config() {
    canopen::NodeConfig c;
    c.node_id = kId;
    return c;
  }
  void command(std::size_t valve, uint32_t us) {
    ASSERT_EQ(node.od().set<uint32_t>(0x2000, static_cast<uint8_t>(valve + 1), us),
              canopen::AbortCode::none);
  }
  canopen::AbortCode sdo_u8(uint16_t index, uint8_t sub, uint8_t v) {
    const uint8_t b[1] = {v};
    return node.od().write(index, sub, b, canopen::WriteOrigin::sdo);
  }
  canopen::AbortCode sdo_u16(uint16_t index, uint8_t sub, uint16_t v) {
    const uint8_t b[2] = {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8)};
    return node.od().write(index, sub, b, canopen::WriteOrigin::sdo);
  }
  uint32_t u32(uint16_t index, uint8_t sub) const {
    return node.od().get<uint32_t>(index, sub).value_or(0xDEADBEEF);
  }
  uint8_t u8(uint16_t index, uint8_t sub) const {
    return node.od().get<uint8_t>(index, sub).value_or(0xEE);
  }
  /// One SYNC through the node (the node calls step); returns the frames it sent.
  std::vector<can_frame> sync() {
    model.begin_sync(++tick);
    now += 100'000'000;
    (void)node.on_frame(F(0x080, {}), now);
    EXPECT_TRUE(model.synced());
    return drain();
  }
  std::vector<can_frame> drain() {
    std::vector<can_frame> v;
    can_frame f{};
    while (node.tx().pop(f)) v.push_back(f);
    return v;
  }
  static std::vector<can_frame> emcys(const std::vector<can_frame>& frames) {
    std::vector<can_frame> v;
    for (const auto& f : frames) {
      if (f.can_id == kEmcyCob) v.push_back(f);
    }
    return v;
  }

  ThrusterValveModel model;
  canopen::Node node;
  uint64_t tick = 0;
  int64_t now = 0;
};

}  // namespace

// --- pulse physics ------------------------------------------------------------------------------

TEST(ValveModel, SinglePulseImpulseMatchesClosedFormAndOde) {
  const ValveParams p = physics_params();
  Bench b(p);
  b.command(0, 20000);  // 20 ms: poppet open 3 .. 26 ms
  b.sync();
  const double T = 0.020 + p.closing_delay_s - p.opening_delay_s;
  const double closed =
      pulse_closed_form(T, kDt - 0.026, p.rise_time_constant_s, p.decay_time_constant_s);
  Truth truth(p.rise_time_constant_s, p.decay_time_constant_s);
  truth.open(0.003, 0.026);
  const double ode = truth.run_to(kDt);
  EXPECT_NEAR(b.model.delivered_on_time_s(0), closed, 1e-12);
  EXPECT_NEAR(b.model.delivered_on_time_s(0), ode, kTol);
  // Not the commanded 20 ms: the delays and the unequal time constants change the impulse.
  EXPECT_GT(std::abs(b.model.delivered_on_time_s(0) - 0.020), 5e-4);
  EXPECT_EQ(b.model.thrust_N(0), 0.5);
  EXPECT_EQ(b.u32(0x2100, 1), static_cast<uint32_t>(std::lround(closed * 1e6)));
  EXPECT_NEAR(b.model.counters().impulse_Ns, 0.5 * closed, 1e-12);
  EXPECT_EQ(b.model.counters().commands, 1u);
  EXPECT_EQ(b.u32(0x2000, 1), 0u) << "a command is one firing";
  for (std::size_t v = 1; v < thruster_driver::kMaxValves; ++v) {
    EXPECT_EQ(b.model.delivered_on_time_s(v), 0.0) << v;
  }
  // No new command: only the (negligible) remainder of the tail.
  b.sync();
  EXPECT_LT(b.model.delivered_on_time_s(0), 1e-12);
  EXPECT_EQ(b.model.counters().cycles[0], 1u);
}

TEST(ValveModel, DatasheetParamsKeepTheImpulseBit) {
  // The shipped parameters (equal delays, equal time constants): impulse = F * on-time for
  // any pulse that ends inside the window, as the paper scenarios assume.
  const auto yaml = config::YamlReader::load_file(source("config/devices/thruster_valve.yaml"));
  ValveParams p = thruster_driver::load_valve_params(yaml.at("model"));
  p.valve_count = 3;
  for (auto& v : p.valves) v = ValveSpec{0.25, 2, 65.0, 0.004};
  Bench b(p);
  b.command(0, 4000);
  b.command(1, 10000);
  b.command(2, 30000);
  b.sync();
  EXPECT_NEAR(b.model.delivered_on_time_s(0), 0.004, kTol);
  EXPECT_NEAR(b.model.delivered_on_time_s(1), 0.010, kTol);
  EXPECT_NEAR(b.model.delivered_on_time_s(2), 0.030, kTol);
  EXPECT_NEAR(b.model.counters().impulse_Ns, 2 * 0.25 * 0.044, 1e-9);
}

TEST(ValveModel, BelowMinimumOnTimeIsNotFired) {
  ValveParams p = physics_params();
  p.valves[1].min_on_time_s = 0.004;  // the spacecraft's thruster minimum on valve 2
  Bench b(p);
  ASSERT_EQ(b.u32(0x2001, 0), 2000u) << "configure() writes min_on_time_s";
  b.command(0, 1999);
  b.command(1, 3000);  // above 0x2001, below the thruster's own 4 ms
  b.sync();
  EXPECT_EQ(b.model.delivered_on_time_s(0), 0.0);
  EXPECT_EQ(b.model.delivered_on_time_s(1), 0.0);
  EXPECT_EQ(b.model.counters().below_min, 2u);
  EXPECT_EQ(b.model.counters().cycles[0], 0u);
  b.command(0, 2000);
  b.command(1, 4000);
  b.sync();
  EXPECT_GT(b.model.delivered_on_time_s(0), 0.0);
  EXPECT_GT(b.model.delivered_on_time_s(1), 0.0);
  EXPECT_EQ(b.model.counters().below_min, 2u);
  // The master raises the device minimum by SDO.
  const uint8_t v[4] = {0x88, 0x13, 0, 0};  // 5000 us
  ASSERT_EQ(b.node.od().write(0x2001, 0, v, canopen::WriteOrigin::sdo), canopen::AbortCode::none);
  b.sync();  // the tails
  b.command(0, 4500);
  b.sync();
  EXPECT_LT(b.model.delivered_on_time_s(0), 1e-12) << "only the remnant of the earlier tail";
  EXPECT_EQ(b.model.counters().below_min, 3u);
  EXPECT_EQ(b.model.counters().commands, 5u);
}

TEST(ValveModel, CommandLongerThanTheWindowIsClipped) {
  const ValveParams p = physics_params();
  Bench b(p);
  b.command(0, 150000);  // 150 ms in a 100 ms window: coil on over the whole window
  b.sync();
  EXPECT_EQ(b.model.counters().clipped, 1u);
  Truth truth(p.rise_time_constant_s, p.decay_time_constant_s);
  truth.open(0.003, kDt + p.closing_delay_s);  // closes 6 ms into the next window
  EXPECT_NEAR(b.model.delivered_on_time_s(0), truth.run_to(kDt), kTol);
  b.sync();
  EXPECT_NEAR(b.model.delivered_on_time_s(0), truth.run_to(2 * kDt), kTol);
  // The command limit of the EDS (0x2000 HighLimit 1000000 us) is the SDO/PDO-level limit.
  const uint8_t too_long[4] = {0x41, 0x42, 0x0F, 0x00};  // 1000001 us
  EXPECT_EQ(b.node.od().write(0x2000, 1, too_long, canopen::WriteOrigin::sdo),
            canopen::AbortCode::value_range);
}

TEST(ValveModel, TailIsCarriedIntoTheNextWindow) {
  const ValveParams p = physics_params();
  Bench b(p);
  b.command(0, 97000);  // poppet open 3 .. 103 ms: 3 ms of opening and the tail in window 2
  b.sync();
  const double w1 = b.model.delivered_on_time_s(0);
  b.sync();
  const double w2 = b.model.delivered_on_time_s(0);
  Truth truth(p.rise_time_constant_s, p.decay_time_constant_s);
  truth.open(0.003, 0.103);
  EXPECT_NEAR(w1, truth.run_to(kDt), kTol);
  EXPECT_NEAR(w2, truth.run_to(2 * kDt), kTol);
  EXPECT_GT(w2, 0.003) << "the carried part is delivered in window 2";
  const double total =
      pulse_closed_form(0.100, 0.097, p.rise_time_constant_s, p.decay_time_constant_s);
  EXPECT_NEAR(w1 + w2, total, kTol);
  EXPECT_EQ(b.u32(0x2100, 1), static_cast<uint32_t>(std::lround(w2 * 1e6)));
  EXPECT_EQ(b.model.counters().cycles[0], 1u);
}

TEST(ValveModel, CycleCounterCountsOpenings) {
  const ValveParams p = physics_params();
  Bench b(p);
  for (int i = 0; i < 3; ++i) {  // three isolated pulses on valve 1
    b.command(0, 10000);
    if (i == 0) b.command(1, 30000);
    b.sync();
  }
  for (int i = 0; i < 3; ++i) {  // valve 3 commanded for three full windows: one opening
    b.command(2, 100000);
    b.sync();
  }
  EXPECT_EQ(b.model.counters().cycles[0], 3u);
  EXPECT_EQ(b.model.counters().cycles[1], 1u);
  EXPECT_EQ(b.model.counters().cycles[2], 1u);
  EXPECT_EQ(b.u32(0x2101, 1), 3u);
  EXPECT_EQ(b.u32(0x2101, 2), 1u);
  EXPECT_EQ(b.u32(0x2101, 3), 1u);
  EXPECT_EQ(b.u32(0x2101, 4), 0u);
  // Continuous firing keeps the valve open: window 3 of valve 3 is a full-open window.
  Truth truth(p.rise_time_constant_s, p.decay_time_constant_s);
  truth.open(0.003, 3 * kDt + p.closing_delay_s);
  (void)truth.run_to(2 * kDt);
  EXPECT_NEAR(b.model.delivered_on_time_s(2), truth.run_to(3 * kDt), kTol);

  // Opening slower than closing: the poppet closes between back-to-back windows.
  ValveParams q = physics_params();
  q.opening_delay_s = 0.006;
  q.closing_delay_s = 0.003;
  Bench c(q);
  for (int i = 0; i < 3; ++i) {
    c.command(0, 100000);
    c.sync();
  }
  EXPECT_EQ(c.model.counters().cycles[0], 3u);
}

// --- propellant ---------------------------------------------------------------------------------

TEST(ValveModel, PropellantIsImpulseOverIspG0) {
  ValveParams p = physics_params();
  p.valves[0] = ValveSpec{0.5, 1, 0.0, 0.0};    // device Isp (200 s)
  p.valves[1] = ValveSpec{0.25, 2, 65.0, 0.0};  // a couple with the spacecraft's Isp
  Bench b(p);
  double impulse = 0.0, propellant = 0.0;
  const uint32_t cmds[4][2] = {{20000, 50000}, {97000, 0}, {0, 100000}, {4000, 2500}};
  for (const auto& c : cmds) {
    b.command(0, c[0]);
    b.command(1, c[1]);
    b.sync();
    const double i0 = 0.5 * b.model.delivered_on_time_s(0);
    const double i1 = 2 * 0.25 * b.model.delivered_on_time_s(1);
    impulse += i0 + i1;
    propellant += i0 / (200.0 * 9.80665) + i1 / (65.0 * 9.80665);
  }
  ASSERT_GT(propellant, 1e-4);
  EXPECT_NEAR(b.model.counters().impulse_Ns, impulse, 1e-12);
  EXPECT_NEAR(b.model.counters().propellant_used_kg, propellant, 1e-9 * propellant);
  EXPECT_NEAR(b.model.propellant_kg(), 1.0 - propellant, 1e-12);
  EXPECT_EQ(b.u32(0x2300, 0), static_cast<uint32_t>(std::lround((1.0 - propellant) * 1e6)));
}

TEST(ValveModel, BlowDownPressureScalesThrust) {
  ValveParams p = physics_params();
  p.pressurant_volume_m3 = 1.0e-6;  // 1 mL of gas: the pressure falls visibly
  p.valves[0] = ValveSpec{10.0, 1, 100.0, 0.0};
  Bench b(p);
  EXPECT_EQ(b.u32(0x2301, 0), 2000000u);
  b.command(0, 50000);
  b.sync();
  const double first = b.model.delivered_on_time_s(0);
  const double used = b.model.counters().propellant_used_kg;
  const double p_expected = 2.0e6 * 1e-6 / (1e-6 + used / 1000.0);
  EXPECT_NEAR(b.model.tank_pressure_Pa(), p_expected, 1e-6);
  EXPECT_EQ(b.u32(0x2301, 0), static_cast<uint32_t>(std::lround(p_expected)));
  ASSERT_LT(p_expected, 0.9 * 2.0e6);
  b.command(0, 50000);
  b.sync();
  EXPECT_NEAR(b.model.delivered_on_time_s(0) / first, p_expected / 2.0e6, 1e-9);
}

TEST(ValveModel, DepletionStopsThrustAndRaisesEmcy) {
  ValveParams p = physics_params();
  p.propellant_mass_kg = 9e-5;  // 90 mg: 0.177 N s at Isp 200 s, 0.353 s at 0.5 N
  Bench b(p);
  const double available_s = 9e-5 * 200.0 * 9.80665 / 0.5;
  double total = 0.0;
  std::vector<can_frame> emcy;
  int windows = 0;
  while (!b.model.depleted() && windows < 10) {
    b.command(0, 100000);
    const auto e = Bench::emcys(b.sync());
    emcy.insert(emcy.end(), e.begin(), e.end());
    total += b.model.delivered_on_time_s(0);
    ++windows;
  }
  ASSERT_TRUE(b.model.depleted());
  EXPECT_EQ(windows, 4);
  EXPECT_NEAR(total, available_s, 1e-9 * available_s);
  EXPECT_NEAR(b.model.counters().propellant_used_kg, 9e-5, 1e-15);
  EXPECT_EQ(b.u32(0x2300, 0), 0u);
  // 0xFF01, register generic + manufacturer, valves fired 0x01, 90 mg used.
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_TRUE(FrameIs(emcy[0], kEmcyCob, {0x01, 0xFF, 0x81, 0x01, 0x5A, 0x00, 0x00, 0x00}));
  EXPECT_EQ(b.node.od().get<uint8_t>(0x1001, 0), 0x81);
  // Empty: a command delivers nothing, no further EMCY, no fault flagged.
  b.command(0, 50000);
  const auto frames = b.sync();
  EXPECT_EQ(b.model.delivered_on_time_s(0), 0.0);
  EXPECT_TRUE(Bench::emcys(frames).empty());
  EXPECT_EQ(b.model.fault_mask(), 0);
  EXPECT_EQ(b.model.counters().unfed, 1u);
}

TEST(ValveModel, LatchClosedStopsThrust) {
  const ValveParams p = physics_params();
  Bench b(p);
  EXPECT_EQ(b.u8(0x2200, 0), 1) << "latch_open_at_power_on";
  ASSERT_EQ(b.sdo_u8(0x2201, 0, 0), canopen::AbortCode::none);
  b.command(0, 20000);
  b.sync();
  EXPECT_FALSE(b.model.latch_open());
  EXPECT_EQ(b.u8(0x2200, 0), 0);
  EXPECT_EQ(b.model.delivered_on_time_s(0), 0.0);
  EXPECT_EQ(b.model.propellant_kg(), 1.0);
  EXPECT_EQ(b.model.counters().unfed, 1u);
  EXPECT_EQ(b.model.fault_mask(), 0) << "nothing flows: no fault can be seen";
  EXPECT_EQ(b.sdo_u8(0x2201, 0, 2), canopen::AbortCode::value_range);
  ASSERT_EQ(b.sdo_u8(0x2201, 0, 1), canopen::AbortCode::none);
  b.command(0, 20000);
  b.sync();
  EXPECT_EQ(b.u8(0x2200, 0), 1);
  EXPECT_NEAR(b.model.delivered_on_time_s(0),
              pulse_closed_form(0.023, 0.074, p.rise_time_constant_s, p.decay_time_constant_s),
              1e-12);
}

// --- faults -------------------------------------------------------------------------------------

TEST(ValveModel, StuckClosedRaisesEmcyAndClears) {
  const ValveParams p = physics_params();
  Bench b(p);
  ASSERT_EQ(b.sdo_u8(0x2203, 1, 0x01), canopen::AbortCode::none);
  b.command(0, 20000);
  auto e = Bench::emcys(b.sync());
  EXPECT_EQ(b.model.delivered_on_time_s(0), 0.0);
  EXPECT_EQ(b.model.fault_mask(), 0x01);
  EXPECT_EQ(b.u8(0x2202, 0), 0x01);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_TRUE(FrameIs(e[0], kEmcyCob, {0x00, 0x50, 0x01, 0x01, 0x01, 0x00, 0x00, 0x00}));
  EXPECT_EQ(b.model.counters().faults_detected, 1u);
  EXPECT_EQ(b.model.counters().cycles[0], 1u) << "the drive pulse is counted";
  // Unused, the valve shows nothing: the fault stays, no new frame.
  e = Bench::emcys(b.sync());
  EXPECT_TRUE(e.empty());
  EXPECT_EQ(b.model.fault_mask(), 0x01);
  // Repaired: the next firing agrees, the fault clears.
  ASSERT_EQ(b.sdo_u8(0x2203, 1, 0x00), canopen::AbortCode::none);
  b.command(0, 20000);
  e = Bench::emcys(b.sync());
  EXPECT_GT(b.model.delivered_on_time_s(0), 0.0);
  EXPECT_EQ(b.model.fault_mask(), 0);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_TRUE(FrameIs(e[0], kEmcyCob, {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}));
}

TEST(ValveModel, StuckOpenRaisesEmcyAndClears) {
  const ValveParams p = physics_params();
  Bench b(p);
  ASSERT_EQ(b.sdo_u8(0x2203, 2, 0x04), canopen::AbortCode::none);  // valve 3
  auto e = Bench::emcys(b.sync());                                 // no command at all
  Truth truth(p.rise_time_constant_s, p.decay_time_constant_s);
  truth.open(0.0, kDt);
  EXPECT_NEAR(b.model.delivered_on_time_s(2), truth.run_to(kDt), kTol);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_TRUE(FrameIs(e[0], kEmcyCob, {0x00, 0x50, 0x01, 0x04, 0x00, 0x04, 0x00, 0x00}));
  EXPECT_GT(b.model.propellant_kg(), 0.0);
  EXPECT_LT(b.model.propellant_kg(), 1.0);
  // Repaired: the tail still flows in the next window (flagged), then the valve is quiet.
  ASSERT_EQ(b.sdo_u8(0x2203, 2, 0x00), canopen::AbortCode::none);
  e = Bench::emcys(b.sync());
  EXPECT_GT(b.model.delivered_on_time_s(2), p.fault_detect_min_s);
  EXPECT_TRUE(e.empty());
  EXPECT_EQ(b.model.fault_mask(), 0x04);
  e = Bench::emcys(b.sync());
  EXPECT_EQ(b.model.fault_mask(), 0);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_TRUE(FrameIs(e[0], kEmcyCob, {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}));
}

TEST(ValveModel, DegradedValveScalesThrustAndIsDetectedAboveTheThreshold) {
  const ValveParams p = physics_params();
  Bench b(p);
  const double healthy =
      pulse_closed_form(0.023, 0.074, p.rise_time_constant_s, p.decay_time_constant_s);
  ASSERT_EQ(b.sdo_u8(0x2203, 3, 0x02), canopen::AbortCode::none);  // valve 2
  ASSERT_EQ(b.sdo_u16(0x2203, 4, 50), canopen::AbortCode::none);   // 5 %: below 10 %
  b.command(1, 20000);
  auto e = Bench::emcys(b.sync());
  EXPECT_NEAR(b.model.delivered_on_time_s(1), 0.95 * healthy, 1e-12);
  EXPECT_TRUE(e.empty());
  EXPECT_EQ(b.model.fault_mask(), 0);
  ASSERT_EQ(b.sdo_u16(0x2203, 4, 500), canopen::AbortCode::none);
  EXPECT_EQ(b.sdo_u16(0x2203, 4, 1001), canopen::AbortCode::value_range);
  b.command(1, 20000);
  e = Bench::emcys(b.sync());
  EXPECT_NEAR(b.model.delivered_on_time_s(1), 0.5 * healthy, 1e-9);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_TRUE(FrameIs(e[0], kEmcyCob, {0x00, 0x50, 0x01, 0x02, 0x02, 0x00, 0x00, 0x00}));
  // A second fault changes the mask: the EMCY is sent again with the new bytes.
  ASSERT_EQ(b.sdo_u8(0x2203, 2, 0x08), canopen::AbortCode::none);  // valve 4 stuck open
  b.command(1, 20000);
  e = Bench::emcys(b.sync());
  ASSERT_EQ(e.size(), 1u);
  EXPECT_TRUE(FrameIs(e[0], kEmcyCob, {0x00, 0x50, 0x01, 0x0A, 0x02, 0x08, 0x00, 0x00}));
  EXPECT_EQ(b.model.counters().faults_detected, 2u);
}

TEST(ValveModel, LeakFlowsThroughAClosedValveUntilTheLatchShuts) {
  const ValveParams p = physics_params();
  Bench b(p);
  ASSERT_EQ(b.sdo_u8(0x2203, 5, 0x01), canopen::AbortCode::none);   // valve 1 leaks
  ASSERT_EQ(b.sdo_u16(0x2203, 6, 200), canopen::AbortCode::none);  // 20 % of the nominal flow
  EXPECT_EQ(b.sdo_u16(0x2203, 6, 1001), canopen::AbortCode::value_range);
  std::vector<can_frame> e;
  for (int i = 0; i < 5; ++i) {
    auto got = Bench::emcys(b.sync());  // never commanded
    e.insert(e.end(), got.begin(), got.end());
  }
  // After the chamber's lag, 20 % of a full window per window (the tank barely drained).
  EXPECT_NEAR(b.model.delivered_on_time_s(0), 0.2 * kDt, 0.2 * kDt * 0.01);
  ASSERT_EQ(e.size(), 1u) << "flagged once, as delivering more than commanded";
  EXPECT_TRUE(FrameIs(e[0], kEmcyCob, {0x00, 0x50, 0x01, 0x01, 0x00, 0x01, 0x00, 0x00}));
  EXPECT_EQ(b.model.delivered_on_time_s(1), 0.0) << "the other valves are untouched";
  // The latch valve shut: the leak stops once the chamber has emptied.
  ASSERT_EQ(b.sdo_u8(0x2201, 0, 0), canopen::AbortCode::none);
  (void)b.sync();
  (void)b.sync();
  EXPECT_LT(b.model.delivered_on_time_s(0), 1e-6);
}

// --- node states --------------------------------------------------------------------------------

TEST(ValveModel, StoppedFiresNothingButTheTailDecays) {
  const ValveParams p = physics_params();
  Bench b(p);
  b.command(0, 97000);
  b.sync();
  (void)b.node.on_frame(F(0x000, {0x02, kId}), b.now);  // NMT stop
  ASSERT_EQ(b.node.state(), canopen::NmtState::stopped);
  b.drain();
  b.command(0, 20000);
  b.model.begin_sync(++b.tick);
  (void)b.node.on_frame(F(0x080, {}), b.now);
  ASSERT_FALSE(b.model.synced()) << "a stopped node does not process SYNC";
  b.model.step(b.tick, false, b.now);  // what the runtime does then
  Truth truth(p.rise_time_constant_s, p.decay_time_constant_s);
  truth.open(0.003, 0.103);
  (void)truth.run_to(kDt);
  EXPECT_NEAR(b.model.delivered_on_time_s(0), truth.run_to(2 * kDt), kTol);
  EXPECT_EQ(b.model.counters().ignored, 1u);
  EXPECT_EQ(b.model.counters().stopped_windows, 1u);
  EXPECT_EQ(b.model.counters().cycles[0], 1u);
  EXPECT_EQ(b.u32(0x2000, 1), 0u) << "the stopped drive discards the command";
  b.model.step(++b.tick, false, b.now);
  EXPECT_LT(b.model.delivered_on_time_s(0), 1e-12);
  EXPECT_TRUE(b.drain().empty());
}

TEST(ValveModel, ResetNodeKeepsTheDeviceState) {
  const ValveParams p = physics_params();
  Bench b(p);
  ASSERT_EQ(b.sdo_u8(0x2203, 1, 0x01), canopen::AbortCode::none);
  b.command(0, 20000);
  b.command(1, 20000);
  ASSERT_EQ(Bench::emcys(b.sync()).size(), 1u);
  const uint32_t mg = b.u32(0x2300, 0);
  ASSERT_LT(mg, 1000000u);
  const auto frames = [&] {
    (void)b.node.on_frame(F(0x000, {0x81, kId}), b.now);  // NMT reset node
    return b.drain();
  }();
  ASSERT_FALSE(frames.empty());
  EXPECT_TRUE(FrameIs(frames.back(), 0x700 + kId, {0x00}));
  EXPECT_EQ(b.u32(0x2300, 0), mg) << "not the EDS default 4000000";
  EXPECT_EQ(b.u8(0x2201, 0), 1) << "the latch valve keeps its position";
  EXPECT_EQ(b.u8(0x2203, 1), 0x01) << "a stuck valve stays stuck";
  EXPECT_EQ(b.u32(0x2101, 2), 1u);
  EXPECT_EQ(b.u32(0x2001, 0), 2000u);
  // Pre-operational: SYNC and EMCY run; the still-active fault is reported again.
  const auto e = Bench::emcys(b.sync());
  ASSERT_EQ(e.size(), 1u);
  EXPECT_TRUE(FrameIs(e[0], kEmcyCob, {0x00, 0x50, 0x01, 0x01, 0x01, 0x00, 0x00, 0x00}));
}

// --- frames through a real node -----------------------------------------------------------------

TEST(ValveModel, FrameTraceThroughNodeFromEds) {
  const auto yaml = config::YamlReader::load_file(source("config/devices/thruster_valve.yaml"));
  ValveParams p = thruster_driver::load_valve_params(yaml.at("model"));
  p.valve_count = 2;
  for (auto& v : p.valves) v = ValveSpec{0.25, 2, 65.0, 0.004};  // six-jet couples
  ThrusterValveModel model(p, kDt);
  canopen::NodeConfig cfg;
  cfg.node_id = kId;
  canopen::Node node(
      canopen::load_object_dictionary(source("config/devices/thruster_valve.eds"), kId), cfg,
      &model);
  model.attach(node);
  model.configure();
  auto drain = [&] {
    std::vector<can_frame> v;
    can_frame f{};
    while (node.tx().pop(f)) v.push_back(f);
    return v;
  };
  node.boot(0);
  auto out = drain();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x721, {0x00}));

  (void)node.on_frame(F(0x000, {0x01, kId}), 1'000'000);
  EXPECT_EQ(node.state(), canopen::NmtState::operational);
  EXPECT_TRUE(drain().empty());

  // RPDO1: valve 1 20000 us, valve 2 10000 us; applied at the SYNC.
  (void)node.on_frame(F(0x221, {0x20, 0x4E, 0x00, 0x00, 0x10, 0x27, 0x00, 0x00}), 2'000'000);
  model.begin_sync(1);
  (void)node.on_frame(F(0x080, {}), 100'000'000);
  ASSERT_TRUE(model.synced());
  out = drain();
  ASSERT_EQ(out.size(), 4u);
  EXPECT_TRUE(FrameIs(out[0], 0x1A1, {0x20, 0x4E, 0x00, 0x00, 0x10, 0x27, 0x00, 0x00}));
  EXPECT_TRUE(FrameIs(out[1], 0x2A1, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(out[2], 0x3A1, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(FrameIs(out[3], 0x4A1, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_NEAR(model.delivered_on_time_s(0), 0.020, kTol);
  EXPECT_NEAR(model.delivered_on_time_s(1), 0.010, kTol);
  EXPECT_EQ(model.thrust_N(0), 0.25);
  EXPECT_NEAR(model.counters().impulse_Ns, 2 * 0.25 * 0.030, 1e-9);

  // Fault injection by SDO (expedited download of 0x2203 sub1 = 0x02: valve 2 stuck closed).
  (void)node.on_frame(F(0x621, {0x2F, 0x03, 0x22, 0x01, 0x02, 0x00, 0x00, 0x00}), 150'000'000);
  out = drain();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(FrameIs(out[0], 0x5A1, {0x60, 0x03, 0x22, 0x01, 0x00, 0x00, 0x00, 0x00}));

  (void)node.on_frame(F(0x221, {0x00, 0x00, 0x00, 0x00, 0x10, 0x27, 0x00, 0x00}), 160'000'000);
  model.begin_sync(2);
  (void)node.on_frame(F(0x080, {}), 200'000'000);
  out = drain();
  ASSERT_EQ(out.size(), 5u);
  EXPECT_TRUE(FrameIs(out[0], 0x0A1, {0x00, 0x50, 0x01, 0x02, 0x02, 0x00, 0x00, 0x00}));
  EXPECT_TRUE(FrameIs(out[1], 0x1A1, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(node.od().get<uint8_t>(0x2202, 0), 0x02);
}

TEST(ValveModel, EdsHasTheFaultInjectionObject) {
  const canopen::Eds eds = canopen::parse_eds(source("config/devices/thruster_valve.eds"));
  const canopen::EdsObject* o = eds.find(0x2203);
  ASSERT_NE(o, nullptr);
  EXPECT_EQ(o->type, canopen::ObjectType::record);
  ASSERT_EQ(o->subs.size(), 7u);
  for (std::size_t i = 1; i < 7; ++i) {
    EXPECT_EQ(o->subs[i].access, canopen::Access::rw) << i;
    EXPECT_FALSE(o->subs[i].pdo_mapping) << i;
  }
  for (std::size_t i : {4u, 6u}) {  // the per-mille values: degradation, leak flow
    EXPECT_EQ(o->subs[i].type, canopen::DataType::unsigned16) << i;
    EXPECT_EQ(o->subs[i].high_limit, "1000") << i;
  }
  // The PDO layouts the gateway relies on are unchanged.
  canopen::ObjectDictionary od = canopen::build_object_dictionary(eds, kId);
  EXPECT_EQ(od.get<uint32_t>(0x1600, 1), 0x20000120u);
  EXPECT_EQ(od.get<uint32_t>(0x1603, 2), 0x20000820u);
  EXPECT_EQ(od.get<uint32_t>(0x1A00, 1), 0x21000120u);
  EXPECT_EQ(od.get<uint32_t>(0x1A03, 2), 0x21000820u);
}

// --- configuration errors -----------------------------------------------------------------------

namespace {
const char* kGoodModel = R"(model:
  opening_delay_s: 0.005
  closing_delay_s: 0.005
  rise_time_constant_s: 0.004
  decay_time_constant_s: 0.004
  nominal_thrust_N: 1.0
  isp_s: 220.0
  min_on_time_s: 0.002
  propellant_mass_kg: 4.0
  tank_pressure_Pa: 2.2e6
  pressurant_volume_m3: 1.33e-3
  propellant_density_kg_m3: 1004.0
  fault_detect_fraction: 0.1
  fault_detect_min_s: 0.0005
  latch_open_at_power_on: true
)";

std::string load_error(const std::string& text) {
  test::TempDir dir;
  const auto file = dir.write("valve.yaml", text);
  try {
    (void)thruster_driver::load_valve_params(config::YamlReader::load_file(file).at("model"));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}
}  // namespace

TEST(ValveModel, LoaderReadsTheShippedFile) {
  const auto yaml = config::YamlReader::load_file(source("config/devices/thruster_valve.yaml"));
  const ValveParams p = thruster_driver::load_valve_params(yaml.at("model"));
  EXPECT_EQ(p.opening_delay_s, 0.005);
  EXPECT_EQ(p.closing_delay_s, 0.005);
  EXPECT_EQ(p.isp_s, 220.0);
  EXPECT_EQ(p.propellant_mass_kg, 4.0);
  EXPECT_EQ(p.tank_pressure_Pa, 2.2e6);
  EXPECT_TRUE(p.latch_open_at_power_on);
  EXPECT_EQ(p.valve_count, thruster_driver::kMaxValves);
  EXPECT_EQ(p.valves[7].thrust_N, 1.0);
  EXPECT_EQ(load_error(kGoodModel), "");
}

TEST(ValveModel, LoaderErrorsNameFileLineAndKey) {
  std::string e = load_error(replaced(kGoodModel, "opening_delay_s", "opening_dely_s"));
  EXPECT_NE(e.find("valve.yaml:2: key 'model.opening_dely_s': unknown key"), std::string::npos)
      << e;
  e = load_error(replaced(kGoodModel, "closing_delay_s: 0.005", "closing_delay_s: 0.2"));
  EXPECT_NE(e.find("valve.yaml:3: key 'model.closing_delay_s': value 0.2 outside [0, 0.05]"),
            std::string::npos)
      << e;
  e = load_error(replaced(kGoodModel, "isp_s: 220.0", "isp_s: fast"));
  EXPECT_NE(e.find("key 'model.isp_s'"), std::string::npos) << e;
  e = load_error(replaced(kGoodModel, "  fault_detect_fraction: 0.1\n", ""));
  EXPECT_NE(e.find("fault_detect_fraction"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
  e = load_error(replaced(kGoodModel, "fault_detect_fraction: 0.1", "fault_detect_fraction: 1"));
  EXPECT_NE(e.find("outside (0, 1)"), std::string::npos) << e;
  e = load_error(replaced(kGoodModel, "propellant_mass_kg: 4.0", "propellant_mass_kg: 0"));
  EXPECT_NE(e.find("model.propellant_mass_kg"), std::string::npos) << e;
  e = load_error(replaced(kGoodModel, "latch_open_at_power_on: true", "latch_open_at_power_on: 2"));
  EXPECT_NE(e.find("model.latch_open_at_power_on"), std::string::npos) << e;
}

TEST(ValveModel, ConstructorAndConfigureRejectBadSetups) {
  ValveParams p = physics_params();
  EXPECT_THROW((void)ThrusterValveModel(p, 0.0), std::invalid_argument);
  EXPECT_THROW((void)ThrusterValveModel(p, 0.004), std::invalid_argument);  // delay >= period
  p.valve_count = 0;
  EXPECT_THROW((void)ThrusterValveModel(p, kDt), std::invalid_argument);
  p.valve_count = 9;
  EXPECT_THROW((void)ThrusterValveModel(p, kDt), std::invalid_argument);
  p = physics_params();
  p.valves[3].thrust_N = 0.0;
  EXPECT_THROW((void)ThrusterValveModel(p, kDt), std::invalid_argument);
  p.valves[3].thrust_N = 1.0;
  p.valves[3].nozzles = 0;
  EXPECT_THROW((void)ThrusterValveModel(p, kDt), std::invalid_argument);
  p = physics_params();
  p.valves[5].thrust_N = 0.0;  // beyond valve_count: unused
  EXPECT_NO_THROW((void)ThrusterValveModel(p, kDt));
  p = physics_params();
  p.fault_detect_fraction = 0.0;
  EXPECT_THROW((void)ThrusterValveModel(p, kDt), std::invalid_argument);

  // configure() on a dictionary without the valve objects (the reaction wheel's EDS).
  ThrusterValveModel m(physics_params(), kDt);
  EXPECT_THROW(m.configure(), std::logic_error) << "not attached";
  canopen::NodeConfig cfg;
  cfg.node_id = kId;
  canopen::Node rw(
      canopen::load_object_dictionary(source("config/devices/reaction_wheel.eds"), kId), cfg, &m);
  m.attach(rw);
  try {
    m.configure();
    ADD_FAILURE() << "configure() accepted the reaction wheel's dictionary";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0x2000sub1"), std::string::npos) << e.what();
  }
}

// --- real time ----------------------------------------------------------------------------------

TEST(ValveModel, NoAllocationInStepOver1000Syncs) {
  Bench b(physics_params());
  const can_frame rpdo1 = F(0x221, {0x20, 0x4E, 0x00, 0x00, 0x30, 0x75, 0x00, 0x00});
  const can_frame rpdo2 = F(0x321, {0xA0, 0x86, 0x01, 0x00, 0xD0, 0x07, 0x00, 0x00});
  const can_frame sync = F(0x080, {});
  can_frame f{};
  uint64_t frames = 0;
  const long before = test::allocations();
  for (int i = 0; i < 1000; ++i) {
    (void)b.node.on_frame(rpdo1, b.now);
    if (i % 3 == 0) (void)b.node.on_frame(rpdo2, b.now);
    if (i % 100 == 10) (void)b.sdo_u8(0x2203, 1, 0x01);  // fault: EMCY raise
    if (i % 100 == 60) (void)b.sdo_u8(0x2203, 1, 0x00);  // repaired: EMCY clear
    if (i % 250 == 100) (void)b.sdo_u8(0x2203, 2, 0x08);
    if (i % 250 == 200) (void)b.sdo_u8(0x2203, 2, 0x00);
    b.model.begin_sync(static_cast<uint64_t>(i));
    b.now += 100'000'000;
    (void)b.node.on_frame(sync, b.now);
    if (i % 7 == 0) b.model.step(static_cast<uint64_t>(i), false, b.now);
    while (b.node.tx().pop(f)) ++frames;
  }
  const long after = test::allocations();
  EXPECT_EQ(after - before, 0) << "allocations in step() / the SYNC path";
  EXPECT_GT(frames, 4000u);
  EXPECT_GE(b.model.counters().faults_detected, 10u) << "the EMCY paths were exercised";
  EXPECT_EQ(b.model.counters().windows, 1000u + 143u);
}
