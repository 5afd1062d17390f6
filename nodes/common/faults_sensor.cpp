// The sensor family: sensor faults, injected by the sensors node into the samples it makes from
// truth (nodes/sensors/sensor_faults.hpp).
//
// | kind | target | params | effect |
// |---|---|---|---|
// | `gyro_bias_step` | gyro | `axis` x/y/z, `bias_deg_s` [-10, 10], non-zero | that axis reads `bias_deg_s` more |
// | `gyro_noise_rise` | gyro | `sigma_deg_s` (0, 10] | white noise of that 1 sigma added on every axis |
// | `gyro_dropout` | gyro | — | samples still come every tick, flagged invalid, rate zeroed |
// | `star_tracker_blinding` | star_tracker | — | samples flagged invalid, attitude frozen at the last good one |
//
// spec.num holds `axis` (0, 1, 2), `bias_deg_s` and `sigma_deg_s` as given, in deg/s.
#include <cstdio>
#include <set>
#include <string>

#include "nodes/common/faults_family.hpp"

namespace hil::config::faults_detail {

namespace {

constexpr const char* kSensors = "gyro, star_tracker";

/// The sensor a kind applies to: "gyro" or "star_tracker".
std::string sensor_of(const std::string& kind) {
  return kind.rfind("gyro_", 0) == 0 ? "gyro" : "star_tracker";
}

std::string kinds_of(const std::string& sensor) {
  std::string out;
  for (const auto& k : sensor_fault_kinds()) {
    if (sensor_of(k.kind) == sensor) out += (out.empty() ? "" : ", ") + k.kind;
  }
  return out;
}

std::string deg_s(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+g deg/s", v);
  return buf;
}

}  // namespace

const std::vector<FaultKindInfo>& sensor_fault_kinds() {
  using O = FaultOwner;
  static const std::vector<FaultKindInfo> kinds{
      {"gyro_bias_step", O::sensors, "rate gyro: params.axis reads params.bias_deg_s more from at_s"},
      {"gyro_noise_rise", O::sensors, "rate gyro: white noise of params.sigma_deg_s added on every axis"},
      {"gyro_dropout", O::sensors, "rate gyro: samples flagged invalid (rate zeroed)"},
      {"star_tracker_blinding", O::sensors, "star tracker: samples flagged invalid (attitude frozen)"}};
  return kinds;
}

void resolve_sensor_fault(FaultSpec& spec, const FaultEntry& e) {
  const YamlReader target = e.entry.at("target");
  if (spec.target != "gyro" && spec.target != "star_tracker") {
    throw target.error("no sensor '" + spec.target + "' (sensors: " + kSensors + ")");
  }
  const std::string sensor = sensor_of(spec.kind);
  if (spec.target != sensor) {
    throw e.entry.at("kind").error(spec.kind + " does not apply to '" + spec.target + "' (" + spec.target +
                                   " kinds: " + kinds_of(spec.target) + ")");
  }
  const auto sensors = e.scenario.nodes_of(NodeType::sensors);
  if (sensors.empty()) throw target.error("no sensors node in the scenario to inject " + spec.kind);
  spec.device = spec.target;

  if (spec.kind == "gyro_bias_step") {
    e.allow({"axis", "bias_deg_s"});
    if (!e.has("axis")) throw e.entry.error("gyro_bias_step needs params.axis (x, y or z)");
    const YamlReader axis = e.params->at("axis");
    const std::string a = axis.as_string();
    if (a != "x" && a != "y" && a != "z") throw axis.error("axis must be x, y or z, got '" + a + "'");
    const double b = e.required(spec.kind, "bias_deg_s", -10.0, 10.0, false, false, " deg/s");
    if (b == 0.0) throw e.params->at("bias_deg_s").error("bias_deg_s must be non-zero");
    spec.num["axis"] = a == "x" ? 0.0 : a == "y" ? 1.0 : 2.0;
    spec.num["bias_deg_s"] = b;
    spec.describe = "gyro " + a + " bias " + deg_s(b);
  } else if (spec.kind == "gyro_noise_rise") {
    e.allow({"sigma_deg_s"});
    const double s = e.required(spec.kind, "sigma_deg_s", 0.0, 10.0, true, false, " deg/s");
    spec.num["sigma_deg_s"] = s;
    char buf[80];
    std::snprintf(buf, sizeof buf, "gyro noise + %g deg/s (1 sigma per axis)", s);
    spec.describe = buf;
  } else if (spec.kind == "gyro_dropout") {
    e.allow({});
    spec.describe = "gyro samples flagged invalid, rate zeroed";
  } else {  // star_tracker_blinding
    e.allow({});
    spec.describe = "star tracker samples flagged invalid, attitude frozen";
  }
}

}  // namespace hil::config::faults_detail
