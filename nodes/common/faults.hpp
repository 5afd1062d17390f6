#pragma once
/// @file faults.hpp
/// Faults a scenario injects (`faults:`), and the catalogue of device faults.
///
///   faults:
///     - {name: rw_x_dies, target: rw_x, kind: device_power_off, at_s: 20, params: {duration_ms: 3000}}
///     - {name: jet_stuck, target: jet_pos_x, kind: valve_stuck_open, at_s: 30, until_s: 40}
///
/// Families (one file each: faults_device.cpp, faults_can.cpp, faults_sensor.cpp,
/// faults_process.cpp, which list their kinds and parameters) and their owners: device and CAN
/// faults the CAN gateway, sensor faults the sensors node, process faults `hil run`.
/// The device family, below:
/// A device fault is injected by the CAN gateway, as the device's NMT master, with SDO writes
/// to the emulated device's fault-injection object (0x2203, and 0x2204 for backlash) at the
/// exact control tick of `at_s` (before that tick's SYNC, so lockstep runs stay
/// deterministic), and cleared at `until_s` by writing the object's healthy values. Each
/// injection, clearing and every detection is a FaultEvent on DDS and a row of summary.json's
/// `faults` table.
///
/// | kind | target | params | writes |
/// |---|---|---|---|
/// | `wheel_seized` | wheel | — | 0x2203.1 = 1 |
/// | `wheel_friction_rise` | wheel | `factor` (0, 60] × nominal | 0x2203.2 = factor × 1000 |
/// | `wheel_torque_loss` | wheel | `available` [0, 1] of the commanded torque (default 0) | 0x2203.3 = available × 1000 |
/// | `wheel_speed_stuck` | wheel | — | 0x2203.4 = 1 |
/// | `device_power_off` | wheel | `duration_ms` [1, 600000] | 0x2203.5 = duration (the device reboots by itself; no `until_s`) |
/// | `valve_stuck_closed` | valve device (any of its thrusters) | `valves` (thruster names; default: the target) | 0x2203.1 = mask |
/// | `valve_stuck_open` | as above | as above | 0x2203.2 = mask |
/// | `valve_degraded` | as above | `valves`, `thrust` [0, 1) of nominal | 0x2203.3 = mask, 0x2203.4 = (1 - thrust) × 1000 |
/// | `valve_leak` | as above | `valves`, `flow` (0, 1] of the nominal flow | 0x2203.5 = mask, 0x2203.6 = flow × 1000 |
/// | `gimbal_jammed` | gimbal joint | — | 0x2203.axis = 1 |
/// | `gimbal_encoder_glitch` | gimbal joint | — | 0x2203.axis = 2 |
/// | `gimbal_backlash_growth` | gimbal joint | `growth_deg` (0, 1] | 0x2204.axis = growth [1e-6 rad] |

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hil::config {

/// The signal `hil run` queues to a node for a dds_cutoff fault (sigqueue, value: the cut's
/// duration in ms). Every node's runtime blocks it before its DDS threads start and takes it on
/// a thread of its own (nodes/common/node_runtime.cpp), which cuts the node's domain off.
[[nodiscard]] int dds_cutoff_signal() noexcept;

/// Who injects a fault: the CAN gateway (device and CAN faults), the sensors node (sensor
/// faults) or the launcher, `hil run` (process faults). Each owner takes the scenario's faults
/// of its kinds and answers the live FaultCommands of its kinds.
enum class FaultOwner : uint8_t { can_gateway, sensors, launcher };

/// One catalogue entry: the kind, who injects it, and one line for --help and errors.
struct FaultKindInfo {
  std::string kind;
  FaultOwner owner = FaultOwner::can_gateway;
  std::string help;
};

/// One SDO expedited download: index, sub-index, value, size in bytes (1, 2 or 4).
struct FaultWrite {
  uint16_t index = 0;
  uint8_t sub = 0;
  uint32_t value = 0;
  uint8_t size = 1;
};

/// A fault of the scenario, resolved against its devices.
struct FaultSpec {
  std::string name;    ///< unique, [a-z0-9_-], at most 31 characters
  std::string kind;    ///< catalogue kind (table above)
  std::string target;  ///< the device as the scenario names it (wheel, thruster or joint name)
  double at_s = 0.0;   ///< [s] sim time of the injection
  std::optional<double> until_s;  ///< [s] sim time it is cleared; none: stays
  uint64_t at_tick = 0;           ///< first control tick at or after at_s
  std::optional<uint64_t> until_tick;
  std::string device;          ///< the gateway device it goes to (GatewayDevice::name())
  uint8_t node_id = 0;         ///< that device's CANopen node id
  std::vector<FaultWrite> inject, clear;  ///< what the gateway writes at at_tick / until_tick
  bool device_answers_inject = true;    ///< false: the device goes silent (power off) on the write
  std::string describe;        ///< one line for people ("0x2203.2 = 5000 on node 0x11")
  FaultOwner owner = FaultOwner::can_gateway;  ///< who injects it (by kind)
  /// Resolved numeric parameters of the non-SDO families (CAN, sensor, process faults), by
  /// parameter name, in the units the family documents; absent keys took their defaults.
  std::map<std::string, double> num;
  std::vector<uint32_t> ids;  ///< CAN faults: the CAN ids concerned (empty: all)
};

/// Every catalogue kind, for error messages and --help.
[[nodiscard]] const std::vector<std::string>& fault_kinds();
/// The whole catalogue, every family.
[[nodiscard]] const std::vector<FaultKindInfo>& fault_catalogue();
/// Who injects `kind`; none for a kind not in the catalogue.
[[nodiscard]] std::optional<FaultOwner> fault_owner(const std::string& kind);

struct Scenario;
class YamlReader;

/// Parses and resolves a `faults:` list against the scenario's devices, duration and rates.
/// Throws ConfigError naming the file, line and key of the first bad entry.
[[nodiscard]] std::vector<FaultSpec> parse_faults(const YamlReader& list, const Scenario& s);

/// A live fault command (`hil fault inject`), checked exactly as a scenario's fault would be,
/// to be injected at sim time `at_s` and cleared `for_s` later (0: stays). `params_yaml` is a
/// YAML flow mapping ("{factor: 5}") or empty. Throws ConfigError with the reason.
[[nodiscard]] FaultSpec parse_fault_command(const Scenario& s, const std::string& name, const std::string& target,
                                            const std::string& kind, const std::string& params_yaml, double at_s,
                                            double for_s);

}  // namespace hil::config
