// Scenario and spacecraft loader: the shipped files load, and every malformed input gives a
// ConfigError naming the file, the line and the key.
#include <gtest/gtest.h>

#include <algorithm>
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

// CAN faults (faults_can.cpp): frame faults resolved to identifiers, bus-off to the device
// runtime's test hook, babbling on the bus; every bad entry refused with its reason.
TEST(Scenario, CanFaultsResolveToIdsAndTheBusOffHook) {
  TempDir dir;
  dir.write("sc.yaml", kSpacecraft);
  const auto s = load_scenario(dir.write(
      "scenario.yaml",
      with_faults("  - {name: d, target: rw_x, kind: can_frame_drop, at_s: 1, until_s: 2, params: {fraction: 0.5}}\n"
                  "  - {name: l, target: bus, kind: can_frame_delay, at_s: 1, params: {delay_ms: 80, direction: rx}}\n"
                  "  - {name: c, target: rw_y, kind: can_frame_corrupt, at_s: 1, params: {bits: 2, ids: [0x712]}}\n"
                  "  - {name: o, target: rw_y, kind: can_bus_off, at_s: 2, params: {recovery_ms: 250}}\n"
                  "  - {name: o2, target: rw_x, kind: can_bus_off, at_s: 3}\n"
                  "  - {name: b, target: bus, kind: can_babbling, at_s: 3, until_s: 4, params: {id: 0x010}}\n")));
  ASSERT_EQ(s.faults.size(), 6u);
  const auto& d = s.faults[0];
  EXPECT_EQ(d.owner, hil::config::FaultOwner::can_gateway);
  EXPECT_EQ(d.device, "rw_x");
  EXPECT_DOUBLE_EQ(d.num.at("fraction"), 0.5);
  EXPECT_DOUBLE_EQ(d.num.at("direction"), 3);
  EXPECT_EQ(d.ids.size(), 12u);  // the device's own COB-IDs
  EXPECT_NE(std::find(d.ids.begin(), d.ids.end(), 0x191u), d.ids.end());
  EXPECT_NE(std::find(d.ids.begin(), d.ids.end(), 0x711u), d.ids.end());
  EXPECT_EQ(std::find(d.ids.begin(), d.ids.end(), 0x080u), d.ids.end());
  const auto& l = s.faults[1];
  EXPECT_EQ(l.device, "bus");
  EXPECT_DOUBLE_EQ(l.num.at("delay_ms"), 80);
  EXPECT_DOUBLE_EQ(l.num.at("direction"), 2);
  EXPECT_DOUBLE_EQ(l.num.at("ids_inverted"), 1);  // every frame but SYNC and NMT
  EXPECT_EQ(l.ids, (std::vector<uint32_t>{0x080, 0x000}));
  EXPECT_EQ(s.faults[2].ids, std::vector<uint32_t>{0x712});
  EXPECT_DOUBLE_EQ(s.faults[2].num.at("bits"), 2);
  const auto& o = s.faults[3];
  ASSERT_EQ(o.inject.size(), 1u);
  EXPECT_EQ(o.inject[0].index, 0x2FF0);
  EXPECT_EQ(o.inject[0].value, 250000u);  // [us]
  EXPECT_FALSE(o.device_answers_inject);
  EXPECT_EQ(o.node_id, 18);
  EXPECT_EQ(s.faults[4].inject[0].value, 1408u);  // 128 x 11 bits at 1 Mbit/s
  EXPECT_EQ(s.faults[5].device, "bus");
  EXPECT_EQ(s.faults[5].ids, std::vector<uint32_t>{0x010});
  EXPECT_DOUBLE_EQ(s.faults[5].num.at("rate_hz"), 2000);
}

INSTANTIATE_TEST_SUITE_P(
    CanFaults, ScenarioErrors,
    ::testing::Values(
        BadCase{"can_target", with_faults("  - {name: f, target: rw_q, kind: can_frame_drop, at_s: 1}\n"),
                "can_frame_drop target must be 'bus' or a CAN device, got 'rw_q' (devices: rw_x, rw_y)"},
        BadCase{"can_fraction", with_faults("  - {name: f, target: bus, kind: can_frame_drop, at_s: 1, params: {fraction: 0}}\n"),
                "fraction must be in (0, 1]"},
        BadCase{"can_delay_missing", with_faults("  - {name: f, target: bus, kind: can_frame_delay, at_s: 1}\n"),
                "can_frame_delay needs params.delay_ms"},
        BadCase{"can_delay_range", with_faults("  - {name: f, target: bus, kind: can_frame_delay, at_s: 1, params: {delay_ms: 20000}}\n"),
                "delay_ms must be in (0, 10000]"},
        BadCase{"can_bits", with_faults("  - {name: f, target: bus, kind: can_frame_corrupt, at_s: 1, params: {bits: 65}}\n"),
                "bits must be in [1, 64]"},
        BadCase{"can_bits_whole", with_faults("  - {name: f, target: bus, kind: can_frame_corrupt, at_s: 1, params: {bits: 1.5}}\n"),
                "bits must be a whole number"},
        BadCase{"can_sync", with_faults("  - {name: f, target: bus, kind: can_frame_drop, at_s: 1, params: {ids: [0x80]}}\n"),
                "the SYNC (0x080) is the emulated devices' tick"},
        BadCase{"can_id_range", with_faults("  - {name: f, target: bus, kind: can_frame_drop, at_s: 1, params: {ids: [0x800]}}\n"),
                "ids must be 11-bit CAN identifiers"},
        BadCase{"can_id_not_device", with_faults("  - {name: f, target: rw_x, kind: can_frame_drop, at_s: 1, params: {ids: [0x192]}}\n"),
                "0x192 is not a COB-ID of rw_x"},
        BadCase{"can_direction", with_faults("  - {name: f, target: bus, kind: can_frame_drop, at_s: 1, params: {direction: up}}\n"),
                "direction must be tx"},
        BadCase{"can_param_unknown", with_faults("  - {name: f, target: bus, kind: can_frame_drop, at_s: 1, params: {bits: 2}}\n"),
                "unknown key"},
        BadCase{"bus_off_bus", with_faults("  - {name: f, target: bus, kind: can_bus_off, at_s: 1}\n"),
                "can_bus_off needs a device target"},
        BadCase{"bus_off_short", with_faults("  - {name: f, target: rw_x, kind: can_bus_off, at_s: 1, params: {recovery_ms: 1}}\n"),
                "recovery_ms must be in [1.408"},
        BadCase{"bus_off_until", with_faults("  - {name: f, target: rw_x, kind: can_bus_off, at_s: 1, until_s: 2}\n"),
                "can_bus_off ends by itself"},
        BadCase{"babbling_device", with_faults("  - {name: f, target: rw_x, kind: can_babbling, at_s: 1}\n"),
                "can_babbling target must be 'bus'"},
        BadCase{"babbling_id", with_faults("  - {name: f, target: bus, kind: can_babbling, at_s: 1, params: {id: 0x181}}\n"),
                "id must be in [1, 127]"}),
    [](const auto& p) { return std::string(p.param.label); });

// Process faults (the launcher's): a node of the scenario as target, paired on the device the
// gateway's detections name; and the nodes' restart policies.
TEST(Scenario, ProcessFaultsAndRestartPolicies) {
  TempDir dir;
  dir.write("sc.yaml", kSpacecraft);
  std::string text = with_faults("  - {name: k, target: rw-y, kind: process_kill, at_s: 1}\n"
                                 "  - {name: h, target: sensors, kind: process_hang, at_s: 2, params: {duration_s: 1.5}}\n");
  const std::string driver = "{name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 18}}";
  text.replace(text.find(driver), driver.size(),
               "{name: rw-y, type: rw-driver, params: {wheel: rw_y, node_id: 18}, "
               "restart: {policy: on_failure, max_restarts: 2, delay_s: 0.25}}");
  const auto s = load_scenario(dir.write("scenario.yaml", text));
  ASSERT_EQ(s.faults.size(), 2u);
  const auto& k = s.faults[0];
  EXPECT_EQ(k.owner, hil::config::FaultOwner::launcher);
  EXPECT_EQ(k.target, "rw-y");
  EXPECT_EQ(k.device, "rw_y");  // the gateway's device: its heartbeat_lost pairs with the kill
  EXPECT_EQ(k.node_id, 18);
  EXPECT_EQ(k.at_tick, 10u);
  EXPECT_NE(k.describe.find("SIGKILL"), std::string::npos) << k.describe;
  const auto& h = s.faults[1];
  EXPECT_EQ(h.device, "sensors");
  EXPECT_DOUBLE_EQ(h.num.at("duration_s"), 1.5);
  EXPECT_NE(h.describe.find("SIGSTOP"), std::string::npos) << h.describe;

  const auto& rw = s.node("rw-y")->restart;
  EXPECT_EQ(rw.policy, hil::config::RestartPolicy::When::on_failure);
  EXPECT_EQ(rw.max_restarts, 2);
  EXPECT_DOUBLE_EQ(rw.delay_s, 0.25);
  EXPECT_EQ(s.node("rw-x")->restart.policy, hil::config::RestartPolicy::When::never);  // the default

  // The DDS cut-off: the launcher's, on any node, for a wall-time duration.
  const auto cut = hil::config::parse_fault_command(s, "cut", "can-gateway", "dds_cutoff", "{duration_s: 2.5}", 3.0, 0.0);
  EXPECT_EQ(cut.owner, hil::config::FaultOwner::launcher);
  EXPECT_EQ(cut.device, "can-gateway");
  EXPECT_DOUBLE_EQ(cut.num.at("duration_s"), 2.5);
  EXPECT_NE(cut.describe.find("DDS cut-off of can-gateway"), std::string::npos) << cut.describe;

  // The loss of a whole bus: the launcher's, bus_a (the only bus here), until its until_s.
  const auto loss = hil::config::parse_fault_command(s, "loss", "bus_a", "can_bus_loss", "", 3.0, 2.0);
  EXPECT_EQ(loss.owner, hil::config::FaultOwner::launcher);
  EXPECT_EQ(loss.device, "bus_a");
  ASSERT_TRUE(loss.until_s.has_value());
  EXPECT_DOUBLE_EQ(*loss.until_s, 5.0);
  EXPECT_NE(loss.describe.find("bus A (nominal) dead"), std::string::npos) << loss.describe;

  // A live command is checked the same way; --for is refused with the reason.
  const auto live = hil::config::parse_fault_command(s, "live", "adcs", "process_kill", "", 3.0, 0.0);
  EXPECT_EQ(live.device, "adcs");
  try {
    (void)hil::config::parse_fault_command(s, "live2", "rw-x", "process_hang", "{duration_s: 1}", 3.0, 2.0);
    ADD_FAILURE() << "accepted --for";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("process_hang lasts params.duration_s of wall time: no until_s (--for)"),
              std::string::npos) << e.what();
  }
  try {
    (void)hil::config::parse_fault_command(s, "live3", "rw-q", "process_kill", "", 3.0, 0.0);
    ADD_FAILURE() << "accepted an unknown node";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no node 'rw-q' (nodes: dynamics, sensors, adcs, can-gateway, "
                                         "rw-x, rw-y)"),
              std::string::npos) << e.what();
  }
}

namespace {
std::string with_restart(const std::string& restart) {
  return with("{name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}",
              "{name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}, restart: " + restart + "}");
}
}  // namespace

INSTANTIATE_TEST_SUITE_P(
    ProcessFaults, ScenarioErrors,
    ::testing::Values(
        BadCase{"unknown_node", with_faults("  - {name: f, target: rw_x, kind: process_kill, at_s: 1}\n"),
                "no node 'rw_x' (nodes: dynamics, sensors, adcs, can-gateway, rw-x, rw-y)"},
        BadCase{"kill_dynamics", with_faults("  - {name: f, target: dynamics, kind: process_kill, at_s: 1}\n"),
                "process_kill of 'dynamics' refused: the dynamics node is the clock master"},
        BadCase{"kill_until", with_faults("  - {name: f, target: adcs, kind: process_kill, at_s: 1, until_s: 2}\n"),
                "process_kill is instantaneous: no until_s"},
        BadCase{"kill_params", with_faults("  - {name: f, target: adcs, kind: process_kill, at_s: 1, params: {signal: TERM}}\n"),
                "unknown key"},
        BadCase{"hang_until", with_faults("  - {name: f, target: adcs, kind: process_hang, at_s: 1, until_s: 2, params: {duration_s: 1}}\n"),
                "process_hang lasts params.duration_s of wall time: no until_s"},
        BadCase{"hang_duration_missing", with_faults("  - {name: f, target: adcs, kind: process_hang, at_s: 1}\n"),
                "process_hang needs params.duration_s"},
        BadCase{"hang_duration_range", with_faults("  - {name: f, target: adcs, kind: process_hang, at_s: 1, params: {duration_s: 0}}\n"),
                "duration_s must be in (0, 60] s"},
        BadCase{"cutoff_until", with_faults("  - {name: f, target: sensors, kind: dds_cutoff, at_s: 1, until_s: 2, params: {duration_s: 1}}\n"),
                "dds_cutoff lasts params.duration_s of wall time: no until_s"},
        BadCase{"cutoff_duration_missing", with_faults("  - {name: f, target: sensors, kind: dds_cutoff, at_s: 1}\n"),
                "dds_cutoff needs params.duration_s"},
        BadCase{"cutoff_duration_range", with_faults("  - {name: f, target: sensors, kind: dds_cutoff, at_s: 1, params: {duration_s: 61}}\n"),
                "duration_s must be in (0, 60] s"},
        BadCase{"cutoff_unknown_node", with_faults("  - {name: f, target: gyro, kind: dds_cutoff, at_s: 1, params: {duration_s: 1}}\n"),
                "no node 'gyro' (nodes: dynamics, sensors, adcs, can-gateway, rw-x, rw-y)"},
        BadCase{"bus_loss_target", with_faults("  - {name: f, target: bus, kind: can_bus_loss, at_s: 1}\n"),
                "can_bus_loss target must be bus_a or bus_b, got 'bus'"},
        BadCase{"bus_loss_bus_b_single", with_faults("  - {name: f, target: bus_b, kind: can_bus_loss, at_s: 1}\n"),
                "can_bus_loss of bus_b: the scenario has one bus (can.redundant: false)"},
        BadCase{"bus_loss_params", with_faults("  - {name: f, target: bus_a, kind: can_bus_loss, at_s: 1, params: {fraction: 1}}\n"),
                "unknown key"},
        BadCase{"restart_policy", with_restart("{policy: sometimes}"),
                "unknown restart policy 'sometimes' (known: never, on_failure)"},
        BadCase{"restart_policy_missing", with_restart("{max_restarts: 2}"), "missing required key 'nodes[4].restart.policy'"},
        BadCase{"restart_max", with_restart("{policy: on_failure, max_restarts: 0}"), "max_restarts must be in [1, 100]"},
        BadCase{"restart_delay", with_restart("{policy: on_failure, delay_s: -1}"), "delay_s must be in [0, 60] s"},
        BadCase{"restart_key", with_restart("{policy: on_failure, tries: 2}"), "unknown key"},
        BadCase{"restart_dynamics", with("{name: dynamics, type: dynamics}",
                                         "{name: dynamics, type: dynamics, restart: {policy: on_failure}}"),
                "its restart policy can only be never"}),
    [](const auto& p) { return std::string(p.param.label); });

// Sensor faults (faults_sensor.cpp, injected by the sensors node): the gyro and the star
// tracker as targets, each kind on its own sensor, parameters ranged.
TEST(Scenario, SensorFaultsResolveToTheSensor) {
  TempDir dir;
  dir.write("sc.yaml", kSpacecraft);
  const auto s = load_scenario(dir.write(
      "scenario.yaml",
      with_faults("  - {name: b, target: gyro, kind: gyro_bias_step, at_s: 1, until_s: 2, params: {axis: y, bias_deg_s: -0.05}}\n"
                  "  - {name: n, target: gyro, kind: gyro_noise_rise, at_s: 1.05, params: {sigma_deg_s: 0.02}}\n"
                  "  - {name: d, target: gyro, kind: gyro_dropout, at_s: 3, until_s: 4}\n"
                  "  - {name: st, target: star_tracker, kind: star_tracker_blinding, at_s: 2}\n")));
  ASSERT_EQ(s.faults.size(), 4u);
  for (const auto& f : s.faults) {
    EXPECT_EQ(f.owner, hil::config::FaultOwner::sensors) << f.name;
    EXPECT_EQ(f.device, f.target) << f.name;  // the launcher pairs detections on the sensor's name
    EXPECT_FALSE(f.describe.empty()) << f.name;
  }
  const auto& b = s.faults[0];
  EXPECT_DOUBLE_EQ(b.num.at("axis"), 1.0);
  EXPECT_DOUBLE_EQ(b.num.at("bias_deg_s"), -0.05);
  EXPECT_EQ(b.at_tick, 10u);
  EXPECT_EQ(b.until_tick, 20u);
  EXPECT_EQ(b.describe, "gyro y bias -0.05 deg/s");
  EXPECT_DOUBLE_EQ(s.faults[1].num.at("sigma_deg_s"), 0.02);
  EXPECT_EQ(s.faults[1].at_tick, 11u);
  EXPECT_FALSE(s.faults[1].until_tick);
  EXPECT_TRUE(s.faults[2].num.empty());
  EXPECT_EQ(s.faults[3].device, "star_tracker");
  EXPECT_EQ(hil::config::fault_owner("star_tracker_blinding"), hil::config::FaultOwner::sensors);

  // A live command is checked the same way, and refused with the reason.
  const auto live = hil::config::parse_fault_command(s, "live", "gyro", "gyro_bias_step", "{axis: z, bias_deg_s: 1}",
                                                     3.0, 0.5);
  EXPECT_EQ(live.until_tick, 35u);
  EXPECT_DOUBLE_EQ(live.num.at("axis"), 2.0);
  try {
    (void)hil::config::parse_fault_command(s, "live2", "star_tracker", "gyro_dropout", "", 3.0, 0.0);
    ADD_FAILURE() << "accepted a gyro kind on the star tracker";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("gyro_dropout does not apply to 'star_tracker' (star_tracker kinds: "
                                         "star_tracker_blinding)"),
              std::string::npos) << e.what();
  }
}

TEST(ScenarioErrors, SensorFaultsNeedASensorsNode) {
  std::string text = with_faults("  - {name: f, target: gyro, kind: gyro_dropout, at_s: 1}\n");
  const std::string sensors = "  - {name: sensors, type: sensors}\n";
  text.erase(text.find(sensors), sensors.size());
  const std::string msg = error_of(text);
  EXPECT_NE(msg.find("no sensors node in the scenario to inject gyro_dropout"), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    SensorFaults, ScenarioErrors,
    ::testing::Values(
        BadCase{"sensor_target", with_faults("  - {name: f, target: sun_sensor, kind: gyro_dropout, at_s: 1}\n"),
                "no sensor 'sun_sensor' (sensors: gyro, star_tracker)"},
        BadCase{"sensor_wrong_sensor", with_faults("  - {name: f, target: gyro, kind: star_tracker_blinding, at_s: 1}\n"),
                "star_tracker_blinding does not apply to 'gyro' (gyro kinds: gyro_bias_step, gyro_noise_rise, "
                "gyro_dropout)"},
        BadCase{"bias_axis_missing", with_faults("  - {name: f, target: gyro, kind: gyro_bias_step, at_s: 1, params: {bias_deg_s: 0.1}}\n"),
                "gyro_bias_step needs params.axis (x, y or z)"},
        BadCase{"bias_axis", with_faults("  - {name: f, target: gyro, kind: gyro_bias_step, at_s: 1, params: {axis: w, bias_deg_s: 0.1}}\n"),
                "axis must be x, y or z, got 'w'"},
        BadCase{"bias_missing", with_faults("  - {name: f, target: gyro, kind: gyro_bias_step, at_s: 1, params: {axis: x}}\n"),
                "gyro_bias_step needs params.bias_deg_s"},
        BadCase{"bias_range", with_faults("  - {name: f, target: gyro, kind: gyro_bias_step, at_s: 1, params: {axis: x, bias_deg_s: 20}}\n"),
                "bias_deg_s must be in [-10, 10] deg/s, got 20"},
        BadCase{"bias_zero", with_faults("  - {name: f, target: gyro, kind: gyro_bias_step, at_s: 1, params: {axis: x, bias_deg_s: 0}}\n"),
                "bias_deg_s must be non-zero"},
        BadCase{"noise_missing", with_faults("  - {name: f, target: gyro, kind: gyro_noise_rise, at_s: 1}\n"),
                "gyro_noise_rise needs params.sigma_deg_s"},
        BadCase{"noise_range", with_faults("  - {name: f, target: gyro, kind: gyro_noise_rise, at_s: 1, params: {sigma_deg_s: 0}}\n"),
                "sigma_deg_s must be in (0, 10] deg/s"},
        BadCase{"dropout_params", with_faults("  - {name: f, target: gyro, kind: gyro_dropout, at_s: 1, params: {axis: x}}\n"),
                "unknown key"},
        BadCase{"blinding_until", with_faults("  - {name: f, target: star_tracker, kind: star_tracker_blinding, at_s: 2, until_s: 1}\n"),
                "until_s must be in (at_s, duration_s]"}),
    [](const auto& p) { return std::string(p.param.label); });
