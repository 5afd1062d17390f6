#pragma once
/// @file messages.hpp
/// Domain types of the spacecraft bus: what every node reads and writes.
///
/// These are plain, fixed-size C++ structs with no DDS dependency. The generated IDL structs
/// (idl/hil_msgs.idl) never leave bus/dds: topics.hpp converts between the two at the edge.
///
/// Conventions (README "Names and units"): sim time as integer nanoseconds since scenario start
/// (`t_ns`), the control tick counter `tick` (tick k covers sim time [k*T, (k+1)*T)), quaternions
/// scalar-first (w, x, y, z), frame-aware names (`q_BN`: attitude of body frame B relative to
/// inertial frame N; `omega_BN_B`: angular rate of B relative to N, in B components).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace hil::msg {

/// Upper bounds carried by one sample (fixed-size arrays on real-time topics).
inline constexpr std::size_t kMaxWheels = 8;
inline constexpr std::size_t kMaxThrusters = 8;
inline constexpr std::size_t kMaxJoints = 8;
/// Bounded length of node names and health messages on the wire, including the terminating NUL.
inline constexpr std::size_t kNameLen = 32;
inline constexpr std::size_t kTextLen = 96;

/// Published by the clock master (dynamics) once per control tick.
struct SimClock {
  int64_t t_ns = 0;   ///< [ns] sim time of the start of this tick
  uint64_t tick = 0;  ///< control tick counter, 0 at scenario start
  bool end = false;   ///< true on the last sample of the run
  bool operator==(const SimClock&) const = default;
};

/// Ground truth of the plant at the start of a control tick.
struct TruthState {
  int64_t t_ns = 0;
  uint64_t tick = 0;
  std::array<double, 4> q_BN{1.0, 0.0, 0.0, 0.0};  ///< attitude quaternion (w, x, y, z)
  std::array<double, 3> omega_BN_B{};              ///< [rad/s] body rate
  std::array<double, 3> H_N{};                     ///< [N m s] total angular momentum, inertial
  uint8_t wheel_count = 0;
  std::array<double, kMaxWheels> wheel_speed_rad_s{};  ///< [rad/s] rotor speed relative to body
  std::array<double, kMaxWheels> wheel_h_Nms{};        ///< [N m s] rotor axial momentum (absolute)
  uint8_t joint_count = 0;
  std::array<double, kMaxJoints> joint_angle_rad{};    ///< [rad] gimbal joint angles
  std::array<double, kMaxJoints> joint_rate_rad_s{};   ///< [rad/s] gimbal joint rates
  bool has_target = false;                          ///< the scenario names an attitude target
  std::array<double, 4> target_q_BN{1.0, 0.0, 0.0, 0.0};  ///< that target (w, x, y, z)
  double attitude_error_rad = 0.0;                  ///< [rad] angle from q_BN to the target (0 without one)
  bool operator==(const TruthState&) const = default;
};

/// Star-tracker output: attitude of the body frame.
struct AttitudeSample {
  int64_t t_ns = 0;
  uint64_t tick = 0;
  std::array<double, 4> q_BN{1.0, 0.0, 0.0, 0.0};  ///< measured attitude (w, x, y, z)
  bool valid = false;
  bool operator==(const AttitudeSample&) const = default;
};

/// Gimbal encoder output: joint angles and rates.
struct EncoderSample {
  int64_t t_ns = 0;
  uint64_t tick = 0;
  uint8_t count = 0;
  std::array<double, kMaxJoints> angle_rad{};   ///< [rad]
  std::array<double, kMaxJoints> rate_rad_s{};  ///< [rad/s]
  bool valid = false;
  bool operator==(const EncoderSample&) const = default;
};

/// Flight software's valve on-times for the coming control period, from its start.
struct ThrusterCommand {
  int64_t t_ns = 0;
  uint64_t tick = 0;
  uint8_t count = 0;
  std::array<double, kMaxThrusters> on_time_s{};  ///< [s] 0 .. control period
  /// FDIR isolation: bit i asks the CAN gateway to shut the latch valve that feeds thruster i
  /// (the whole valve bank behind it). Latched by the gateway: once shut, it stays shut.
  uint8_t isolate_mask = 0;
  bool operator==(const ThrusterCommand&) const = default;
};

/// What a thruster really delivered to the plant over one control period (keyed by thruster).
struct ThrusterEffect {
  uint8_t thruster = 0;  ///< key: thruster index in the spacecraft model
  int64_t t_ns = 0;
  uint64_t tick = 0;       ///< the tick this firing belongs to
  double on_time_s = 0.0;  ///< [s] valve open time from the start of the tick
  double thrust_N = 0.0;   ///< [N] thrust while open
  bool operator==(const ThrusterEffect&) const = default;
};

/// Thruster telemetry as reported by the valve device over CAN (keyed by thruster).
struct ThrusterTelemetry {
  uint8_t thruster = 0;  ///< key
  int64_t t_ns = 0;
  uint64_t tick = 0;
  double on_time_s = 0.0;  ///< [s] delivered on-time in the last period
  uint32_t cycles = 0;     ///< valve open/close cycles so far
  bool operator==(const ThrusterTelemetry&) const = default;
};

/// Flight software's gimbal motor torque commands for one tick.
struct GimbalCommand {
  int64_t t_ns = 0;
  uint64_t tick = 0;
  uint8_t count = 0;
  std::array<double, kMaxJoints> torque_Nm{};  ///< [N m] motor torque on each joint
  bool operator==(const GimbalCommand&) const = default;
};

/// The motor torque a gimbal device really applies to a joint (keyed by joint).
struct GimbalEffect {
  uint8_t joint = 0;  ///< key: joint index in the spacecraft model
  int64_t t_ns = 0;
  uint64_t tick = 0;
  double torque_Nm = 0.0;  ///< [N m]
  bool operator==(const GimbalEffect&) const = default;
};

/// Rate-gyro output (body frame).
struct GyroSample {
  int64_t t_ns = 0;
  uint64_t tick = 0;
  std::array<double, 3> omega_BN_B{};  ///< [rad/s] measured body rate
  bool valid = false;
  bool operator==(const GyroSample&) const = default;
};

/// Flight software's torque command to all wheels for one tick.
struct WheelCommand {
  int64_t t_ns = 0;
  uint64_t tick = 0;
  uint8_t count = 0;
  std::array<double, kMaxWheels> torque_Nm{};  ///< [N m] motor torque on rotor, along its axis
  bool operator==(const WheelCommand&) const = default;
};

/// Wheel telemetry as reported by the device over CAN (keyed by wheel index).
/// Bit of WheelTelemetry / EncoderSample `status` set by the gateway: the device did not answer
/// this tick's SYNC in time and these are its last values, republished so nobody waits for them.
inline constexpr uint32_t kTelemetryStale = 0x8000'0000u;

struct WheelTelemetry {
  uint8_t wheel = 0;  ///< key: wheel index in the spacecraft model
  int64_t t_ns = 0;
  uint64_t tick = 0;
  double speed_rad_s = 0.0;  ///< [rad/s] measured rotor speed
  double torque_Nm = 0.0;    ///< [N m] torque the device reports applying
  uint32_t status = 0;       ///< device status bits
  bool operator==(const WheelTelemetry&) const = default;
};

/// Physical effect of a wheel device on the plant: the motor torque it really applies
/// (keyed by wheel index). Separate from the command/telemetry path on CAN.
struct WheelEffect {
  uint8_t wheel = 0;  ///< key: wheel index in the spacecraft model
  int64_t t_ns = 0;
  uint64_t tick = 0;  ///< the tick this torque applies to
  double torque_Nm = 0.0;  ///< [N m] torque on the rotor, along its axis
  bool operator==(const WheelEffect&) const = default;
};

/// Gimbal axis telemetry as reported by the device over CAN (keyed by joint).
struct GimbalTelemetry {
  uint8_t joint = 0;  ///< key: joint index in the spacecraft model
  int64_t t_ns = 0;
  uint64_t tick = 0;
  double angle_rad = 0.0;   ///< [rad] encoder angle
  double rate_rad_s = 0.0;  ///< [rad/s] measured rate
  double torque_Nm = 0.0;   ///< [N m] torque the drive reports applying
  uint32_t status = 0;      ///< device status word
  bool operator==(const GimbalTelemetry&) const = default;
};

/// CANopen NMT state of a device as its heartbeat last said.
enum class DeviceNmtState : uint8_t { unknown = 0, booting = 1, pre_operational = 2, operational = 3, stopped = 4 };

/// DeviceHealth::heartbeat_age_ms before the first heartbeat.
inline constexpr uint32_t kNoHeartbeatYet = 0xFFFFFFFFu;

/// One CAN device behind the gateway (keyed by device name), transient-local.
struct DeviceHealth {
  std::array<char, kNameLen> device{};  ///< key: device name, NUL-terminated
  int64_t t_ns = 0;                     ///< [ns] sim time of the report
  uint8_t node_id = 0;
  DeviceNmtState nmt_state = DeviceNmtState::unknown;
  bool heartbeat_ok = false;
  bool identity_ok = false;
  bool redundant_bus_ok = false;  ///< heartbeat heard on the redundant bus (can.redundant)
  uint32_t heartbeat_timeouts = 0;
  int64_t last_timeout_latency_ns = 0;  ///< [ns]
  uint16_t last_emcy_code = 0;
  uint8_t error_register = 0;
  uint32_t emcy_count = 0;
  std::array<char, kTextLen> message{};
  uint32_t heartbeat_age_ms = kNoHeartbeatYet;  ///< [ms] wall time since its last heartbeat
  int16_t wheel = -1;                           ///< the model's wheel it drives; -1: not a wheel
  bool operator==(const DeviceHealth&) const = default;
};

/// Traffic of one CAN bus as the gateway sees it (keyed by bus letter), about once a second.
inline constexpr std::size_t kBusLen = 16;
struct BusStats {
  std::array<char, kBusLen> bus{};       ///< key: "A" nominal, "B" redundant
  std::array<char, kNameLen> channel{};  ///< e.g. "socketcan:vcan0"
  int64_t t_ns = 0;                      ///< [ns] sim time of the report
  double load_pct = 0.0;                 ///< [%] wire time over the last report interval
  double peak_pct = 0.0;                 ///< [%] highest 100 ms window so far
  uint64_t frames = 0;
  uint64_t error_frames = 0;
  bool selected = false;  ///< the bus the gateway talks on
  bool operator==(const BusStats&) const = default;
};

/// What a TimingStats figure measures.
enum class TimingKind : uint8_t { loop_wake = 0, loop_exec = 1, dds_hop = 2, can_hop = 3, end_to_end = 4, loop_period = 5 };
inline constexpr std::size_t kPathLen = 48;

/// Live timing of one measured path of one node (keyed by node and path), cumulative since
/// the node started; latest value per key.
struct TimingStats {
  std::array<char, kNameLen> node{};  ///< key: node instance name
  std::array<char, kPathLen> path{};  ///< key: what was measured, e.g. "dds_hop_WheelEffect"
  int64_t t_ns = 0;                   ///< [ns] sim time of the report
  TimingKind kind = TimingKind::loop_wake;
  uint64_t count = 0;
  double p50_us = 0, p99_us = 0, p999_us = 0, max_us = 0;  ///< [us]
  uint64_t deadline_misses = 0;  ///< periodic loops only
  uint64_t overruns = 0;         ///< periodic loops only
  bool operator==(const TimingStats&) const = default;
};

/// What happened to a fault.
/// reaction: what the flight software did about a detection (isolated a unit, changed mode).
enum class FaultEventKind : uint8_t { injected = 0, cleared = 1, detected = 2, rejected = 3, reaction = 4 };

/// A fault injected or cleared, a detection, or a refused fault command (event topic).
struct FaultEvent {
  int64_t t_ns = 0;  ///< [ns] sim time
  uint64_t tick = 0;
  FaultEventKind what = FaultEventKind::injected;
  std::array<char, kNameLen> node{};    ///< who injected / detected it
  std::array<char, kNameLen> fault{};   ///< scenario fault name, "" if none known
  std::array<char, kNameLen> target{};  ///< device, node or sensor
  std::array<char, kNameLen> kind{};    ///< catalogue kind or detector name
  std::array<char, kTextLen> message{};
  bool operator==(const FaultEvent&) const = default;
};

/// A fault to inject now (`hil fault inject`), answered by FaultEvents with the same name.
struct FaultCommand {
  std::array<char, kNameLen> name{};
  std::array<char, kNameLen> target{};
  std::array<char, kNameLen> kind{};
  std::array<char, kTextLen> params{};  ///< YAML flow mapping or ""
  double for_s = 0.0;                   ///< [s] until cleared; 0 = stays
  std::array<char, kNameLen> sender{};
  bool operator==(const FaultCommand&) const = default;
};

/// Node life-cycle state published on the health topic.
enum class NodeState : uint8_t { unconfigured = 0, inactive = 1, active = 2, finalized = 3, error = 4 };

/// Health of one node (keyed by node name), transient-local so late joiners see it.
struct NodeHealth {
  std::array<char, kNameLen> node{};  ///< key: node instance name, NUL-terminated
  int64_t t_ns = 0;                   ///< [ns] sim time of the report
  NodeState state = NodeState::unconfigured;
  uint32_t errors = 0;    ///< run-time errors counted so far
  uint32_t warnings = 0;  ///< warnings counted so far
  std::array<char, kTextLen> message{};  ///< short human-readable status, NUL-terminated
  bool operator==(const NodeHealth&) const = default;
};

/// Copy a string into a bounded, NUL-terminated char array (truncating).
template <std::size_t N>
void set_text(std::array<char, N>& dst, std::string_view src) {
  const std::size_t n = src.size() < N - 1 ? src.size() : N - 1;
  for (std::size_t i = 0; i < n; ++i) dst[i] = src[i];
  for (std::size_t i = n; i < N; ++i) dst[i] = '\0';
}

/// A FaultEvent with every field set (the texts cut to their fields' lengths).
inline FaultEvent make_fault_event(FaultEventKind what, int64_t t_ns, uint64_t tick, std::string_view node,
                                   std::string_view fault, std::string_view target, std::string_view kind,
                                   std::string_view message) {
  FaultEvent e{};
  e.t_ns = t_ns;
  e.tick = tick;
  e.what = what;
  set_text(e.node, node);
  set_text(e.fault, fault);
  set_text(e.target, target);
  set_text(e.kind, kind);
  set_text(e.message, message);
  return e;
}

/// View a bounded char array as a string (up to the first NUL).
template <std::size_t N>
std::string_view get_text(const std::array<char, N>& src) {
  std::size_t n = 0;
  while (n < N && src[n] != '\0') ++n;
  return {src.data(), n};
}

}  // namespace hil::msg
