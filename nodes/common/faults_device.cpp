// The device family: faults of the emulated CANopen devices, injected by the CAN gateway with
// SDO writes on the device's fault-injection objects (table in faults.hpp).
#include <cmath>
#include <set>

#include "nodes/common/faults_family.hpp"

namespace hil::config::faults_detail {

const std::vector<FaultKindInfo>& device_fault_kinds() {
  using O = FaultOwner;
  static const std::vector<FaultKindInfo> kinds{
      {"wheel_seized", O::can_gateway, "reaction wheel: bearing seized (stall EMCY 0x7121)"},
      {"wheel_friction_rise", O::can_gateway, "reaction wheel: friction x params.factor"},
      {"wheel_torque_loss", O::can_gateway, "reaction wheel: only params.available of the torque"},
      {"wheel_speed_stuck", O::can_gateway, "reaction wheel: tachometer stuck"},
      {"device_power_off", O::can_gateway, "reaction wheel: power cut for params.duration_ms"},
      {"valve_stuck_closed", O::can_gateway, "thruster valve: stuck closed"},
      {"valve_stuck_open", O::can_gateway, "thruster valve: stuck open (EMCY 0x5000)"},
      {"valve_degraded", O::can_gateway, "thruster valve: params.thrust of nominal"},
      {"valve_leak", O::can_gateway, "thruster valve: a closed valve lets params.flow of the nominal flow through"},
      {"gimbal_jammed", O::can_gateway, "gimbal motor: axis jammed (params.silent 1: the drive does not notice)"},
      {"gimbal_encoder_glitch", O::can_gateway, "gimbal motor: encoder glitches"},
      {"gimbal_backlash_growth", O::can_gateway, "gimbal motor: backlash + params.growth_deg"}};
  return kinds;
}

void resolve_device_fault(FaultSpec& spec, const FaultEntry& e) {
  const Scenario& s = e.scenario;
  const YamlReader& f = e.entry;
  const auto& params = e.params;
  if (spec.kind == "device_power_off" && spec.until_s) {
    throw f.at("until_s").error("device_power_off ends by itself after params.duration_ms: no until_s");
  }
  const YamlReader kind = f.at("kind");
  // Target: a device of the gateway, by the name the scenario gives it.
  const YamlReader target = f.at("target");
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
  auto allow = [&](const std::set<std::string>& keys) { e.allow(keys); };
  using W = FaultWrite;
  if (spec.kind == "wheel_seized") {
    allow({});
    spec.inject = {W{0x2203, 1, 1, 1}};
    spec.clear = {W{0x2203, 1, 0, 1}};
  } else if (spec.kind == "wheel_friction_rise") {
    allow({"factor"});
    if (!params || !params->has("factor")) throw f.error("wheel_friction_rise needs params.factor");
    const double k = e.number("factor", 1.0, 0.0, 60.0, true, false, " x nominal");
    spec.inject = {W{0x2203, 2, static_cast<uint32_t>(std::lround(k * 1000.0)), 2}};
    spec.clear = {W{0x2203, 2, 1000, 2}};
  } else if (spec.kind == "wheel_torque_loss") {
    allow({"available"});
    const double a = e.number("available", 0.0, 0.0, 1.0, false, false, " of the commanded torque");
    spec.inject = {W{0x2203, 3, static_cast<uint32_t>(std::lround(a * 1000.0)), 2}};
    spec.clear = {W{0x2203, 3, 1000, 2}};
  } else if (spec.kind == "wheel_speed_stuck") {
    allow({});
    spec.inject = {W{0x2203, 4, 1, 1}};
    spec.clear = {W{0x2203, 4, 0, 1}};
  } else if (spec.kind == "device_power_off") {
    allow({"duration_ms"});
    if (!params || !params->has("duration_ms")) throw f.error("device_power_off needs params.duration_ms");
    const double ms = e.number("duration_ms", 0.0, 1.0, 600000.0, false, false, " ms");
    spec.inject = {W{0x2203, 5, static_cast<uint32_t>(std::lround(ms)), 4}};
    spec.device_answers_inject = false;
  } else if (family == "valve") {
    allow(spec.kind == "valve_degraded" ? std::set<std::string>{"valves", "thrust"}
          : spec.kind == "valve_leak"       ? std::set<std::string>{"valves", "flow"}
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
    const uint8_t sub = spec.kind == "valve_stuck_closed" ? 1
                        : spec.kind == "valve_stuck_open" ? 2
                        : spec.kind == "valve_leak"       ? 5
                                                          : 3;
    spec.inject = {W{0x2203, sub, mask, 1}};
    spec.clear = {W{0x2203, sub, 0, 1}};
    if (spec.kind == "valve_degraded") {
      if (!params || !params->has("thrust")) throw f.error("valve_degraded needs params.thrust");
      const double t = e.number("thrust", 1.0, 0.0, 1.0, false, true, " of nominal");
      spec.inject.push_back(W{0x2203, 4, static_cast<uint32_t>(std::lround((1.0 - t) * 1000.0)), 2});
      spec.clear.push_back(W{0x2203, 4, 0, 2});
    }
    if (spec.kind == "valve_leak") {
      const double fl = e.required(spec.kind, "flow", 0.0, 1.0, true, false, " of the nominal flow");
      spec.inject.push_back(W{0x2203, 6, static_cast<uint32_t>(std::lround(fl * 1000.0)), 2});
      spec.clear.push_back(W{0x2203, 6, 0, 2});
    }
  } else {  // gimbal
    const auto axis = static_cast<uint8_t>(channel + 1);
    if (spec.kind == "gimbal_backlash_growth") {
      allow({"growth_deg"});
      if (!params || !params->has("growth_deg")) throw f.error("gimbal_backlash_growth needs params.growth_deg");
      const double g = e.number("growth_deg", 0.0, 0.0, 1.0, true, false, " deg");
      spec.inject = {W{0x2204, axis, static_cast<uint32_t>(std::lround(g * M_PI / 180.0 * 1e6)), 4}};
      spec.clear = {W{0x2204, axis, 0, 4}};
    } else if (spec.kind == "gimbal_jammed") {
      allow({"silent"});
      // silent: 1 = the drive does not notice (no EMCY 0x5000, no fault bit): only the flight
      // software's angle residual can tell.
      const double silent = e.number("silent", 0.0, 0.0, 1.0, false, false, "");
      if (silent != 0.0 && silent != 1.0) throw f.error("gimbal_jammed params.silent must be 0 or 1");
      spec.inject = {W{0x2203, axis, silent == 1.0 ? 5u : 1u, 1}};
      spec.clear = {W{0x2203, axis, 0, 1}};
    } else {
      allow({});
      spec.inject = {W{0x2203, axis, 2u, 1}};
      spec.clear = {W{0x2203, axis, 0, 1}};
    }
  }
  for (const auto& w : spec.inject) {
    spec.describe += (spec.describe.empty() ? "" : ", ") + hex(w.index, 4) + "." + std::to_string(w.sub) +
                     " = " + std::to_string(w.value);
  }
  spec.describe += " on node " + hex(spec.node_id, 2);
}

}  // namespace hil::config::faults_detail
