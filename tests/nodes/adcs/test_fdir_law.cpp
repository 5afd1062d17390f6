// Law fdir (nodes/adcs/law_factory.cpp): the reconfiguration from the four-wheel three-axis
// damping down to seed 001's underactuated mode on the coplanar pair, and safe mode, driven by
// the wheel availability the flight software's FDIR gives it; and its configuration errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <string>

#include "nodes/adcs/law_factory.hpp"
#include "nodes/common/scenario.hpp"
#include "tests/support/temp_dir.hpp"

namespace hil::adcs {
namespace {

const std::string kScenario = "config/scenarios/faults/wheel_failures_to_underactuated.yaml";

// The shipped scenario's text with its spacecraft path made absolute, so it loads from anywhere.
std::string shipped_text() {
  std::string t = hil::test::read_text(hil::test::source_path(kScenario));
  return std::regex_replace(t, std::regex(R"(spacecraft: \.\./\.\./spacecraft/)"),
                            "spacecraft: " + hil::test::source_path("config/spacecraft/").string());
}

struct Stepper {
  config::Scenario sc = config::load_scenario(hil::test::source_path(kScenario));
  std::unique_ptr<ControlLaw> law = make_law(sc, *sc.nodes_of(config::NodeType::adcs).front());
  AdcsInput in;
  uint64_t k = 0;
  AdcsOutput step() {
    in.t_ns = static_cast<int64_t>(k) * sc.time.control_period_ns;
    in.tick = k++;
    in.omega_valid = in.q_valid = in.wheel_speed_valid = true;
    in.omega_BN_B = Eigen::Vector3d(0.003, -0.002, 0.01);
    AdcsOutput out{};
    law->step(in, out);
    return out;
  }
};

TEST(FdirLaw, DampsOnEveryAvailableWheelWhileTheySpanThreeAxes) {
  Stepper s;
  auto out = s.step();
  EXPECT_EQ(s.law->mode(), "three_axis_damping");
  // Eq. (16) per wheel: tau_i = d_i (omega . e_i), all four wheels working.
  for (std::size_t i = 0; i < 4; ++i) {
    const double expect = 6.0 * s.in.omega_BN_B.dot(s.sc.spacecraft.wheels[i].axis_B);
    EXPECT_NEAR(out.wheel_torque_Nm[i], expect, 1e-12) << "wheel " << i;
  }
  s.in.wheel_available[3] = false;  // the skew wheel lost: x, y, z still span
  out = s.step();
  EXPECT_EQ(s.law->mode(), "three_axis_damping");
  EXPECT_EQ(out.wheel_torque_Nm[3], 0.0);
  EXPECT_NEAR(out.wheel_torque_Nm[2], 6.0 * 0.01, 1e-12);
}

TEST(FdirLaw, SwitchesToTheUnderactuatedModeWhenOnlyThePairIsLeft) {
  Stepper s;
  (void)s.step();
  s.in.wheel_available[3] = false;
  s.in.wheel_available[2] = false;
  const auto out = s.step();
  EXPECT_EQ(s.law->mode(), "damping");  // seed 001's sequence starts with two-wheel damping
  EXPECT_EQ(out.wheel_torque_Nm[2], 0.0);
  EXPECT_EQ(out.wheel_torque_Nm[3], 0.0);
  EXPECT_NE(out.wheel_torque_Nm[0], 0.0);
  EXPECT_NE(out.wheel_torque_Nm[1], 0.0);
  // Reconfiguration only goes down: the z wheel coming back changes nothing.
  s.in.wheel_available[2] = true;
  const auto again = s.step();
  EXPECT_EQ(s.law->mode(), "damping");
  EXPECT_EQ(again.wheel_torque_Nm[2], 0.0);
}

TEST(FdirLaw, SafeModeWhenThePairIsBroken) {
  Stepper s;
  (void)s.step();
  s.in.wheel_available[1] = false;  // y lost first: x, z, skew still span
  (void)s.step();
  EXPECT_EQ(s.law->mode(), "three_axis_damping");
  s.in.wheel_available[2] = false;  // x and skew left: not the pair, and they do not span
  const auto out = s.step();
  EXPECT_EQ(s.law->mode(), "safe");
  for (double t : out.wheel_torque_Nm) EXPECT_EQ(t, 0.0);
  for (double t : out.jet_on_time_s) EXPECT_EQ(t, 0.0);
}

TEST(FdirLaw, ConfigurationErrorsNameTheKey) {
  struct Case {
    std::string from, to, expect;
  };
  const Case cases[] = {
      {"  underactuated_wheels: [rw_x, rw_y]\n", "", "underactuated_wheels"},
      {"[rw_x, rw_y]", "[rw_x, rw_q]", "no wheel named 'rw_q'"},
      {"[rw_x, rw_y]", "[rw_x, rw_x]", "must differ"},
      {"[rw_x, rw_y]", "[rw_x]", "must name two wheels"},
      {"  jet_gain_per_s: 0.01\n", "  jet_gain_per_s: 0.01\n  fdir: {residual_persistence: 0}\n",
       "residual_persistence must be in [1, 1000]"},
      {"  jet_gain_per_s: 0.01\n", "  jet_gain_per_s: 0.01\n  fdir: {threshold: 1}\n", "threshold"},
      {"law: fdir", "law: two_wheel_damping", "apply to law fdir only"},
  };
  for (const auto& c : cases) {
    std::string t = shipped_text();
    const auto at = t.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    t.replace(at, c.from.size(), c.to);
    hil::test::TempDir dir;
    try {
      (void)config::load_scenario(dir.write("s.yaml", t));
      ADD_FAILURE() << "accepted: " << c.to;
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("s.yaml:"), std::string::npos) << e.what();
    }
  }
}

TEST(FdirLaw, RefusesAPairThatSpansNoPlane) {
  std::string t = shipped_text();
  // A pair that spans no plane: rw_x and a second x wheel in place of rw_y.
  hil::test::TempDir dir;
  std::string sc = hil::test::read_text(hil::test::source_path("config/spacecraft/zhang_hao_four_wheel_one_jet.yaml"));
  const std::string y_axis = "  - name: rw_y\n    axis_B: [0, 1, 0]";
  ASSERT_NE(sc.find(y_axis), std::string::npos);
  sc.replace(sc.find(y_axis), y_axis.size(), "  - name: rw_y\n    axis_B: [1, 0, 0]");
  const auto sc_file = dir.write("sc.yaml", sc);
  t = std::regex_replace(t, std::regex(R"(spacecraft: .*\n)"), "spacecraft: " + sc_file.string() + "\n");
  const auto s = config::load_scenario(dir.write("s.yaml", t));
  try {
    (void)make_law(s, *s.nodes_of(config::NodeType::adcs).front());
    ADD_FAILURE() << "a parallel pair was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("parallel"), std::string::npos) << e.what();
  }
}

// Seed 001's six-jet baseline on a spacecraft with twins of two of its jets (+x, -z; at most 8
// thrusters fit the messages): a jet the
// FDIR isolated is replaced by its twin (same torque), and a slot with neither is left out of
// the jet selection.
TEST(ZhangHaoSixJet, AnIsolatedJetsTwinTakesItsSlot) {
  hil::test::TempDir dir;
  std::string craft = hil::test::read_text(hil::test::source_path("config/spacecraft/zhang_hao_six_jet.yaml"));
  const std::regex jet(R"(  - \{name: (jet_px|jet_mz), ([^\n]*)\n)");
  std::string twins;
  for (std::sregex_iterator it(craft.begin(), craft.end(), jet), end; it != end; ++it) {
    twins += "  - {name: " + (*it)[1].str() + "_b, " + (*it)[2].str() + "\n";
  }
  ASSERT_EQ(std::count(twins.begin(), twins.end(), '\n'), 2);  // jet_px_b (6), jet_mz_b (7)
  craft += twins;  // thrusters: is the file's last list
  dir.write("eight_jet.yaml", craft);
  std::string scen = hil::test::read_text(hil::test::source_path("config/scenarios/zhang_hao_damping_6jet.yaml"));
  scen = std::regex_replace(scen, std::regex(R"(spacecraft: [^\n]*)"), "spacecraft: " + (dir.path() / "eight_jet.yaml").string());
  dir.write("six_jet.yaml", scen);
  const config::Scenario sc = config::load_scenario(dir.path() / "six_jet.yaml");
  ASSERT_EQ(sc.spacecraft.thrusters.size(), 8u);
  auto law = make_law(sc, *sc.nodes_of(config::NodeType::adcs).front());
  AdcsInput in;
  in.omega_valid = in.q_valid = in.wheel_speed_valid = true;
  in.omega_BN_B = Eigen::Vector3d(0.0, 0.0, 0.02);  // removed by a -z torque: jet_mz (5) or jet_mz_b (7)
  auto step = [&](uint64_t k) {
    in.tick = k;
    in.t_ns = static_cast<int64_t>(k) * sc.time.control_period_ns;
    AdcsOutput out{};
    law->step(in, out);
    return out;
  };
  AdcsOutput out = step(0);
  EXPECT_GT(out.jet_on_time_s[5], 0.0);
  EXPECT_EQ(out.jet_on_time_s[7], 0.0);
  in.jet_available[5] = false;
  out = step(1);
  EXPECT_EQ(out.jet_on_time_s[5], 0.0);
  EXPECT_GT(out.jet_on_time_s[7], 0.0);
  in.jet_available[7] = false;  // no -z jet left: nothing can remove it, nothing fires
  out = step(2);
  for (std::size_t j = 0; j < 8; ++j) EXPECT_EQ(out.jet_on_time_s[j], 0.0) << "jet " << j;
}

TEST(GouLiFdir, AnAntennaWithALostGimbalStopsTrackingAndTheOtherGoesOn) {
  const auto sc = config::load_scenario(hil::test::source_path("config/scenarios/faults/gimbal_jammed.yaml"));
  auto law = make_law(sc, *sc.nodes_of(config::NodeType::adcs).front());
  const int ax = sc.spacecraft.joint_index("alpha_x"), bx = sc.spacecraft.joint_index("beta_x");
  const int az = sc.spacecraft.joint_index("alpha_z");
  ASSERT_GE(ax, 0);
  ASSERT_GE(bx, 0);
  ASSERT_GE(az, 0);
  AdcsInput in;
  in.omega_valid = in.q_valid = in.joints_valid = true;
  AdcsOutput out{};
  // Mid-slew (t = 20 s): both antennas are commanded to move.
  auto step = [&](uint64_t k) {
    in.tick = k;
    in.t_ns = 20'000'000'000 + static_cast<int64_t>(k) * sc.time.control_period_ns;
    out = AdcsOutput{};
    law->step(in, out);
  };
  step(0);
  EXPECT_EQ(law->mode(), "tracking");
  EXPECT_NE(out.joint_torque_Nm[static_cast<std::size_t>(ax)], 0.0);
  in.joint_available[static_cast<std::size_t>(ax)] = false;
  in.joint_angle_rad[static_cast<std::size_t>(ax)] = 0.3;  // where it jammed
  in.joint_angle_rad[static_cast<std::size_t>(bx)] = 0.2;
  step(1);
  EXPECT_EQ(law->mode(), "tracking_z_only");
  EXPECT_EQ(out.joint_torque_Nm[static_cast<std::size_t>(ax)], 0.0);  // the lost joint: no torque
  EXPECT_NE(out.joint_torque_Nm[static_cast<std::size_t>(az)], 0.0);  // the Z antenna still slews
  // The healthy beta_x axis is held where it was: at its held angle and at rest it needs no
  // more than the PID's hold torque, far below its slewing torque.
  const double beta_hold = std::abs(out.joint_torque_Nm[static_cast<std::size_t>(bx)]);
  for (uint64_t k = 2; k < 50; ++k) step(k);
  EXPECT_LE(std::abs(out.joint_torque_Nm[static_cast<std::size_t>(bx)]), beta_hold + 1e-9);
  EXPECT_EQ(out.joint_torque_Nm[static_cast<std::size_t>(ax)], 0.0);
}

}  // namespace
}  // namespace hil::adcs
