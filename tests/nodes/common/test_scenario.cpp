// Scenario and spacecraft loader: the shipped files load, and every malformed input gives a
// ConfigError naming the file, the line and the key.
#include <gtest/gtest.h>

#include <numbers>
#include <fstream>
#include <regex>

#include "nodes/common/scenario.hpp"
#include "nodes/common/yaml_reader.hpp"
#include "tests/support/temp_dir.hpp"

using hil::config::ConfigError;
using hil::config::load_scenario;
using hil::test::TempDir;

namespace {

const char* kSpacecraft = R"(name: sc
body:
  mass_kg: 100
  inertia_kg_m2: [10, 11, 12]
wheels:
  - {name: rw_x, axis_B: [1, 0, 0], inertia_kg_m2: 0.01, max_torque_Nm: 0.1, max_speed_rad_s: 600}
  - {name: rw_y, axis_B: [0, 2, 0], inertia_kg_m2: 0.01, max_torque_Nm: 0.1, max_speed_rad_s: 600}
)";

const char* kScenario = R"(scenario: test
spacecraft: sc.yaml
duration_s: 5
time: {mode: lockstep, physics_rate_hz: 1000, control_rate_hz: 10}
initial_state:
  omega_BN_B_deg_s: [1, 0, 0]
  wheel_momentum_Nms: [0.1, 0.2]
adcs: {law: two_wheel_damping, damping_gain_Nms_per_rad: [1, 1]}
nodes:
  - {name: dynamics, type: dynamics}
  - {name: sensors, type: sensors}
  - {name: adcs, type: adcs}
  - name: can-gateway
    type: can-gateway
    params: {devices: [{wheel: rw_x, node_id: 0x11}, {wheel: rw_y, node_id: 18}]}
  - {name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}
  - {name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 18}}
criteria:
  - {metric: rate_reduction, op: ">=", limit: 10}
)";

// Replace the first occurrence of `from` in the scenario text.
std::string with(const std::string& from, const std::string& to) {
  std::string s = kScenario;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// Loads `text` and returns the error message (fails the test if it loads).
std::string error_of(const std::string& text, const std::string& sc = kSpacecraft) {
  TempDir dir;
  dir.write("sc.yaml", sc);
  const auto file = dir.write("scenario.yaml", text);
  try {
    (void)load_scenario(file);
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(dir.path().string()), std::string::npos) << "names no file: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    return msg;
  }
  ADD_FAILURE() << "loaded without error";
  return {};
}

}  // namespace

TEST(Scenario, ValidFileLoads) {
  TempDir dir;
  dir.write("sc.yaml", kSpacecraft);
  const auto s = load_scenario(dir.write("scenario.yaml", kScenario));
  EXPECT_EQ(s.name, "test");
  EXPECT_EQ(s.ticks, 50u);
  EXPECT_EQ(s.time.steps_per_tick, 100);
  EXPECT_EQ(s.time.control_period_ns, 100'000'000);
  EXPECT_NEAR(s.initial.omega_BN_B.x(), std::numbers::pi / 180.0, 1e-15);
  ASSERT_EQ(s.spacecraft.wheels.size(), 2u);
  EXPECT_DOUBLE_EQ(s.spacecraft.wheels[1].axis_B.y(), 1.0);  // normalised
  ASSERT_EQ(s.nodes.size(), 6u);
  EXPECT_EQ(s.node("rw-y")->rw_driver.node_id, 18);
  EXPECT_EQ(s.node("rw-x")->rw_driver.wheel_index, 0);
  EXPECT_EQ(s.node("can-gateway")->gateway.devices[0].node_id, 0x11);
  ASSERT_EQ(s.criteria.size(), 1u);
  EXPECT_EQ(s.criteria[0].name, "rate_reduction");
  EXPECT_TRUE(s.criteria[0].passes(10.0));
  EXPECT_FALSE(s.criteria[0].passes(9.9));
}

TEST(Scenario, ShippedScenarioLoads) {
  const auto s = load_scenario(hil::test::source_path("config/scenarios/two_wheel_damping.yaml"));
  EXPECT_GE(s.nodes.size(), 5u);
  EXPECT_NEAR(s.initial.omega_BN_B.norm(), std::numbers::pi / 180.0, 1e-4 * std::numbers::pi / 180.0);
  double h = 0;
  for (double x : s.initial.wheel_h_Nms) h += x * x;
  EXPECT_NEAR(std::sqrt(h), 1.0, 1e-12);
  // Components on all three axes, as the scenario promises.
  for (int i = 0; i < 3; ++i) EXPECT_GT(std::abs(s.initial.omega_BN_B[i]), 1e-3);
}

struct BadCase {
  const char* label;
  std::string text;
  const char* expect_in_message;
};

void PrintTo(const BadCase& b, std::ostream* os) { *os << b.label; }

class ScenarioErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(ScenarioErrors, NamesFileKeyAndReason) {
  const auto& c = GetParam();
  const std::string msg = error_of(c.text);
  EXPECT_NE(msg.find(c.expect_in_message), std::string::npos) << "message: " << msg;
  EXPECT_TRUE(std::regex_search(msg, std::regex(R"(\.yaml:\d+: )"))) << "no line number: " << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Malformed, ScenarioErrors,
    ::testing::Values(
        BadCase{"missing_key", with("duration_s: 5\n", ""), "missing required key 'duration_s'"},
        BadCase{"wrong_type", with("duration_s: 5", "duration_s: five"),
                "key 'duration_s': expected a number, got the string 'five'"},
        BadCase{"negative_duration", with("duration_s: 5", "duration_s: -1"),
                "key 'duration_s': must be > 0"},
        BadCase{"unknown_node_type", with("type: sensors", "type: startracker"),
                "unknown node type 'startracker'"},
        BadCase{"unknown_key", with("duration_s: 5", "duraton_s: 5"), "key 'duraton_s': unknown key"},
        BadCase{"vector_size", with("[1, 0, 0]", "[1, 0]"),
                "key 'initial_state.omega_BN_B_deg_s': expected a sequence of 3 numbers"},
        BadCase{"wheel_count", with("[0.1, 0.2]", "[0.1]"), "initial_state.wheel_momentum_Nms"},
        BadCase{"unknown_wheel", with("{wheel: rw_x, node_id: 0x11}}", "{wheel: rw_z, node_id: 0x11}}"),
                "no wheel 'rw_z'"},
        BadCase{"node_id_range", with("node_id: 18}]", "node_id: 200}]"), "node id must be 1..127"},
        BadCase{"duplicate_name", with("{name: sensors, type: sensors}", "{name: adcs, type: sensors}"),
                "duplicate node name 'adcs'"},
        BadCase{"bad_rates", with("control_rate_hz: 10", "control_rate_hz: 3"),
                "whole multiple of control_rate_hz"},
        BadCase{"bad_mode", with("mode: lockstep", "mode: warp"), "unknown time mode 'warp'"},
        BadCase{"bad_op", with("op: \">=\"", "op: \"=>\""), "unknown comparison '=>'"},
        BadCase{"bad_gain", with("damping_gain_Nms_per_rad: [1, 1]", "damping_gain_Nms_per_rad: [1, -1]"),
                "must be > 0"},
        BadCase{"no_dynamics", with("{name: dynamics, type: dynamics}", "{name: dyn2, type: sensors}"),
                "exactly one node of type 'dynamics'"},
        BadCase{"unmapped_driver", with("{wheel: rw_y, node_id: 18}]}", "]}"),
                "is not in the can-gateway's devices"},
        BadCase{"bad_name", with("name: rw-y,", "name: RW Y,"), "may use only"},
        BadCase{"yaml_syntax", with("duration_s: 5", "duration_s: [5"), "YAML syntax error"}),
    [](const auto& p) { return std::string(p.param.label); });

// Faults: `faults:` resolved to the gateway's SDO writes, and every bad entry refused.
std::string with_faults(const std::string& entries) {
  std::string s = kScenario;
  const auto at = s.find("criteria:");
  s.insert(at, "faults:\n" + entries);
  return s;
}

TEST(Scenario, FaultsResolveToTheDevicesFaultObject) {
  TempDir dir;
  dir.write("sc.yaml", kSpacecraft);
  const auto s = load_scenario(dir.write(
      "scenario.yaml",
      with_faults("  - {name: f1, target: rw_y, kind: wheel_friction_rise, at_s: 1.05, until_s: 3, params: {factor: 5}}\n"
                  "  - {name: f2, target: rw_x, kind: device_power_off, at_s: 2, params: {duration_ms: 1500}}\n")));
  ASSERT_EQ(s.faults.size(), 2u);
  const auto& f1 = s.faults[0];
  EXPECT_EQ(f1.device, "rw_y");
  EXPECT_EQ(f1.node_id, 18);
  EXPECT_EQ(f1.at_tick, 11u);  // first tick at or after 1.05 s at 10 Hz
  EXPECT_EQ(f1.until_tick, 30u);
  ASSERT_EQ(f1.inject.size(), 1u);
  EXPECT_EQ(f1.inject[0].index, 0x2203);
  EXPECT_EQ(f1.inject[0].sub, 2);
  EXPECT_EQ(f1.inject[0].value, 5000u);
  EXPECT_EQ(f1.inject[0].size, 2);
  EXPECT_EQ(f1.clear[0].value, 1000u);
  const auto& f2 = s.faults[1];
  EXPECT_EQ(f2.inject[0].value, 1500u);
  EXPECT_EQ(f2.inject[0].size, 4);
  EXPECT_FALSE(f2.device_answers_inject);
  EXPECT_TRUE(f2.clear.empty());
}

INSTANTIATE_TEST_SUITE_P(
    Faults, ScenarioErrors,
    ::testing::Values(
        BadCase{"unknown_kind", with_faults("  - {name: f, target: rw_x, kind: wheel_melted, at_s: 1}\n"),
                "unknown fault kind 'wheel_melted' (known: wheel_seized"},
        BadCase{"unknown_target", with_faults("  - {name: f, target: rw_q, kind: wheel_seized, at_s: 1}\n"),
                "no CAN device drives 'rw_q' (devices: rw_x, rw_y)"},
        BadCase{"kind_for_other_device", with_faults("  - {name: f, target: rw_x, kind: valve_stuck_open, at_s: 1}\n"),
                "valve_stuck_open does not apply to 'rw_x', a reaction_wheel"},
        BadCase{"param_range", with_faults("  - {name: f, target: rw_x, kind: wheel_friction_rise, at_s: 1, params: {factor: 99}}\n"),
                "factor must be in (0"},
        BadCase{"param_missing", with_faults("  - {name: f, target: rw_x, kind: wheel_friction_rise, at_s: 1}\n"),
                "wheel_friction_rise needs params.factor"},
        BadCase{"param_unknown", with_faults("  - {name: f, target: rw_x, kind: wheel_seized, at_s: 1, params: {force: 2}}\n"),
                "unknown key"},
        BadCase{"at_after_end", with_faults("  - {name: f, target: rw_x, kind: wheel_seized, at_s: 5}\n"),
                "at_s must be in [0, duration_s"},
        BadCase{"until_before_at", with_faults("  - {name: f, target: rw_x, kind: wheel_seized, at_s: 2, until_s: 1}\n"),
                "until_s must be in (at_s, duration_s]"},
        BadCase{"power_off_until", with_faults("  - {name: f, target: rw_x, kind: device_power_off, at_s: 1, until_s: 2, params: {duration_ms: 5}}\n"),
                "device_power_off ends by itself"},
        BadCase{"duplicate_fault", with_faults("  - {name: f, target: rw_x, kind: wheel_seized, at_s: 1}\n"
                                               "  - {name: f, target: rw_y, kind: wheel_seized, at_s: 1}\n"),
                "fault name 'f' used twice"}),
    [](const auto& p) { return std::string(p.param.label); });

TEST(ScenarioErrors, MissingFile) {
  try {
    (void)load_scenario("/nonexistent/scenario.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.yaml: cannot open"), std::string::npos);
  }
}

TEST(SpacecraftErrors, BadInertiaAndWheels) {
  auto sc_with = [](const std::string& from, const std::string& to) {
    std::string s = kSpacecraft;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  struct Case { std::string sc; const char* expect; };
  const Case cases[] = {
      {sc_with("[10, 11, 12]", "[10, -11, 12]"), "positive definite"},
      {sc_with("[10, 11, 12]", "[1, 1, 12]"), "triangle inequality"},
      {sc_with("[10, 11, 12]", "[[10, 1, 0], [0, 11, 0], [0, 0, 12]]"), "symmetric"},
      {sc_with("axis_B: [0, 2, 0]", "axis_B: [0, 0, 0]"), "spin axis must be non-zero"},
      {sc_with("max_speed_rad_s: 600}\n  - {name: rw_y", "max_speed_rad_s: 0}\n  - {name: rw_y"), "must be > 0"},
      {sc_with("name: rw_y", "name: rw_x"), "duplicate wheel name"},
      {sc_with("mass_kg: 100", "mass: 100"), "unknown key"},
  };
  for (const auto& c : cases) {
    const std::string msg = error_of(kScenario, c.sc);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
    EXPECT_NE(msg.find("sc.yaml"), std::string::npos) << "names no spacecraft file: " << msg;
  }
}

TEST(Scenario, GouLiCommandFromTheFile) {
  const auto s = load_scenario(hil::test::source_path("config/scenarios/gou_li_tracking.yaml"));
  const auto* adcs = s.node("adcs");
  ASSERT_NE(adcs, nullptr);
  EXPECT_EQ(adcs->adcs.law, "gou_li");
  ASSERT_EQ(adcs->adcs.command.size(), 4u);
  EXPECT_EQ(adcs->adcs.command[0].dof, "alpha_z");
  EXPECT_EQ(adcs->adcs.command[0].dof_index, 5);
  EXPECT_NEAR(adcs->adcs.command[0].total_angle_rad, 60.0 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_EQ(adcs->adcs.command[2].shape, "without_cruise");
  EXPECT_EQ(s.spacecraft.joint_count(), 4u);
}

TEST(ScenarioErrors, GouLiCommandRejectsBadSlews) {
  const std::string text = hil::test::read_text(hil::test::source_path("config/scenarios/gou_li_tracking.yaml"));
  auto bad = [&](const std::string& from, const std::string& to, const char* expect) {
    std::string t = text;
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    t.replace(t.find("../spacecraft/"), 14, hil::test::source_path("config/spacecraft/").string());
    TempDir dir;
    try {
      (void)load_scenario(dir.write("s.yaml", t));
      ADD_FAILURE() << "loaded: " << to;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  bad("{dof: alpha_z,", "{dof: gamma_z,", "unknown value 'gamma_z'");
  bad("{dof: beta_z,", "{dof: alpha_z,", "dof 'alpha_z' given twice");
  bad("max_rate_deg_s: 2, accel_deg_s2: 0.2}\n    - {dof: beta_z", "max_rate_deg_s: 0, accel_deg_s2: 0.2}\n    - {dof: beta_z", "must be > 0");
  bad("shape: without_cruise}", "shape: square}", "unknown value 'square'");
  bad("feedforward: full", "feedforward: maybe", "unknown value 'maybe'");
}
