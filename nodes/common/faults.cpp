#include "nodes/common/faults.hpp"

#include <yaml-cpp/yaml.h>

#include <csignal>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "nodes/common/faults_family.hpp"
#include "nodes/common/scenario.hpp"
#include "nodes/common/yaml_reader.hpp"

namespace hil::config {

int dds_cutoff_signal() noexcept { return SIGRTMIN; }

namespace fd = faults_detail;

const std::vector<FaultKindInfo>& fault_catalogue() {
  static const std::vector<FaultKindInfo> all = [] {
    std::vector<FaultKindInfo> v;
    for (const auto* family : {&fd::device_fault_kinds(), &fd::can_fault_kinds(), &fd::sensor_fault_kinds(),
                               &fd::process_fault_kinds()}) {
      v.insert(v.end(), family->begin(), family->end());
    }
    return v;
  }();
  return all;
}

const std::vector<std::string>& fault_kinds() {
  static const std::vector<std::string> kinds = [] {
    std::vector<std::string> v;
    for (const auto& k : fault_catalogue()) v.push_back(k.kind);
    return v;
  }();
  return kinds;
}

std::optional<FaultOwner> fault_owner(const std::string& kind) {
  for (const auto& k : fault_catalogue()) {
    if (k.kind == kind) return k.owner;
  }
  return std::nullopt;
}

namespace faults_detail {

std::string hex(unsigned v, int width) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*x", width, v);
  return buf;
}

double FaultEntry::number(const std::string& key, double def, double lo, double hi, bool lo_open, bool hi_open,
                          const std::string& unit) const {
  if (!has(key)) return def;
  const YamlReader v = params->at(key);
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

double FaultEntry::required(const std::string& kind, const std::string& key, double lo, double hi, bool lo_open,
                            bool hi_open, const std::string& unit) const {
  if (!has(key)) throw entry.error(kind + " needs params." + key);
  return number(key, 0.0, lo, hi, lo_open, hi_open, unit);
}

}  // namespace faults_detail

namespace {

std::string known_kinds() {
  std::string out;
  for (const auto& k : fault_kinds()) out += (out.empty() ? "" : ", ") + k;
  return out;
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
    const auto owner = fault_owner(spec.kind);
    if (!owner) throw kind.error("unknown fault kind '" + spec.kind + "' (known: " + known_kinds() + ")");
    spec.owner = *owner;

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
      const double u = until->as_double();
      if (!std::isfinite(u) || u <= spec.at_s || u > s.duration_s) {
        throw until->error("until_s must be in (at_s, duration_s], got " + std::to_string(u));
      }
      spec.until_s = u;
      spec.until_tick = static_cast<uint64_t>(std::ceil(u / period_s - 1e-9));
    }
    spec.target = f.at("target").as_string();
    const auto params = f.find("params");
    if (params && !params->is_map()) throw params->error("params must be a mapping");
    const fd::FaultEntry entry{f, params, s};
    bool device = false, can = false;
    for (const auto& k : fd::device_fault_kinds()) device |= k.kind == spec.kind;
    for (const auto& k : fd::can_fault_kinds()) can |= k.kind == spec.kind;
    if (device) {
      fd::resolve_device_fault(spec, entry);
    } else if (can) {
      fd::resolve_can_fault(spec, entry);
    } else if (spec.owner == FaultOwner::sensors) {
      fd::resolve_sensor_fault(spec, entry);
    } else {
      fd::resolve_process_fault(spec, entry);
    }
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
