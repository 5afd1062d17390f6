// Mode logic (damping -> alignment -> jet_firing -> maneuver -> hold, and six_jet -> hold):
// transitions on synthetic inputs, set-up errors, and the paper's section 3 scenario in closed
// loop on the hil::dynamics gyrostat with the jet as an external torque: from 1 deg/s with the
// wheels at 1 N m s the sequence ends with <= 1e-3 N m s of momentum, <= 4e-5 rad/s, and a
// jet impulse equal to the momentum removed (efficiency >= 0.99); the six-jet baseline spends
// the L1 norm of the body-frame momentum; and the sequence followed by a 90 deg yaw ends
// within 1 deg and 0.1 deg/s.
#include <gtest/gtest.h>

#include <stdexcept>
#include <tuple>
#include <vector>

#include "nodes/adcs/zhang_hao/controller.hpp"
#include "tests/nodes/adcs/zhang_hao/closed_loop.hpp"

namespace hil::adcs::zhang_hao {
namespace {

using test::kDeg;

constexpr double kResidualMomentumTol_Nms = 1e-3;  // paper: total momentum falls to ~1e-3
constexpr double kFinalRateTol_rad_s = 4e-5;       // paper: damping accuracy 4.0e-5 rad/s
constexpr double kMinEfficiency = 0.99;            // paper: 1.33 lost, 1.33 delivered
constexpr double kSixJetL1Tol = 0.02;              // six-jet impulse vs ||H_B||_1
constexpr double kFinalAngleTol = 1.0 * kDeg;
constexpr double kFinalRateTol = 0.1 * kDeg;

ZhangHaoParams unit_params() {
  ZhangHaoParams p;
  p.body.J_B_kg_m2 << 320, 4, -3, 4, 290, 2, -3, 2, 250;
  p.body.wheel_max_torque_Nm = {0.2, 0.2};
  p.firing.pulse = {0.1, 4e-4, 1e-4, 0.1};
  p.six_jet.pulse = p.firing.pulse;
  return p;
}

ZhangHaoInputs at(double t, const Eigen::Vector3d& omega, double h0, double h1) {
  ZhangHaoInputs in;
  in.t_s = t;
  in.omega_BN_B = omega;
  in.wheel_h_Nms = {h0, h1};
  return in;
}

TEST(ZhangHaoController, IdleCommandsNothing) {
  ZhangHaoController c(unit_params());
  const ZhangHaoOutputs o = c.step(at(0.0, Eigen::Vector3d(0.01, 0, 0), 1.0, 1.0));
  EXPECT_EQ(o.mode, Mode::idle);
  EXPECT_EQ(o.wheel_torque_Nm[0], 0.0);
  EXPECT_EQ(o.jet_on_time_s, 0.0);
  EXPECT_STREQ(to_string(Mode::jet_firing), "jet_firing");
}

TEST(ZhangHaoController, DampingDwellThenAlignment) {
  ZhangHaoController c(unit_params());
  c.start_underactuated(100.0);
  // Damping law (eq. 16) with d = 6 N m s/rad.
  ZhangHaoOutputs o = c.step(at(100.0, Eigen::Vector3d(0.01, -0.005, 0.02), 1.0, 1.0));
  EXPECT_EQ(o.mode, Mode::damping);
  EXPECT_NEAR(o.wheel_torque_Nm[0], 0.06, 1e-15);
  EXPECT_NEAR(o.wheel_torque_Nm[1], -0.03, 1e-15);
  // At rest but before the dwell: stays.
  o = c.step(at(105.0, Eigen::Vector3d::Zero(), 3.0, 4.0));
  EXPECT_EQ(o.mode, Mode::damping);
  // After the dwell: momentum (5 N m s in the wheels) to remove -> alignment.
  o = c.step(at(110.0, Eigen::Vector3d(1e-5, 0, 0), 3.0, 4.0));
  EXPECT_EQ(o.mode, Mode::alignment);
  EXPECT_EQ(c.mode_entry_time_s(), 110.0);
  EXPECT_NEAR(o.H_B.norm(), 5.0, 1e-2);
  EXPECT_NEAR(o.misalignment_rad, std::atan2(4.0, 3.0), 1e-2);
}

TEST(ZhangHaoController, AlignmentFiringHysteresisAndStop) {
  ZhangHaoController c(unit_params());
  c.start_underactuated(0.0);
  (void)c.step(at(20.0, Eigen::Vector3d::Zero(), 0.0, 2.0));  // -> alignment (90 deg off)
  ASSERT_EQ(c.mode(), Mode::alignment);
  // Aligned within 1 deg and slow -> jet_firing, and the jet fires this very tick.
  const double a = 0.5 * kDeg;
  ZhangHaoOutputs o =
      c.step(at(21.0, Eigen::Vector3d::Zero(), 2.0 * std::cos(a), 2.0 * std::sin(a)));
  EXPECT_EQ(o.mode, Mode::jet_firing);
  EXPECT_GT(o.jet_on_time_s, 0.0);
  // 2 deg off: inside the hysteresis band, keeps firing.
  const double b = 2.0 * kDeg;
  o = c.step(at(21.1, Eigen::Vector3d::Zero(), 2.0 * std::cos(b), 2.0 * std::sin(b)));
  EXPECT_EQ(o.mode, Mode::jet_firing);
  // 4 deg off: back to alignment, no firing.
  const double d = 4.0 * kDeg;
  o = c.step(at(21.2, Eigen::Vector3d::Zero(), 2.0 * std::cos(d), 2.0 * std::sin(d)));
  EXPECT_EQ(o.mode, Mode::alignment);
  EXPECT_EQ(o.jet_on_time_s, 0.0);
  // Momentum below the stop: hold (no target), complete, eq. (16) on the wheels.
  o = c.step(at(22.0, Eigen::Vector3d(1e-6, 0, 0), 1e-4, 0.0));
  EXPECT_EQ(o.mode, Mode::hold);
  EXPECT_TRUE(o.complete);
  EXPECT_EQ(c.transitions(), 5u);
}

TEST(ZhangHaoController, NothingToRemoveSkipsToTheTarget) {
  ZhangHaoController c(unit_params());
  const Eigen::Quaterniond target(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  c.set_maneuver_target(target);
  c.start_underactuated(0.0);
  ZhangHaoOutputs o = c.step(at(10.0, Eigen::Vector3d::Zero(), 1e-4, 0.0));
  EXPECT_EQ(o.mode, Mode::maneuver);
  EXPECT_NEAR(o.attitude_error_rad, 0.3, 1e-12);
  EXPECT_EQ(c.maneuver().stage(), ManeuverStage::first_rotation);
}

TEST(ZhangHaoController, SixJetThenHold) {
  ZhangHaoController c(unit_params());
  c.start_six_jet(0.0);
  // 0.1 N m s along x and -0.04 along y: the -x jet (m = +x) for 0.05 s, the +y jet for 0.02 s.
  ZhangHaoOutputs o = c.step(at(0.0, Eigen::Vector3d::Zero(), 0.1, -0.04));
  EXPECT_EQ(o.mode, Mode::six_jet);
  EXPECT_NEAR(o.six_jet_on_time_s[1], 0.05, 1e-12);
  EXPECT_NEAR(o.six_jet_on_time_s[2], 0.02, 1e-12);
  EXPECT_EQ(o.six_jet_on_time_s[0] + o.six_jet_on_time_s[3] + o.six_jet_on_time_s[4] +
                o.six_jet_on_time_s[5],
            0.0);
  // A larger momentum is spread: every on-time scaled by one factor to the 0.1 s limit.
  o = c.step(at(0.1, Eigen::Vector3d::Zero(), 0.6, -0.2));
  EXPECT_NEAR(o.six_jet_on_time_s[1], 0.1, 1e-12);
  EXPECT_NEAR(o.six_jet_on_time_s[2], 0.1 / 3.0, 1e-4);
  EXPECT_EQ(o.wheel_torque_Nm[0], 0.0);  // jets only
  o = c.step(at(0.2, Eigen::Vector3d::Zero(), 1e-4, 0.0));
  EXPECT_EQ(o.mode, Mode::hold);
}

TEST(ZhangHaoController, RejectsInconsistentParameters) {
  ZhangHaoParams p = unit_params();
  p.firing.pulse.period_s = 0.2;
  p.firing.pulse.max_on_time_s = 0.2;
  EXPECT_THROW(ZhangHaoController{p}, std::invalid_argument);
  p = unit_params();
  p.firing.stop_momentum_Nms = 3e-4;  // below half the 8e-4 N m s impulse bit
  try {
    ZhangHaoController c(p);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stop_momentum_Nms"), std::string::npos) << e.what();
  }
  p = unit_params();
  p.realign_angle_rad = 0.5 * kDeg;  // below the aligned tolerance
  EXPECT_THROW(ZhangHaoController{p}, std::invalid_argument);
  p = unit_params();
  p.damping_gain_Nms_per_rad[1] = 0.0;
  EXPECT_THROW(ZhangHaoController{p}, std::invalid_argument);
  p = unit_params();
  p.body.J_B_kg_m2(2, 2) = -1.0;
  EXPECT_THROW(ZhangHaoController{p}, std::invalid_argument);
}

// ---- closed loop -------------------------------------------------------------------------
struct LoopResult {
  std::vector<Mode> modes;
  double t_s = 0.0;
  double H0_Nms = 0.0;
  Eigen::Vector3d H0_B = Eigen::Vector3d::Zero();
  double H_final_Nms = 0.0;
  double rate_final_rad_s = 0.0;
  double impulse_Nms = 0.0;
  double attitude_error_rad = 0.0;
  int momentum_rises = 0;
  bool complete = false;
};

// Runs the controller on the plant until it reports complete, then `settle_s` more in hold.
LoopResult run_loop(test::ClosedLoop& loop, ZhangHaoController& c, double t_max_s,
                    double settle_s) {
  LoopResult r;
  r.H0_B = dynamics::momentum_B(loop.model(), loop.state());
  r.H0_Nms = r.H0_B.norm();
  double previous = r.H0_Nms;
  double complete_since = -1.0;
  while (loop.t_s() < t_max_s) {
    const ZhangHaoOutputs o = c.step(loop.inputs());
    if (r.modes.empty() || r.modes.back() != o.mode) r.modes.push_back(o.mode);
    if (o.complete && complete_since < 0.0) complete_since = loop.t_s();
    if (complete_since >= 0.0 && loop.t_s() - complete_since >= settle_s) {
      r.complete = o.complete;
      break;
    }
    loop.apply(o);
    const double H = dynamics::momentum_N(loop.model(), loop.state()).norm();
    r.momentum_rises += H > previous + 1e-9;
    previous = H;
  }
  r.t_s = loop.t_s();
  r.H_final_Nms = dynamics::momentum_N(loop.model(), loop.state()).norm();
  r.rate_final_rad_s = loop.state().omega_BN_B.norm();
  r.impulse_Nms = loop.jet_impulse_Nms();
  return r;
}

// Initial condition: 1 deg/s along rate_dir, wheel momenta h; l1_tol bounds the six-jet
// impulse against the L1 norm of the initial body-frame momentum.
struct Scenario {
  test::TestSpacecraft sc;
  Eigen::Vector3d rate_dir;
  std::array<double, 2> wheel_h_Nms;
  double l1_tol;
};

std::string scenario_name(const ::testing::TestParamInfo<Scenario>& param_info) {
  return std::string(param_info.param.sc.name) + "_" + std::to_string(param_info.index);
}

// The brief's spacecraft: 2 N m jets remove the momentum in about 3 s, during which the body
// turns less than 3 deg, so the body-frame L1 norm is the cost to 2 %.
const Scenario kScenarios[] = {
    {test::test_spacecraft(), {1, -1, 1}, {1.0, 1.0}, kSixJetL1Tol},
    {test::test_spacecraft(), {0, 0, 1}, {1.0, 1.0}, kSixJetL1Tol},
    {test::test_spacecraft(), {0.3, 0.8, -0.5}, {1.0, 1.0}, kSixJetL1Tol},
    // The paper-sized spacecraft: spin about z with 1 N m s in the wheels in total gives the
    // paper's |H| = sqrt(0.87^2 + 1^2) = 1.33 N m s. Its 0.275 N m jets need ~4 s, the
    // 55 kg m^2 body turns ~4 deg meanwhile and the body-frame L1 norm drifts: 4 %.
    {test::paper_sized_spacecraft(), {0, 0, 1}, {0.8, 0.6}, 0.04},
    {test::paper_sized_spacecraft(), {1, -1, 1}, {1.0, 1.0}, 0.04},
};

void set_initial_state(test::ClosedLoop& loop, const Scenario& s) {
  test::set_initial_state(loop, s.rate_dir, 0.0);
  loop.state().h[0] = s.wheel_h_Nms[0];
  loop.state().h[1] = s.wheel_h_Nms[1];
}

class SequenceClosedLoop : public ::testing::TestWithParam<Scenario> {};

TEST_P(SequenceClosedLoop, DampAlignFireRemovesTheMomentumWithoutWaste) {
  const Scenario& scenario = GetParam();
  const test::TestSpacecraft& sc = scenario.sc;
  auto plant = dynamics::make_model(test::spacecraft_model(sc));
  const ZhangHaoParams params = test::controller_params(sc, plant);
  test::ClosedLoop loop(sc, params);
  set_initial_state(loop, scenario);
  ZhangHaoController c(params);
  c.start_underactuated(0.0);
  const LoopResult r = run_loop(loop, c, 8000.0, 300.0);
  SCOPED_TRACE(std::string(sc.name) + ", |H0| = " + std::to_string(r.H0_Nms) + " N m s");
  ASSERT_TRUE(r.complete) << "not complete after " << r.t_s << " s";
  ASSERT_GE(r.modes.size(), 4u);
  EXPECT_EQ(r.modes[0], Mode::damping);
  EXPECT_EQ(r.modes[1], Mode::alignment);
  EXPECT_EQ(r.modes[2], Mode::jet_firing);
  EXPECT_EQ(r.modes.back(), Mode::hold);
  for (Mode m : r.modes) {
    EXPECT_TRUE(m == Mode::damping || m == Mode::alignment || m == Mode::jet_firing ||
                m == Mode::hold);
  }
  EXPECT_LE(r.H_final_Nms, kResidualMomentumTol_Nms);
  EXPECT_LE(r.rate_final_rad_s, kFinalRateTol_rad_s);
  // The jet only ever removes momentum (it falls stepwise, never rises).
  EXPECT_EQ(r.momentum_rises, 0);
  const double efficiency = (r.H0_Nms - r.H_final_Nms) / r.impulse_Nms;
  EXPECT_GE(efficiency, kMinEfficiency)
      << "removed " << r.H0_Nms - r.H_final_Nms << " N m s with " << r.impulse_Nms << " N m s";
  EXPECT_LE(efficiency, 1.0 + 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Paper, SequenceClosedLoop, ::testing::ValuesIn(kScenarios), scenario_name);

class SixJetClosedLoop : public ::testing::TestWithParam<Scenario> {};

TEST_P(SixJetClosedLoop, SpendsTheL1NormOfTheBodyMomentum) {
  const Scenario& scenario = GetParam();
  const test::TestSpacecraft& sc = scenario.sc;
  auto plant = dynamics::make_model(test::spacecraft_model(sc));
  const ZhangHaoParams params = test::controller_params(sc, plant);
  test::ClosedLoop loop(sc, params);
  set_initial_state(loop, scenario);
  ZhangHaoController c(params);
  c.start_six_jet(0.0);
  const LoopResult r = run_loop(loop, c, 3000.0, 600.0);
  ASSERT_TRUE(r.complete) << "not complete after " << r.t_s << " s";
  EXPECT_EQ(r.modes.front(), Mode::six_jet);
  EXPECT_EQ(r.modes.back(), Mode::hold);
  const double l1 = r.H0_B.lpNorm<1>();
  EXPECT_NEAR(r.impulse_Nms, l1, scenario.l1_tol * l1)
      << "L2 " << r.H0_Nms << ", L1 " << l1 << ", delivered " << r.impulse_Nms;
  EXPECT_LE(r.H_final_Nms, kResidualMomentumTol_Nms);
  EXPECT_LE(r.rate_final_rad_s, kFinalRateTol_rad_s);
  // The single aligned jet needs |H| (L2): the baseline is never cheaper.
  EXPECT_GE(r.impulse_Nms, r.H0_Nms * (1.0 - 1e-3));
}

INSTANTIATE_TEST_SUITE_P(Paper, SixJetClosedLoop, ::testing::ValuesIn(kScenarios), scenario_name);

TEST(FullSequenceClosedLoop, DampingThenNinetyDegreeYaw) {
  const test::TestSpacecraft sc = test::test_spacecraft();
  auto plant = dynamics::make_model(test::spacecraft_model(sc));
  const ZhangHaoParams params = test::controller_params(sc, plant);
  test::ClosedLoop loop(sc, params);
  test::set_initial_state(loop, Eigen::Vector3d(1, -1, 1), 1.0);
  ZhangHaoController c(params);
  // Target: the initial attitude yawed by 90 deg (attitudes are inertial; the momentum is
  // removed first, then the zero-momentum spacecraft turns).
  const Eigen::Quaterniond target =
      loop.state().q_BN *
      Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitZ()));
  c.set_maneuver_target(target);
  c.start_underactuated(0.0);
  const LoopResult r = run_loop(loop, c, 10000.0, 60.0);
  ASSERT_TRUE(r.complete) << "not complete after " << r.t_s << " s";
  ASSERT_GE(r.modes.size(), 5u);
  EXPECT_EQ(r.modes[r.modes.size() - 2], Mode::maneuver);
  EXPECT_EQ(r.modes.back(), Mode::hold);
  EXPECT_LT(attitude_error_rad(loop.state().q_BN, target), kFinalAngleTol);
  EXPECT_LT(r.rate_final_rad_s, kFinalRateTol);
  EXPECT_LE(r.H_final_Nms, kResidualMomentumTol_Nms);
}

}  // namespace
}  // namespace hil::adcs::zhang_hao
