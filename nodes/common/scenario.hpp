#pragma once
/// @file scenario.hpp
/// A scenario (config/scenarios/*.yaml): which spacecraft, which nodes with which parameters,
/// the initial state, the duration, the time mode and the pass criteria. Every node process
/// and the launcher load the same file, so all of them agree on it; the launcher validates it
/// completely before any node starts.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "nodes/common/device_profile.hpp"
#include "nodes/common/faults.hpp"
#include "nodes/common/spacecraft.hpp"

namespace hil::config {

/// How sim time relates to wall time.
enum class TimeMode {
  lockstep,  ///< the clock master waits for every node's work on tick k before tick k+1
  realtime,  ///< the clock master paces ticks on absolute wall-clock deadlines (× time_scale)
};

/// The CAN buses (`can:`): one bus, or two redundant ones (ECSS-E-ST-50-15C style: every
/// device on bus A and bus B; the nominal one carries the traffic, the other the heartbeats, so
/// each side knows the redundant bus is alive). `hil run --can` is bus A, `--can-b` bus B.
struct CanConfig {
  bool redundant = false;
  char nominal = 'A';  ///< 'A' or 'B'
};

struct TimeConfig {
  TimeMode mode = TimeMode::lockstep;
  double time_scale = 1.0;         ///< sim seconds per wall second (realtime mode), > 0
  double physics_rate_hz = 1000;   ///< integrator rate; must be a multiple of control_rate_hz
  double control_rate_hz = 10;     ///< control tick rate
  int64_t physics_step_ns = 1'000'000;   ///< [ns] derived
  int64_t control_period_ns = 100'000'000;  ///< [ns] derived
  int steps_per_tick = 100;        ///< derived
  /// Real-time mode, for the clock master's loop: SCHED_FIFO priority (0 = none), CPU to pin
  /// to (-1 = none), mlockall. Each falls back with a warning when the system refuses it.
  /// rt_priority > 0 also runs Cyclone DDS's own threads (receive, delivery queues, timed
  /// events) SCHED_FIFO at rt_priority - 5 (at least 1) in every node (config/dds/loopback.xml).
  int rt_priority = 0;
  int rt_cpu = -1;
  bool rt_lock_memory = true;
};

struct InitialState {
  Eigen::Quaterniond q_BN = Eigen::Quaterniond::Identity();  ///< v_N = R(q_BN) v_B
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();      ///< [rad/s]
  std::vector<double> wheel_h_Nms;  ///< [N m s] absolute axial rotor momentum, one per wheel
  std::vector<double> joint_angle_rad;  ///< [rad] one per joint (initial_state.joint_angle_deg: {NAME: deg})
};

/// Node types the launcher knows how to start.
enum class NodeType { dynamics, sensors, adcs, can_gateway, rw_driver, thruster_driver, gimbal_driver };
[[nodiscard]] const char* to_string(NodeType t);
/// Executable name of a node type, found beside the launcher ("hil-dynamics", ...).
[[nodiscard]] const char* executable_name(NodeType t);

struct SensorsParams {
  double gyro_noise_rad_s = 0.0;  ///< [rad/s] 1-sigma white noise per axis
  uint64_t seed = 1;              ///< noise generator seed
};

/// One degree of freedom's slew of the seed 000 command (Fig. 2): accelerate, cruise,
/// decelerate. dof: phi | theta | psi | alpha_x | beta_x | alpha_z | beta_z.
struct SlewConfig {
  std::string dof;
  int dof_index = 0;               ///< 0..6 in the order above
  double start_time_s = 0.0;       ///< [s]
  double start_angle_rad = 0.0;    ///< [rad] held before the start
  double total_angle_rad = 0.0;    ///< [rad] signed travel
  double max_rate_rad_s = 0.0;     ///< [rad/s] cruise rate, > 0
  double accel_rad_s2 = 0.0;       ///< [rad/s^2] > 0
  double corner_time_s = 0.0;      ///< [s] jerk ramp at the corners, >= 0
  std::string shape = "trapezoid"; ///< trapezoid | without_cruise (Fig. 2 minus the cruise) | triangular
};

struct AdcsParams {
  /// two_wheel_damping (eq. 16 alone) | zhang_hao (seed 001 mode logic) | gou_li (seed 000) |
  /// fdir (eq. 16 on every available wheel; reconfigures to seed 001's underactuated mode on
  /// `underactuated_wheels` when only those two are left, safe mode when less)
  std::string law = "two_wheel_damping";
  /// fdir: the coplanar pair the underactuated mode runs on, as wheel indices (names in the file)
  std::array<int, 2> underactuated_wheels{-1, -1};
  double fdir_residual_threshold_Nm = 0.01;  ///< fdir: wheel residual symptom level (wheel_fdir.hpp)
  int fdir_residual_persistence = 3;         ///< fdir: consecutive symptoms before isolating
  std::vector<double> damping_gain;  ///< [N m s/rad] d_i of eq. (16), one per wheel, > 0
  /// zhang_hao: underactuated (damp -> align -> fire [-> maneuver if a target]) | six_jet
  /// (direct 6-jet damping) | maneuver (two-rotation maneuver to the target)
  std::string sequence = "underactuated";
  double jet_gain_per_s = 0.01;      ///< [1/s] xi of eq. (26)
  double stop_momentum_Nms = 6e-4;   ///< [N m s] jet damping done below this
  /// gou_li: feedforward off | diagonal | full, and which inertia model builds it
  std::string feedforward = "full";
  std::string feedforward_model = "simplified";
  double body_bandwidth_rad_s = 0.3;
  double antenna_bandwidth_rad_s = 3.0;
  /// gou_li: the command, per DOF (unlisted DOFs hold 0). Empty: the paper's section 3 command.
  std::vector<SlewConfig> command;
};


/// One CAN device the gateway commands: a reaction wheel (`wheel: NAME`), a thruster-valve
/// device driving several thrusters (`thrusters: [NAME, ...]`, valve i = i-th name), or a
/// gimbal motor of one or two axes (`joints: [NAME, ...]`, axis i = i-th name).
struct GatewayDevice {
  DeviceKind kind = DeviceKind::reaction_wheel;
  std::string wheel;   ///< wheel name in the spacecraft model (reaction_wheel)
  int wheel_index = -1;
  std::vector<std::string> thrusters;  ///< thruster names (thruster_valve), at most 8
  std::vector<int> thruster_indices;
  std::vector<std::string> joints;  ///< joint names (gimbal_motor), 1 or 2
  std::vector<int> joint_indices;
  uint8_t node_id = 0;  ///< CAN node id, 1..127
  std::filesystem::path profile_file;  ///< `profile:` (relative to the scenario) or the standard one
  DeviceProfile profile;
  /// `plant_effect: telemetry`: no emulated device publishes this device's physical effect (a
  /// real or foreign device is on the bus); the gateway turns its telemetry into the effect.
  bool effect_from_telemetry = false;
  [[nodiscard]] std::string name() const;  ///< wheel name, or first thruster / joint name
  [[nodiscard]] std::size_t channels() const noexcept;
};
struct GatewayParams {
  std::vector<GatewayDevice> devices;
};

struct RwDriverParams {
  std::string wheel;
  int wheel_index = -1;
  uint8_t node_id = 0;
  std::filesystem::path profile_file;  ///< device profile; its `model:` holds the physics
};

struct ThrusterDriverParams {
  std::vector<std::string> thrusters;  ///< valve i drives the i-th thruster, at most 8
  std::vector<int> thruster_indices;
  uint8_t node_id = 0;
  std::filesystem::path profile_file;
};

struct GimbalDriverParams {
  std::vector<std::string> joints;  ///< axis i drives the i-th joint, 1 or 2
  std::vector<int> joint_indices;
  uint8_t node_id = 0;
  std::filesystem::path profile_file;
};

/// What the launcher does when a node's process dies during the run (a node entry's
/// `restart: {policy: never | on_failure, max_restarts: 3, delay_s: 0.5}`). on_failure: a node
/// killed by a signal or exiting non-zero is started again with the same arguments, `delay_s`
/// of wall time after it died, at most `max_restarts` times; never (the default): its death
/// fails the run. The dynamics node (the clock master) only takes never.
struct RestartPolicy {
  enum class When { never, on_failure };
  When policy = When::never;
  int max_restarts = 3;  ///< 1..100
  double delay_s = 0.5;  ///< [s] wall time, [0, 60]
};

struct NodeEntry {
  std::string name;  ///< unique instance name: [a-z0-9_-], at most 31 characters
  NodeType type = NodeType::dynamics;
  RestartPolicy restart;
  SensorsParams sensors;
  AdcsParams adcs;
  GatewayParams gateway;
  RwDriverParams rw_driver;
  ThrusterDriverParams thruster_driver;
  GimbalDriverParams gimbal_driver;
};

enum class CompareOp { le, lt, ge, gt };
struct Criterion {
  std::string name;
  std::string metric;
  CompareOp op = CompareOp::le;
  double limit = 0.0;
  [[nodiscard]] bool passes(double value) const;
  [[nodiscard]] const char* op_text() const;
};

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;
  SpacecraftModel spacecraft;
  double duration_s = 0.0;
  int64_t duration_ns = 0;
  uint64_t ticks = 0;  ///< control ticks in the run
  TimeConfig time;
  CanConfig can;
  InitialState initial;
  std::vector<NodeEntry> nodes;
  std::vector<Criterion> criteria;
  std::vector<FaultSpec> faults;  ///< `faults:` (faults.hpp), in file order
  /// Attitude the flight software is asked to reach (adcs.target_q_BN), also what the run's
  /// attitude error is measured against.
  std::optional<Eigen::Quaterniond> target_q_BN;

  /// The node entry with this name, or nullptr.
  [[nodiscard]] const NodeEntry* node(const std::string& node_name) const;
  /// All entries of one type.
  [[nodiscard]] std::vector<const NodeEntry*> nodes_of(NodeType t) const;
};

/// Loads and validates a scenario and the spacecraft it names (path relative to the scenario
/// file). Throws ConfigError ("FILE:LINE: key 'K': reason") for a missing key, a wrong type, an
/// unknown key or node type, a non-positive duration or rate, inconsistent rates, a wheel or
/// node id that does not exist or repeats, an unknown criterion operator.
Scenario load_scenario(const std::filesystem::path& file);

}  // namespace hil::config
