#include "nodes/common/device_profile.hpp"

#include <cstdio>
#include <cstdlib>
#include <set>

#include "nodes/common/yaml_reader.hpp"

#ifndef HIL_SOURCE_CONFIG_DIR
#define HIL_SOURCE_CONFIG_DIR "config"
#endif

namespace hil::config {

namespace {

std::string hex(uint32_t v, int width) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", width, v);
  return buf;
}

const std::set<std::string>& known_commands(DeviceKind k) {
  static const std::set<std::string> wheel{"torque_Nm"}, valve{"on_time_s"}, gimbal{"torque_Nm"};
  return k == DeviceKind::reaction_wheel ? wheel : k == DeviceKind::thruster_valve ? valve : gimbal;
}
const std::set<std::string>& known_telemetry(DeviceKind k) {
  static const std::set<std::string> wheel{"speed_rad_s", "torque_Nm", "status"},
      valve{"on_time_s", "cycles"}, gimbal{"angle_rad", "rate_rad_s", "torque_Nm", "status"};
  return k == DeviceKind::reaction_wheel ? wheel : k == DeviceKind::thruster_valve ? valve : gimbal;
}

std::string join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s) out += (out.empty() ? "" : ", ") + x;
  return out;
}

uint32_t as_u32(const YamlReader& v) {
  const int64_t x = v.as_int();
  if (x < 0 || x > 0xFFFFFFFFll) throw v.error("must be 0..0xFFFFFFFF");
  return static_cast<uint32_t>(x);
}

const canopen::EdsSubObject* eds_sub(const canopen::Eds& eds, uint16_t index, uint8_t sub) {
  const canopen::EdsObject* o = eds.find(index);
  if (o == nullptr) return nullptr;
  for (const auto& s : o->subs) {
    if (s.sub == sub) return &s;
  }
  return nullptr;
}

std::vector<FieldBinding> parse_bindings(const YamlReader& map, const std::set<std::string>& known,
                                         const std::vector<canopen::PdoLayout>& layouts,
                                         canopen::PdoDirection dir, std::size_t channels,
                                         const std::string& eds_name) {
  std::vector<FieldBinding> out;
  if (!map.is_map()) throw map.error("expected a mapping of field: {index, sub|sub_first, scale}");
  for (const auto& kv : map.node()) {
    const std::string field = kv.first.as<std::string>();
    const YamlReader b = map.at(field);
    if (!known.contains(field)) throw b.error("unknown field '" + field + "' (known: " + join(known) + ")");
    b.check_keys({"index", "sub", "sub_first", "scale"});
    FieldBinding f;
    f.field = field;
    const int64_t index = b.at("index").as_int();
    if (index < 1 || index > 0xFFFF) throw b.at("index").error("must be 0x0001..0xFFFF");
    f.index = static_cast<uint16_t>(index);
    if (b.has("sub") == b.has("sub_first")) throw b.error("give exactly one of 'sub' or 'sub_first'");
    const YamlReader s = b.has("sub") ? b.at("sub") : b.at("sub_first");
    const int64_t sub = s.as_int();
    if (sub < 0 || sub > 0xFF) throw s.error("must be 0..255");
    f.sub = static_cast<uint8_t>(sub);
    f.per_channel = b.has("sub_first");
    f.scale = b.get_double("scale", 1.0);
    if (!(f.scale != 0.0)) throw b.at("scale").error("must be non-zero");
    const std::size_t n = f.per_channel ? channels : 1;
    for (std::size_t c = 0; c < n; ++c) {
      const auto sc = static_cast<uint8_t>(f.sub + c);
      bool carried = false;
      for (const auto& l : layouts) carried |= l.direction == dir && l.valid && l.find(f.index, sc);
      if (!carried) {
        throw b.error("object " + hex(f.index, 4) + "sub" + std::to_string(sc) + " is not carried by any valid " +
                      (dir == canopen::PdoDirection::receive ? "RPDO" : "TPDO") + " of " + eds_name);
      }
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace

const char* device_kind_name(DeviceKind k) noexcept {
  switch (k) {
    case DeviceKind::reaction_wheel: return "reaction_wheel";
    case DeviceKind::thruster_valve: return "thruster_valve";
    case DeviceKind::gimbal_motor: return "gimbal_motor";
  }
  return "?";
}

const FieldBinding* DeviceProfile::command(const std::string& field) const noexcept {
  for (const auto& b : commands) {
    if (b.field == field) return &b;
  }
  return nullptr;
}
const YamlReader& DeviceProfile::model_node() const {
  if (!model) {
    throw ConfigError(file.string() + ": no 'model:' mapping (the emulated device's physical parameters)");
  }
  return *model;
}

const FieldBinding* DeviceProfile::telemetry_field(const std::string& field) const noexcept {
  for (const auto& b : telemetry) {
    if (b.field == field) return &b;
  }
  return nullptr;
}

std::filesystem::path default_devices_dir() {
  if (const char* env = std::getenv("HIL_CONFIG_DIR"); env != nullptr && *env != '\0') {
    return std::filesystem::path(env) / "devices";
  }
  return std::filesystem::path(HIL_SOURCE_CONFIG_DIR) / "devices";
}

std::filesystem::path default_profile_path(DeviceKind kind) {
  return default_devices_dir() / (std::string(device_kind_name(kind)) + ".yaml");
}

DeviceProfile load_device_profile(const std::filesystem::path& file, DeviceKind kind,
                                  uint8_t node_id, std::size_t channels) {
  const YamlReader root = YamlReader::load_file(file);
  root.check_keys({"eds", "identity", "heartbeat_consumer_ms", "boot_timeout_ms", "configure",
                   "commands", "telemetry", "model"});
  DeviceProfile p;
  p.file = file;
  const YamlReader eds_key = root.at("eds");
  p.eds_file = file.parent_path() / eds_key.as_string();
  try {
    p.eds = canopen::parse_eds(p.eds_file);
  } catch (const canopen::EdsError& e) {
    throw eds_key.error(std::string("in the EDS: ") + e.what());
  }
  std::vector<canopen::PdoLayout> layouts;
  try {
    layouts = canopen::pdo_layouts_from_eds(p.eds, node_id);
  } catch (const canopen::PdoLayoutError& e) {
    throw eds_key.error(e.what());
  }
  const YamlReader id = root.at("identity");
  id.check_keys({"vendor_id", "product_code", "revision"});
  p.vendor_id = as_u32(id.at("vendor_id"));
  p.product_code = as_u32(id.at("product_code"));
  if (id.has("revision")) p.revision = as_u32(id.at("revision"));
  const int64_t hb = root.get_int("heartbeat_consumer_ms", 500);
  if (hb < 0 || hb > 65535) throw root.at("heartbeat_consumer_ms").error("must be 0..65535 (0 = not monitored)");
  p.heartbeat_consumer_ms = static_cast<uint16_t>(hb);
  p.boot_timeout_ms = root.get_int("boot_timeout_ms", 5000);
  if (p.boot_timeout_ms < 100 || p.boot_timeout_ms > 600000) {
    throw root.at("boot_timeout_ms").error("must be 100..600000");
  }
  if (const auto conf = root.find("configure")) {
    for (const auto& w : conf->elements()) {
      w.check_keys({"index", "sub", "value"});
      SdoWrite s;
      const int64_t index = w.at("index").as_int();
      const int64_t sub = w.get_int("sub", 0);
      if (index < 1 || index > 0xFFFF || sub < 0 || sub > 0xFF) throw w.error("index 0x0001..0xFFFF, sub 0..255");
      s.index = static_cast<uint16_t>(index);
      s.sub = static_cast<uint8_t>(sub);
      s.value = w.at("value").as_double();
      const auto* o = eds_sub(p.eds, s.index, s.sub);
      if (o == nullptr) {
        throw w.error("object " + hex(s.index, 4) + "sub" + std::to_string(s.sub) + " is not in " +
                      p.eds_file.filename().string());
      }
      if (o->access == canopen::Access::ro || o->access == canopen::Access::constant) {
        throw w.error("object " + hex(s.index, 4) + "sub" + std::to_string(s.sub) + " is read-only");
      }
      if (!canopen::is_numeric(o->type)) throw w.error("only numeric objects can be configured");
      s.type = o->type;
      p.configure.push_back(s);
    }
  }
  const std::string eds_name = p.eds_file.filename().string();
  p.commands = parse_bindings(root.at("commands"), known_commands(kind), layouts,
                              canopen::PdoDirection::receive, channels, eds_name);
  p.telemetry = parse_bindings(root.at("telemetry"), known_telemetry(kind), layouts,
                               canopen::PdoDirection::transmit, channels, eds_name);
  p.model = root.find("model");
  return p;
}

}  // namespace hil::config
