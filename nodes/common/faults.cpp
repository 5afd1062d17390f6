#include "nodes/common/faults.hpp"

#include <cmath>
#include <cstdio>
#include <set>

#include "nodes/common/scenario.hpp"
#include "nodes/common/yaml_reader.hpp"

#include <yaml-cpp/yaml.h>
#include <algorithm>

namespace hil::config {

const std::vector<std::string>& fault_kinds() {
  static const std::vector<std::string> kinds{
      "wheel_seized",     "wheel_friction_rise", "wheel_torque_loss", "wheel_speed_stuck",
      "device_power_off", "valve_stuck_closed",  "valve_stuck_open",  "valve_degraded",
      "gimbal_jammed",    "gimbal_encoder_glitch", "gimbal_backlash_growth"};
  return kinds;
}

namespace {

std::string known_kinds() {
  std::string out;
  for (const auto& k : fault_kinds()) out += (out.empty() ? "" : ", ") + k;
  return out;
}

std::string hex(unsigned v, int width) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*x", width, v);
  return buf;
}

// A number of params within [lo, hi] (open at the ends the flags say).
double param(const YamlReader& params, const std::string& key, double def, double lo, double hi,
             bool lo_open, bool hi_open, const std::string& unit) {
  if (!params.has(key)) return def;
  const YamlReader v = params.at(key);
  const double x = v.as_double();
  const bool ok = std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  if (!ok) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s must be in %s%g, %g%s%s, got %g", key.c_str(), lo_open ? "(" : "[", lo, hi,
                  hi_open ? ")" : "]", unit.c_str(), x);
    throw v.error(buf);
  }
  return x;
}

}  // namespace

std::vector<FaultSpec> parse_faults(const YamlReader& list, const Scenario& s) {
  std::vector<FaultSpec> out;
  std::set<std::string> names;
  for (const auto& f : list.elements()) {
    f.check_keys({"name", "target", "kind", "at_s", "until_s", "params"});
    FaultSpec spec;
    const YamlReader name = f.at("name");
    spec.name = name.as_string();
    if (spec.name.empty() || spec.name.size() > 31) throw name.error("fault name must be 1..31 characters");
    for (char c : spec.name) {
      if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_')) {
        throw name.error("fault name '" + spec.name + "' may use only a-z, 0-9, '-' and '_'");
      }
    }
    if (!names.insert(spec.name).second) throw name.error("fault name '" + spec.name + "' used twice");
    const YamlReader kind = f.at("kind");
    spec.kind = kind.as_string();
    bool known = false;
    for (const auto& k : fault_kinds()) known |= k == spec.kind;
    if (!known) throw kind.error("unknown fault kind '" + spec.kind + "' (known: " + known_kinds() + ")");

    // Timing.
    const YamlReader at = f.at("at_s");
    spec.at_s = at.as_double();
    if (!std::isfinite(spec.at_s) || spec.at_s < 0 || spec.at_s >= s.duration_s) {
      throw at.error("at_s must be in [0, duration_s = " + std::to_string(s.duration_s) + "), got " +
                     std::to_string(spec.at_s));
    }
    const double period_s = static_cast<double>(s.time.control_period_ns) * 1e-9;
    spec.at_tick = static_cast<uint64_t>(std::ceil(spec.at_s / period_s - 1e-9));
    if (auto until = f.find("until_s")) {
      if (spec.kind == "device_power_off") {
        throw until->error("device_power_off ends by itself after params.duration_ms: no until_s");
      }
      const double u = until->as_double();
      if (!std::isfinite(u) || u <= spec.at_s || u > s.duration_s) {
        throw until->error("until_s must be in (at_s, duration_s], got " + std::to_string(u));
      }
      spec.until_s = u;
      spec.until_tick = static_cast<uint64_t>(std::ceil(u / period_s - 1e-9));
    }

    // Target: a device of the gateway, by the name the scenario gives it.
    const YamlReader target = f.at("target");
    spec.target = target.as_string();
    const GatewayDevice* dev = nullptr;
    int channel = -1;
    std::string devices;
    for (const auto* g : s.nodes_of(NodeType::can_gateway)) {
      for (const auto& d : g->gateway.devices) {
        if (d.kind == DeviceKind::reaction_wheel) {
          devices += (devices.empty() ? "" : ", ") + d.wheel;
          if (d.wheel == spec.target) dev = &d, channel = 0;
        }
        for (std::size_t i = 0; i < d.thrusters.size(); ++i) {
          devices += (devices.empty() ? "" : ", ") + d.thrusters[i];
          if (d.thrusters[i] == spec.target) dev = &d, channel = static_cast<int>(i);
        }
        for (std::size_t i = 0; i < d.joints.size(); ++i) {
          devices += (devices.empty() ? "" : ", ") + d.joints[i];
          if (d.joints[i] == spec.target) dev = &d, channel = static_cast<int>(i);
        }
      }
    }
    if (dev == nullptr) {
      throw target.error("no CAN device drives '" + spec.target + "' (devices: " +
                         (devices.empty() ? std::string("none, the scenario has no can_gateway") : devices) + ")");
    }
    const std::string family = spec.kind.substr(0, spec.kind.find('_'));
    const bool fits = (family == "wheel" && dev->kind == DeviceKind::reaction_wheel) ||
                      (spec.kind == "device_power_off" && dev->kind == DeviceKind::reaction_wheel) ||
                      (family == "valve" && dev->kind == DeviceKind::thruster_valve) ||
                      (family == "gimbal" && dev->kind == DeviceKind::gimbal_motor);
    if (!fits) {
      throw kind.error(spec.kind + " does not apply to '" + spec.target + "', a " + device_kind_name(dev->kind) +
                       (spec.kind == "device_power_off" ? " (power-off is emulated by the reaction wheel only)" : ""));
    }
    spec.device = dev->name();
    spec.node_id = dev->node_id;

    // Parameters, checked per kind; unknown ones refused.
    const auto params = f.find("params");
    if (params && !params->is_map()) throw params->error("params must be a mapping");
    const YamlReader p = params ? *params : f;  // f itself has none of the keys looked up below
    auto allow = [&](const std::set<std::string>& keys) {
      if (params) params->check_keys(keys);
    };
    using W = FaultWrite;
    if (spec.kind == "wheel_seized") {
      allow({});
      spec.inject = {W{0x2203, 1, 1, 1}};
      spec.clear = {W{0x2203, 1, 0, 1}};
    } else if (spec.kind == "wheel_friction_rise") {
      allow({"factor"});
      if (!params || !params->has("factor")) throw f.error("wheel_friction_rise needs params.factor");
      const double k = param(p, "factor", 1.0, 0.0, 60.0, true, false, " x nominal");
      spec.inject = {W{0x2203, 2, static_cast<uint32_t>(std::lround(k * 1000.0)), 2}};
      spec.clear = {W{0x2203, 2, 1000, 2}};
    } else if (spec.kind == "wheel_torque_loss") {
      allow({"available"});
      const double a = param(p, "available", 0.0, 0.0, 1.0, false, false, " of the commanded torque");
      spec.inject = {W{0x2203, 3, static_cast<uint32_t>(std::lround(a * 1000.0)), 2}};
      spec.clear = {W{0x2203, 3, 1000, 2}};
    } else if (spec.kind == "wheel_speed_stuck") {
      allow({});
      spec.inject = {W{0x2203, 4, 1, 1}};
      spec.clear = {W{0x2203, 4, 0, 1}};
    } else if (spec.kind == "device_power_off") {
      allow({"duration_ms"});
      if (!params || !params->has("duration_ms")) throw f.error("device_power_off needs params.duration_ms");
      const double ms = param(p, "duration_ms", 0.0, 1.0, 600000.0, false, false, " ms");
      spec.inject = {W{0x2203, 5, static_cast<uint32_t>(std::lround(ms)), 4}};
      spec.device_answers_inject = false;
    } else if (family == "valve") {
      allow(spec.kind == "valve_degraded" ? std::set<std::string>{"valves", "thrust"}
                                          : std::set<std::string>{"valves"});
      uint32_t mask = 0;
      if (params && params->has("valves")) {
        for (const auto& v : params->at("valves").elements()) {
          const std::string n = v.as_string();
          bool found = false;
          for (std::size_t i = 0; i < dev->thrusters.size(); ++i) {
            if (dev->thrusters[i] == n) mask |= 1u << i, found = true;
          }
          if (!found) throw v.error("'" + n + "' is not a valve of the device of '" + spec.target + "'");
        }
      } else {
        mask = 1u << channel;
      }
      const uint8_t sub = spec.kind == "valve_stuck_closed" ? 1 : spec.kind == "valve_stuck_open" ? 2 : 3;
      spec.inject = {W{0x2203, sub, mask, 1}};
      spec.clear = {W{0x2203, sub, 0, 1}};
      if (spec.kind == "valve_degraded") {
        if (!params || !params->has("thrust")) throw f.error("valve_degraded needs params.thrust");
        const double t = param(p, "thrust", 1.0, 0.0, 1.0, false, true, " of nominal");
        spec.inject.push_back(W{0x2203, 4, static_cast<uint32_t>(std::lround((1.0 - t) * 1000.0)), 2});
        spec.clear.push_back(W{0x2203, 4, 0, 2});
      }
    } else {  // gimbal
      const auto axis = static_cast<uint8_t>(channel + 1);
      if (spec.kind == "gimbal_backlash_growth") {
        allow({"growth_deg"});
        if (!params || !params->has("growth_deg")) throw f.error("gimbal_backlash_growth needs params.growth_deg");
        const double g = param(p, "growth_deg", 0.0, 0.0, 1.0, true, false, " deg");
        spec.inject = {W{0x2204, axis, static_cast<uint32_t>(std::lround(g * M_PI / 180.0 * 1e6)), 4}};
        spec.clear = {W{0x2204, axis, 0, 4}};
      } else {
        allow({});
        spec.inject = {W{0x2203, axis, spec.kind == "gimbal_jammed" ? 1u : 2u, 1}};
        spec.clear = {W{0x2203, axis, 0, 1}};
      }
    }
    for (const auto& w : spec.inject) {
      spec.describe += (spec.describe.empty() ? "" : ", ") + hex(w.index, 4) + "." + std::to_string(w.sub) +
                       " = " + std::to_string(w.value);
    }
    spec.describe += " on node " + hex(spec.node_id, 2);
    out.push_back(std::move(spec));
  }
  return out;
}

FaultSpec parse_fault_command(const Scenario& s, const std::string& name, const std::string& target,
                              const std::string& kind, const std::string& params_yaml, double at_s, double for_s) {
  if (!std::isfinite(for_s) || for_s < 0) throw ConfigError("fault command: --for must be >= 0 s");
  YAML::Node entry;
  entry["name"] = name;
  entry["target"] = target;
  entry["kind"] = kind;
  entry["at_s"] = at_s;
  if (for_s > 0) entry["until_s"] = std::min(at_s + for_s, s.duration_s);
  if (!params_yaml.empty()) {
    try {
      entry["params"] = YAML::Load(params_yaml);
    } catch (const YAML::Exception& e) {
      throw ConfigError("fault command: params '" + params_yaml + "': YAML syntax error: " + e.msg);
    }
  }
  YAML::Node list;
  list.push_back(entry);
  try {
    auto specs = parse_faults(YamlReader(list, "fault command", "faults"), s);
    return std::move(specs.front());
  } catch (const ConfigError& e) {
    // "fault command:N: key 'faults[0].x': reason" -> "key 'x': reason"
    std::string why = e.what();
    if (why.rfind("fault command:", 0) == 0) {
      if (const auto colon = why.find(": "); colon != std::string::npos) why.erase(0, colon + 2);
    }
    if (const auto at = why.find("faults[0]."); at != std::string::npos) why.erase(at, 10);
    if (const auto at = why.find("'faults[0]'"); at != std::string::npos) why.replace(at, 11, "'fault'");
    throw ConfigError(why);
  }
}

}  // namespace hil::config
