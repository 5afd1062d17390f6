#pragma once
/// @file device_profile.hpp
/// A CAN device profile (config/devices/<device>.yaml): how the gateway finds, checks,
/// configures and talks to one kind of CANopen device, and (under `model:`) the physical
/// parameters of the emulated device of that kind. Swapping an emulated device for a real one
/// is writing a profile for the real one (its EDS, identity, objects and units) and naming it
/// in the scenario: no code changes.
///
///   eds: reaction_wheel.eds           # CiA 306 file, relative to the profile
///   identity: {vendor_id: 0x0, product_code: 0x1, revision: 0x00010000}  # 0x1018, checked at boot
///   heartbeat_consumer_ms: 500        # gateway's consumer time for this device (> its 0x1017)
///   boot_timeout_ms: 5000             # boot-up / SDO / start answers within this, or the run fails
///   configure:                        # SDO downloads at boot, in order (value in object units)
///     - {index: 0x2000, sub: 0, value: 0}
///   commands:                         # DDS command field -> object carried by an RPDO
///     torque_Nm: {index: 0x2001, sub: 0, scale: 1.0e-6}     # object value = field / scale
///   telemetry:                        # object carried by a TPDO -> DDS telemetry field
///     speed_rad_s: {index: 0x2100, sub: 0, scale: 1.0e-3}   # field = object value * scale
///   model: {...}                      # emulated device physics (read by the device process)
///
/// Multi-channel devices (a valve bank, a two-axis gimbal) use `sub_first: N` instead of `sub`:
/// channel c is sub-index N + c. Fields known per device kind: reaction wheel commands
/// torque_Nm, telemetry speed_rad_s, torque_Nm, status; thruster valve commands on_time_s,
/// telemetry on_time_s, cycles; gimbal motor commands torque_Nm, telemetry angle_rad,
/// rate_rad_s, torque_Nm, status.
///
/// Checked at load time, each a ConfigError naming file, line and key: unknown keys and fields,
/// an EDS that does not parse (its own FILE:LINE message), a command object no valid RPDO of
/// the EDS carries (or a telemetry object no valid TPDO carries), a configure entry naming an
/// object the EDS lacks or one that is read-only.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bus/canopen/eds.hpp"
#include "bus/canopen/pdo_layout.hpp"
#include "nodes/common/yaml_reader.hpp"

namespace hil::config {

/// The testbed devices' bus-redundancy record (ECSS-E-ST-50-15C style toggling; documented in
/// nodes/common/canopen_device.hpp): sub1 master node id, sub2 Ntoggle, sub3 Ctoggle, sub4 active bus.
inline constexpr uint16_t kBusRedundancyObject = 0x2F10;

enum class DeviceKind { reaction_wheel, thruster_valve, gimbal_motor };
[[nodiscard]] const char* device_kind_name(DeviceKind k) noexcept;

/// One DDS field bound to a dictionary object.
struct FieldBinding {
  std::string field;
  uint16_t index = 0;
  uint8_t sub = 0;         ///< sub-index of channel 0
  bool per_channel = false;  ///< channel c at sub + c (sub_first)
  double scale = 1.0;      ///< field = object value * scale
};

struct SdoWrite {
  uint16_t index = 0;
  uint8_t sub = 0;
  double value = 0.0;  ///< in the object's units
  canopen::DataType type = canopen::DataType::unsigned8;
};

struct DeviceProfile {
  std::filesystem::path file;
  std::filesystem::path eds_file;
  canopen::Eds eds;
  uint32_t vendor_id = 0;
  uint32_t product_code = 0;
  std::optional<uint32_t> revision;
  uint16_t heartbeat_consumer_ms = 500;
  int64_t boot_timeout_ms = 5000;
  std::vector<SdoWrite> configure;
  std::vector<FieldBinding> commands;
  std::vector<FieldBinding> telemetry;
  /// `model:` (the emulated device's physics), for the device's own loader; none for a profile
  /// of a real device.
  std::optional<YamlReader> model;

  [[nodiscard]] const FieldBinding* command(const std::string& field) const noexcept;
  /// `model:`; throws ConfigError naming the file when the profile has none.
  [[nodiscard]] const YamlReader& model_node() const;
  [[nodiscard]] const FieldBinding* telemetry_field(const std::string& field) const noexcept;
};

/// The directory of the standard profiles: $HIL_CONFIG_DIR/devices when set, else the
/// source tree's config/devices.
[[nodiscard]] std::filesystem::path default_devices_dir();
/// The standard profile of a device kind (default_devices_dir()/<kind>.yaml).
[[nodiscard]] std::filesystem::path default_profile_path(DeviceKind kind);

/// Loads and checks a profile for a device of `kind` with `channels` channels (node id only
/// matters for $NODEID in the EDS: layouts are checked with it).
[[nodiscard]] DeviceProfile load_device_profile(const std::filesystem::path& file, DeviceKind kind,
                                                uint8_t node_id, std::size_t channels);

}  // namespace hil::config
