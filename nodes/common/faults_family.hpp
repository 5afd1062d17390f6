#pragma once
/// @file faults_family.hpp
/// Inside the fault catalogue: each family of faults (device, CAN, sensor, process) lists its
/// kinds and resolves one `faults:` entry of its kinds into a FaultSpec. parse_faults() (in
/// faults.cpp) checks what every entry shares (name, kind, at_s, until_s) and hands the rest
/// to the kind's family. Not part of the public interface: include faults.hpp.

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "nodes/common/faults.hpp"
#include "nodes/common/scenario.hpp"
#include "nodes/common/yaml_reader.hpp"

namespace hil::config::faults_detail {

/// One `faults:` entry as its family sees it.
struct FaultEntry {
  const YamlReader& entry;                ///< the whole mapping (for errors on it)
  const std::optional<YamlReader>& params;  ///< its `params:` mapping, if any
  const Scenario& scenario;
  /// Refuses any params key not in `keys` (no-op without params).
  void allow(const std::set<std::string>& keys) const {
    if (params) params->check_keys(keys);
  }
  [[nodiscard]] bool has(const std::string& key) const { return params && params->has(key); }
  /// A number of params within [lo, hi] (open at the ends the flags say), or `def` when absent.
  /// Throws naming the key, the range and the value.
  [[nodiscard]] double number(const std::string& key, double def, double lo, double hi, bool lo_open,
                              bool hi_open, const std::string& unit) const;
  /// As number(), but the key is required ("<kind> needs params.<key>").
  [[nodiscard]] double required(const std::string& kind, const std::string& key, double lo, double hi,
                                bool lo_open, bool hi_open, const std::string& unit) const;
};

// Each family: its catalogue entries and its resolver. A resolver fills spec.target-dependent
// fields (device, node_id, inject/clear writes, num, ids, describe) and throws ConfigError via
// the YamlReader of the offending key. spec.name, kind, owner, at_s/at_tick and
// until_s/until_tick are set before it is called.
[[nodiscard]] const std::vector<FaultKindInfo>& device_fault_kinds();
void resolve_device_fault(FaultSpec& spec, const FaultEntry& e);
[[nodiscard]] const std::vector<FaultKindInfo>& can_fault_kinds();
void resolve_can_fault(FaultSpec& spec, const FaultEntry& e);
[[nodiscard]] const std::vector<FaultKindInfo>& sensor_fault_kinds();
void resolve_sensor_fault(FaultSpec& spec, const FaultEntry& e);
[[nodiscard]] const std::vector<FaultKindInfo>& process_fault_kinds();
void resolve_process_fault(FaultSpec& spec, const FaultEntry& e);

/// "0x%0*x".
[[nodiscard]] std::string hex(unsigned v, int width);

}  // namespace hil::config::faults_detail
