// The can family: CAN faults (bus and frame level), injected by the CAN gateway.
//
// | kind | target | params | what |
// |---|---|---|---|
// | `can_frame_drop` | `bus` or a device | `fraction` (0, 1] (1), `ids`, `direction` | frames lost |
// | `can_frame_delay` | as above | `delay_ms` (0, 10000], `fraction`, `ids`, `direction` | frames late |
// | `can_frame_corrupt` | as above | `bits` [1, 64] (1), `fraction`, `ids`, `direction` | payload bits flipped |
// | `can_bus_off` | a device | `recovery_ms` [1.408, 600000] (1.408) | device's controller bus-off |
// | `can_babbling` | `bus` | `id` [0x001, 0x07F] (0x001), `rate_hz` (0, 20000] (2000) | a node floods `id` |
// | `can_bus_loss` | `bus_a` or `bus_b` | — (until_s: the medium comes back) | the whole bus dead |
// | `can_error_frames` | a device | `fraction` (0, 1] (0.5) | its transmissions destroyed by error frames |
//
// can_bus_loss is the medium failing (a cut harness, a shorted transceiver), injected by `hil
// run`, not the gateway: on SocketCAN it sets the interface down (`ip link set IFACE down`, so
// root), on the userspace bus it asks the bus server to lose every frame (SIGUSR1, hil-canbus).
// Every node on that bus is cut off at once; with can.redundant the devices and the gateway
// switch to the other bus (canopen_device.hpp, the gateway's bus switching).
//
// Frame faults act in the gateway's fault channel (bus/can/fault_channel.hpp) on the frames the
// gateway sends (`direction: tx`, as every device then sees them), receives (`rx`) or both
// (`both`, default). Their ids: `ids` (a list of 11-bit COB-IDs) or, without it, a device
// target's own COB-IDs (its TPDOs, RPDOs, SDO pair, heartbeat and EMCY) or, for `bus`, every
// frame but the SYNC and NMT. The SYNC is never a frame fault's: the emulated devices number
// control ticks by it, so losing one would desynchronise the bench, not model a fault the
// flight software could see. `can_bus_off` goes to the device runtime's test hook, object
// 0x2FF0 (canopen_device.hpp): the minimum recovery is 128 x 11 recessive bits at the bus's bit
// rate (1.408 ms at the testbed's 1 Mbit/s). `can_error_frames` goes to the device runtime's
// other hook, 0x2FF1 (a disturbed transceiver: that fraction of the node's transmissions is
// destroyed by an error frame and retried), and the node's own fault confinement follows:
// transmit error counter, error passive (EMCY 0x8120), bus-off.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "nodes/common/faults_family.hpp"

namespace hil::config::faults_detail {

namespace {

constexpr double kBitrate = 1'000'000.0;                   // the testbed bus (bus/can/bus_load.hpp)
constexpr double kBusOffMinMs = 128.0 * 11.0 / kBitrate * 1e3;  // CiA / ISO 11898-1 recovery
constexpr uint32_t kSyncId = 0x080, kNmtId = 0x000;
constexpr std::size_t kMaxIds = 32;  // can::kMaxFaultRuleIds

bool frame_kind(const std::string& k) {
  return k == "can_frame_drop" || k == "can_frame_delay" || k == "can_frame_corrupt";
}

// The gateway device the scenario calls `name` (its device name, wheel, thruster or joint).
const GatewayDevice* find_device(const Scenario& s, const std::string& name, std::string& all) {
  const GatewayDevice* found = nullptr;
  for (const auto* g : s.nodes_of(NodeType::can_gateway)) {
    for (const auto& d : g->gateway.devices) {
      all += (all.empty() ? "" : ", ") + d.name();
      bool match = d.name() == name || (d.kind == DeviceKind::reaction_wheel && d.wheel == name);
      for (const auto& t : d.thrusters) match |= t == name;
      for (const auto& j : d.joints) match |= j == name;
      if (match) found = &d;
    }
  }
  return found;
}

std::vector<uint32_t> cob_ids(uint8_t node) {
  std::vector<uint32_t> v;
  for (uint32_t base : {0x180u, 0x280u, 0x380u, 0x480u, 0x200u, 0x300u, 0x400u, 0x500u, 0x580u, 0x600u, 0x700u,
                        0x080u}) {
    v.push_back(base + node);
  }
  return v;
}

}  // namespace

const std::vector<FaultKindInfo>& can_fault_kinds() {
  using O = FaultOwner;
  static const std::vector<FaultKindInfo> kinds{
      {"can_frame_drop", O::can_gateway, "CAN: params.fraction of the frames (params.ids, or the target's) lost"},
      {"can_frame_delay", O::can_gateway, "CAN: frames (params.ids, or the target's) params.delay_ms late"},
      {"can_frame_corrupt", O::can_gateway, "CAN: params.bits payload bits flipped in params.fraction of the frames"},
      {"can_bus_off", O::can_gateway, "CAN: the device's controller goes bus-off for params.recovery_ms"},
      {"can_babbling", O::can_gateway, "CAN: a babbling node floods params.id at params.rate_hz"},
      {"can_bus_loss", O::launcher, "CAN: the whole bus (bus_a or bus_b) dead until until_s"},
      {"can_error_frames", O::can_gateway, "CAN: params.fraction of the device's transmissions destroyed by error frames"}};
  return kinds;
}

void resolve_can_fault(FaultSpec& spec, const FaultEntry& e) {
  const YamlReader& f = e.entry;
  const YamlReader target = f.at("target");
  if (spec.kind == "can_bus_loss") {
    if (spec.target != "bus_a" && spec.target != "bus_b") {
      throw target.error("can_bus_loss target must be bus_a or bus_b, got '" + spec.target + "'");
    }
    if (spec.target == "bus_b" && !e.scenario.can.redundant) {
      throw target.error("can_bus_loss of bus_b: the scenario has one bus (can.redundant: false)");
    }
    if (e.scenario.nodes_of(NodeType::can_gateway).empty()) {
      throw target.error("can_bus_loss: the scenario has no CAN bus (no can_gateway)");
    }
    e.allow({});
    spec.device = spec.target;
    const char letter = spec.target == "bus_a" ? 'A' : 'B';
    spec.describe = std::string("bus ") + letter + (letter == e.scenario.can.nominal ? " (nominal)" : " (redundant)") +
                    " dead: no frame passes" + (spec.until_s ? "" : ", for the rest of the run");
    return;
  }
  std::string devices;
  const bool bus = spec.target == "bus";
  const GatewayDevice* dev = bus ? nullptr : find_device(e.scenario, spec.target, devices);
  if (!bus && dev == nullptr) {
    const std::string what = spec.kind == "can_babbling" ? "'bus'" : "'bus' or a CAN device";
    throw target.error(spec.kind + " target must be " + what + ", got '" + spec.target + "' (devices: " +
                       (devices.empty() ? std::string("none, the scenario has no can_gateway") : devices) + ")");
  }
  if ((spec.kind == "can_bus_off" || spec.kind == "can_error_frames") && bus) {
    throw target.error(spec.kind + " needs a device target (whose controller it is), not 'bus'");
  }
  if (spec.kind == "can_babbling" && !bus) {
    throw target.error("can_babbling target must be 'bus' (the babbling node is a node of its own)");
  }
  spec.device = bus ? "bus" : dev->name();
  spec.node_id = bus ? 0 : dev->node_id;
  char buf[200];

  if (frame_kind(spec.kind)) {
    const bool drop = spec.kind == "can_frame_drop", delay = spec.kind == "can_frame_delay";
    std::set<std::string> keys{"fraction", "ids", "direction"};
    if (delay) keys.insert("delay_ms");
    if (spec.kind == "can_frame_corrupt") keys.insert("bits");
    e.allow(keys);
    spec.num["fraction"] = e.number("fraction", 1.0, 0.0, 1.0, true, false, "");
    if (delay) spec.num["delay_ms"] = e.required(spec.kind, "delay_ms", 0.0, 10000.0, true, false, " ms");
    if (!drop && !delay) {
      const double bits = e.number("bits", 1.0, 1.0, 64.0, false, false, " bits");
      if (bits != std::floor(bits)) throw e.params->at("bits").error("bits must be a whole number, got " + std::to_string(bits));
      spec.num["bits"] = bits;
    }
    double dir = 3;
    if (e.has("direction")) {
      const YamlReader d = e.params->at("direction");
      const std::string v = d.as_string();
      if (v == "tx") dir = 1;
      else if (v == "rx") dir = 2;
      else if (v == "both") dir = 3;
      else throw d.error("direction must be tx (frames the gateway sends), rx (frames it receives) or both, got '" + v + "'");
    }
    spec.num["direction"] = dir;
    std::vector<uint32_t> own = dev != nullptr ? cob_ids(dev->node_id) : std::vector<uint32_t>{};
    if (e.has("ids")) {
      const YamlReader list = e.params->at("ids");
      for (const auto& v : list.elements()) {
        const double x = v.as_double();
        if (!std::isfinite(x) || x != std::floor(x) || x < 0 || x > 0x7FF) {
          throw v.error("ids must be 11-bit CAN identifiers 0x000..0x7FF, got " + std::to_string(x));
        }
        const auto id = static_cast<uint32_t>(x);
        if (id == kSyncId) {
          throw v.error("ids: the SYNC (0x080) is the emulated devices' tick; a frame fault may not touch it");
        }
        if (dev != nullptr && std::find(own.begin(), own.end(), id) == own.end()) {
          throw v.error("ids: " + hex(id, 3) + " is not a COB-ID of " + dev->name() + " (node " +
                        hex(dev->node_id, 2) + "); use target: bus for other frames");
        }
        spec.ids.push_back(id);
      }
      if (spec.ids.empty()) throw list.error("ids must list at least one identifier (leave it out for all)");
      if (spec.ids.size() > kMaxIds) throw list.error("ids: at most 32 identifiers");
    } else if (dev != nullptr) {
      spec.ids = own;
    } else {
      spec.ids = {kSyncId, kNmtId};
      spec.num["ids_inverted"] = 1;
    }
    std::string ids;
    if (e.has("ids") || dev != nullptr) {
      for (std::size_t i = 0; i < spec.ids.size() && i < 4; ++i) ids += (ids.empty() ? "" : " ") + hex(spec.ids[i], 3);
      if (spec.ids.size() > 4) ids += " ... (" + std::to_string(spec.ids.size()) + " ids)";
    } else {
      ids = "every frame but SYNC and NMT";
    }
    const char* dirs = dir == 1 ? "sent by the gateway" : dir == 2 ? "received by the gateway" : "both ways";
    if (drop) {
      std::snprintf(buf, sizeof buf, "%.0f%% of the frames lost", spec.num["fraction"] * 100);
    } else if (delay) {
      std::snprintf(buf, sizeof buf, "%.0f%% of the frames %g ms late", spec.num["fraction"] * 100, spec.num["delay_ms"]);
    } else {
      std::snprintf(buf, sizeof buf, "%g bit(s) flipped in %.0f%% of the frames", spec.num["bits"],
                    spec.num["fraction"] * 100);
    }
    spec.describe = std::string(buf) + " (" + ids + ", " + dirs + ")";
  } else if (spec.kind == "can_bus_off") {
    if (spec.until_s) throw f.at("until_s").error("can_bus_off ends by itself after params.recovery_ms: no until_s");
    e.allow({"recovery_ms"});
    const double ms = e.number("recovery_ms", kBusOffMinMs, kBusOffMinMs - 1e-9, 600000.0, false, false,
                               " ms (128 x 11 bits at 1 Mbit/s is the minimum)");
    spec.num["recovery_ms"] = ms;
    const auto us = static_cast<uint32_t>(std::ceil(ms * 1000.0 - 1e-6));
    spec.inject = {FaultWrite{0x2FF0, 0, us, 4}};
    spec.device_answers_inject = false;  // its controller is off the bus before the answer leaves
    std::snprintf(buf, sizeof buf, "0x2ff0 = %u us: bus-off, recovery after %g ms, on node ", us, ms);
    spec.describe = buf + hex(spec.node_id, 2);
  } else if (spec.kind == "can_error_frames") {
    e.allow({"fraction"});
    const double fr = e.number("fraction", 0.5, 0.0, 1.0, true, false, "");
    const auto pm = static_cast<uint32_t>(std::lround(fr * 1000.0));
    if (pm == 0) throw e.params->at("fraction").error("fraction must be at least 0.001 (per mille resolution)");
    spec.num["fraction"] = static_cast<double>(pm) / 1000.0;
    spec.inject = {FaultWrite{0x2FF1, 0, pm, 2}};
    spec.clear = {FaultWrite{0x2FF1, 0, 0, 2}};
    std::snprintf(buf, sizeof buf, "0x2ff1 = %u per mille: transmissions destroyed by error frames, on node ", pm);
    spec.describe = buf + hex(spec.node_id, 2);
  } else if (spec.kind == "can_babbling") {
    e.allow({"id", "rate_hz"});
    // 0x001..0x07F: above NMT, below SYNC and every device's COB-ID: the highest priorities
    // on a CANopen bus, which no node of the predefined connection set sends.
    const double id = e.number("id", 0x001, 0x001, 0x07F, false, false, " (above NMT, below SYNC)");
    if (id != std::floor(id)) throw e.params->at("id").error("id must be a whole number");
    spec.num["id"] = id;
    spec.num["rate_hz"] = e.number("rate_hz", 2000.0, 0.0, 20000.0, true, false, " Hz");
    spec.ids = {static_cast<uint32_t>(id)};
    std::snprintf(buf, sizeof buf, "a node floods id 0x%03x at %g Hz", static_cast<unsigned>(id), spec.num["rate_hz"]);
    spec.describe = buf;
  } else {
    throw std::logic_error("no can fault kind '" + spec.kind + "'");
  }
}

}  // namespace hil::config::faults_detail
