#pragma once
/// @file monitor_json.hpp
/// Every spacecraft-bus message as JSON (nlohmann), for `hil monitor echo`: the fields of
/// bus/dds/messages.hpp by name, enums by name, bounded texts as strings. Arrays are printed
/// whole (kMaxWheels etc.); the message's `count` says how many entries are in use.

#include <nlohmann/json.hpp>

#include <array>
#include <string>

#include "bus/dds/messages.hpp"

namespace nlohmann {
/// Bounded NUL-terminated texts (device and node names, messages) as JSON strings.
template <std::size_t N>
struct adl_serializer<std::array<char, N>> {
  static void to_json(json& j, const std::array<char, N>& a) { j = std::string(hil::msg::get_text(a)); }
  static void from_json(const json& j, std::array<char, N>& a) { hil::msg::set_text(a, j.get<std::string>()); }
};
}  // namespace nlohmann

namespace hil::msg {

NLOHMANN_JSON_SERIALIZE_ENUM(DeviceNmtState, {{DeviceNmtState::unknown, "unknown"},
                                              {DeviceNmtState::booting, "booting"},
                                              {DeviceNmtState::pre_operational, "pre_operational"},
                                              {DeviceNmtState::operational, "operational"},
                                              {DeviceNmtState::stopped, "stopped"}})
NLOHMANN_JSON_SERIALIZE_ENUM(TimingKind, {{TimingKind::loop_wake, "loop_wake"},
                                          {TimingKind::loop_exec, "loop_exec"},
                                          {TimingKind::dds_hop, "dds_hop"},
                                          {TimingKind::can_hop, "can_hop"},
                                          {TimingKind::end_to_end, "end_to_end"},
                                          {TimingKind::loop_period, "loop_period"}})
NLOHMANN_JSON_SERIALIZE_ENUM(FaultEventKind, {{FaultEventKind::injected, "injected"},
                                              {FaultEventKind::cleared, "cleared"},
                                              {FaultEventKind::detected, "detected"},
                                              {FaultEventKind::rejected, "rejected"},
                                              {FaultEventKind::reaction, "reaction"}})
NLOHMANN_JSON_SERIALIZE_ENUM(NodeState, {{NodeState::unconfigured, "unconfigured"},
                                         {NodeState::inactive, "inactive"},
                                         {NodeState::active, "active"},
                                         {NodeState::finalized, "finalized"},
                                         {NodeState::error, "error"}})

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(SimClock, t_ns, tick, end)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(TruthState, t_ns, tick, q_BN, omega_BN_B, H_N, wheel_count, wheel_speed_rad_s,
                                   wheel_h_Nms, joint_count, joint_angle_rad, joint_rate_rad_s,
                                   has_target, target_q_BN, attitude_error_rad)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(AttitudeSample, t_ns, tick, q_BN, valid)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(EncoderSample, t_ns, tick, count, angle_rad, rate_rad_s, valid)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ThrusterCommand, t_ns, tick, count, on_time_s, isolate_mask)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ThrusterEffect, thruster, t_ns, tick, on_time_s, thrust_N)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ThrusterTelemetry, thruster, t_ns, tick, on_time_s, cycles)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(GimbalCommand, t_ns, tick, count, torque_Nm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(GimbalEffect, joint, t_ns, tick, torque_Nm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(GyroSample, t_ns, tick, omega_BN_B, valid)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(WheelCommand, t_ns, tick, count, torque_Nm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(WheelTelemetry, wheel, t_ns, tick, speed_rad_s, torque_Nm, status)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(WheelEffect, wheel, t_ns, tick, torque_Nm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(GimbalTelemetry, joint, t_ns, tick, angle_rad, rate_rad_s, torque_Nm, status)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(DeviceHealth, device, t_ns, node_id, nmt_state, heartbeat_ok, identity_ok,
                                   redundant_bus_ok, heartbeat_timeouts, last_timeout_latency_ns, last_emcy_code,
                                   error_register, emcy_count, message, heartbeat_age_ms, wheel)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(BusStats, bus, channel, t_ns, load_pct, peak_pct, frames, error_frames, selected)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(TimingStats, node, path, t_ns, kind, count, p50_us, p99_us, p999_us, max_us,
                                   deadline_misses, overruns)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(FaultEvent, t_ns, tick, what, node, fault, target, kind, message)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(FaultCommand, name, target, kind, params, for_s, sender)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(NodeHealth, node, t_ns, state, errors, warnings, message)

}  // namespace hil::msg
