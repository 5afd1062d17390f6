// The one translation unit that sees the generated wire types (idl/hil_msgs.idl): conversion
// between them and the domain types, and the WireCodec instantiations Writer/Reader use.
#include "bus/dds/topics.hpp"

#include <algorithm>
#include <cstddef>

#include "hil_msgs.h"

namespace hil::dds {

namespace {

static_assert(sizeof(hil_msgs_NodeHealth::node) == msg::kNameLen);
static_assert(sizeof(hil_msgs_NodeHealth::message) == msg::kTextLen);
static_assert(sizeof(hil_msgs_BusStats::bus) == msg::kBusLen);
static_assert(sizeof(hil_msgs_WheelCommand::torque_Nm) / sizeof(double) == msg::kMaxWheels);
static_assert(sizeof(hil_msgs_TruthState::wheel_speed_rad_s) / sizeof(double) == msg::kMaxWheels);
static_assert(sizeof(hil_msgs_TruthState::joint_angle_rad) / sizeof(double) == msg::kMaxJoints);
static_assert(sizeof(hil_msgs_ThrusterCommand::on_time_s) / sizeof(double) == msg::kMaxThrusters);
static_assert(sizeof(hil_msgs_GimbalCommand::torque_Nm) / sizeof(double) == msg::kMaxJoints);
static_assert(static_cast<int>(hil_msgs_NODE_ERROR) == static_cast<int>(msg::NodeState::error));
static_assert(static_cast<int>(hil_msgs_NODE_FINALIZED) ==
              static_cast<int>(msg::NodeState::finalized));

// Bounded text: copy up to the first NUL, at most dst_n - 1 characters, NUL-fill the rest.
void copy_text(const char* src, std::size_t src_n, char* dst, std::size_t dst_n) {
  std::size_t n = 0;
  while (n < src_n && n + 1 < dst_n && src[n] != '\0') {
    dst[n] = src[n];
    ++n;
  }
  std::fill(dst + n, dst + dst_n, '\0');
}

template <std::size_t N>
void to_c_array(const std::array<double, N>& src, double (&dst)[N]) {
  std::copy(src.begin(), src.end(), dst);
}

template <std::size_t N>
void from_c_array(const double (&src)[N], std::array<double, N>& dst) {
  std::copy(src, src + N, dst.begin());
}

hil_msgs_NodeState to_wire_state(msg::NodeState s) {
  const auto v = static_cast<uint8_t>(s);
  return v <= static_cast<uint8_t>(msg::NodeState::error) ? static_cast<hil_msgs_NodeState>(v)
                                                          : hil_msgs_NODE_ERROR;
}

msg::NodeState from_wire_state(hil_msgs_NodeState s) {
  const auto v = static_cast<int>(s);
  return v >= 0 && v <= static_cast<int>(msg::NodeState::error) ? static_cast<msg::NodeState>(v)
                                                                : msg::NodeState::error;
}

// ---- to_wire / from_wire, one pair per topic ------------------------------------------------

void to_wire(const msg::SimClock& m, hil_msgs_SimClock& w) {
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.end = m.end;
}
void from_wire(const hil_msgs_SimClock& w, msg::SimClock& m) {
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.end = w.end;
}

void to_wire(const msg::TruthState& m, hil_msgs_TruthState& w) {
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  to_c_array(m.q_BN, w.q_BN);
  to_c_array(m.omega_BN_B, w.omega_BN_B);
  to_c_array(m.H_N, w.H_N);
  w.wheel_count = m.wheel_count;
  to_c_array(m.wheel_speed_rad_s, w.wheel_speed_rad_s);
  to_c_array(m.wheel_h_Nms, w.wheel_h_Nms);
  w.joint_count = m.joint_count;
  to_c_array(m.joint_angle_rad, w.joint_angle_rad);
  to_c_array(m.joint_rate_rad_s, w.joint_rate_rad_s);
  w.has_target = m.has_target;
  to_c_array(m.target_q_BN, w.target_q_BN);
  w.attitude_error_rad = m.attitude_error_rad;
}
void from_wire(const hil_msgs_TruthState& w, msg::TruthState& m) {
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  from_c_array(w.q_BN, m.q_BN);
  from_c_array(w.omega_BN_B, m.omega_BN_B);
  from_c_array(w.H_N, m.H_N);
  m.wheel_count = w.wheel_count;
  from_c_array(w.wheel_speed_rad_s, m.wheel_speed_rad_s);
  from_c_array(w.wheel_h_Nms, m.wheel_h_Nms);
  m.joint_count = w.joint_count;
  from_c_array(w.joint_angle_rad, m.joint_angle_rad);
  from_c_array(w.joint_rate_rad_s, m.joint_rate_rad_s);
  m.has_target = w.has_target;
  from_c_array(w.target_q_BN, m.target_q_BN);
  m.attitude_error_rad = w.attitude_error_rad;
}

void to_wire(const msg::GyroSample& m, hil_msgs_GyroSample& w) {
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  to_c_array(m.omega_BN_B, w.omega_BN_B);
  w.valid = m.valid;
}
void from_wire(const hil_msgs_GyroSample& w, msg::GyroSample& m) {
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  from_c_array(w.omega_BN_B, m.omega_BN_B);
  m.valid = w.valid;
}

void to_wire(const msg::WheelCommand& m, hil_msgs_WheelCommand& w) {
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.count = m.count;
  to_c_array(m.torque_Nm, w.torque_Nm);
}
void from_wire(const hil_msgs_WheelCommand& w, msg::WheelCommand& m) {
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.count = w.count;
  from_c_array(w.torque_Nm, m.torque_Nm);
}

void to_wire(const msg::WheelTelemetry& m, hil_msgs_WheelTelemetry& w) {
  w.wheel = m.wheel;
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.speed_rad_s = m.speed_rad_s;
  w.torque_Nm = m.torque_Nm;
  w.status = m.status;
}
void from_wire(const hil_msgs_WheelTelemetry& w, msg::WheelTelemetry& m) {
  m.wheel = w.wheel;
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.speed_rad_s = w.speed_rad_s;
  m.torque_Nm = w.torque_Nm;
  m.status = w.status;
}

void to_wire(const msg::WheelEffect& m, hil_msgs_WheelEffect& w) {
  w.wheel = m.wheel;
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.torque_Nm = m.torque_Nm;
}
void from_wire(const hil_msgs_WheelEffect& w, msg::WheelEffect& m) {
  m.wheel = w.wheel;
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.torque_Nm = w.torque_Nm;
}

void to_wire(const msg::AttitudeSample& m, hil_msgs_AttitudeSample& w) {
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  to_c_array(m.q_BN, w.q_BN);
  w.valid = m.valid;
}
void from_wire(const hil_msgs_AttitudeSample& w, msg::AttitudeSample& m) {
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  from_c_array(w.q_BN, m.q_BN);
  m.valid = w.valid;
}

void to_wire(const msg::EncoderSample& m, hil_msgs_EncoderSample& w) {
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.count = m.count;
  to_c_array(m.angle_rad, w.angle_rad);
  to_c_array(m.rate_rad_s, w.rate_rad_s);
  w.valid = m.valid;
}
void from_wire(const hil_msgs_EncoderSample& w, msg::EncoderSample& m) {
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.count = w.count;
  from_c_array(w.angle_rad, m.angle_rad);
  from_c_array(w.rate_rad_s, m.rate_rad_s);
  m.valid = w.valid;
}

void to_wire(const msg::ThrusterCommand& m, hil_msgs_ThrusterCommand& w) {
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.count = m.count;
  to_c_array(m.on_time_s, w.on_time_s);
  w.isolate_mask = m.isolate_mask;
}
void from_wire(const hil_msgs_ThrusterCommand& w, msg::ThrusterCommand& m) {
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.count = w.count;
  from_c_array(w.on_time_s, m.on_time_s);
  m.isolate_mask = w.isolate_mask;
}

void to_wire(const msg::ThrusterEffect& m, hil_msgs_ThrusterEffect& w) {
  w.thruster = m.thruster;
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.on_time_s = m.on_time_s;
  w.thrust_N = m.thrust_N;
}
void from_wire(const hil_msgs_ThrusterEffect& w, msg::ThrusterEffect& m) {
  m.thruster = w.thruster;
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.on_time_s = w.on_time_s;
  m.thrust_N = w.thrust_N;
}

void to_wire(const msg::ThrusterTelemetry& m, hil_msgs_ThrusterTelemetry& w) {
  w.thruster = m.thruster;
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.on_time_s = m.on_time_s;
  w.cycles = m.cycles;
}
void from_wire(const hil_msgs_ThrusterTelemetry& w, msg::ThrusterTelemetry& m) {
  m.thruster = w.thruster;
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.on_time_s = w.on_time_s;
  m.cycles = w.cycles;
}

void to_wire(const msg::GimbalCommand& m, hil_msgs_GimbalCommand& w) {
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.count = m.count;
  to_c_array(m.torque_Nm, w.torque_Nm);
}
void from_wire(const hil_msgs_GimbalCommand& w, msg::GimbalCommand& m) {
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.count = w.count;
  from_c_array(w.torque_Nm, m.torque_Nm);
}

void to_wire(const msg::GimbalEffect& m, hil_msgs_GimbalEffect& w) {
  w.joint = m.joint;
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.torque_Nm = m.torque_Nm;
}
void from_wire(const hil_msgs_GimbalEffect& w, msg::GimbalEffect& m) {
  m.joint = w.joint;
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.torque_Nm = w.torque_Nm;
}

void to_wire(const msg::GimbalTelemetry& m, hil_msgs_GimbalTelemetry& w) {
  w.joint = m.joint;
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  w.angle_rad = m.angle_rad;
  w.rate_rad_s = m.rate_rad_s;
  w.torque_Nm = m.torque_Nm;
  w.status = m.status;
}
void from_wire(const hil_msgs_GimbalTelemetry& w, msg::GimbalTelemetry& m) {
  m.joint = w.joint;
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  m.angle_rad = w.angle_rad;
  m.rate_rad_s = w.rate_rad_s;
  m.torque_Nm = w.torque_Nm;
  m.status = w.status;
}

void to_wire(const msg::DeviceHealth& m, hil_msgs_DeviceHealth& w) {
  copy_text(m.device.data(), m.device.size(), w.device, sizeof w.device);
  w.t_ns = m.t_ns;
  w.node_id = m.node_id;
  const auto s = static_cast<uint8_t>(m.nmt_state);
  w.nmt_state = s <= 4 ? static_cast<hil_msgs_DeviceNmtState>(s) : hil_msgs_DEVICE_UNKNOWN;
  w.heartbeat_ok = m.heartbeat_ok;
  w.identity_ok = m.identity_ok;
  w.redundant_bus_ok = m.redundant_bus_ok;
  w.heartbeat_timeouts = m.heartbeat_timeouts;
  w.last_timeout_latency_ns = m.last_timeout_latency_ns;
  w.last_emcy_code = m.last_emcy_code;
  w.error_register = m.error_register;
  w.emcy_count = m.emcy_count;
  copy_text(m.message.data(), m.message.size(), w.message, sizeof w.message);
  w.heartbeat_age_ms = m.heartbeat_age_ms;
  w.wheel = m.wheel;
}
void from_wire(const hil_msgs_DeviceHealth& w, msg::DeviceHealth& m) {
  copy_text(w.device, sizeof w.device, m.device.data(), m.device.size());
  m.t_ns = w.t_ns;
  m.node_id = w.node_id;
  const auto s = static_cast<unsigned>(w.nmt_state);
  m.nmt_state = s <= 4 ? static_cast<msg::DeviceNmtState>(s) : msg::DeviceNmtState::unknown;
  m.heartbeat_ok = w.heartbeat_ok;
  m.identity_ok = w.identity_ok;
  m.redundant_bus_ok = w.redundant_bus_ok;
  m.heartbeat_timeouts = w.heartbeat_timeouts;
  m.last_timeout_latency_ns = w.last_timeout_latency_ns;
  m.last_emcy_code = w.last_emcy_code;
  m.error_register = w.error_register;
  m.emcy_count = w.emcy_count;
  copy_text(w.message, sizeof w.message, m.message.data(), m.message.size());
  m.heartbeat_age_ms = w.heartbeat_age_ms;
  m.wheel = w.wheel;
}

void to_wire(const msg::BusStats& m, hil_msgs_BusStats& w) {
  copy_text(m.bus.data(), m.bus.size(), w.bus, sizeof w.bus);
  copy_text(m.channel.data(), m.channel.size(), w.channel, sizeof w.channel);
  w.t_ns = m.t_ns;
  w.load_pct = m.load_pct;
  w.peak_pct = m.peak_pct;
  w.frames = m.frames;
  w.error_frames = m.error_frames;
  w.selected = m.selected;
}
void from_wire(const hil_msgs_BusStats& w, msg::BusStats& m) {
  copy_text(w.bus, sizeof w.bus, m.bus.data(), m.bus.size());
  copy_text(w.channel, sizeof w.channel, m.channel.data(), m.channel.size());
  m.t_ns = w.t_ns;
  m.load_pct = w.load_pct;
  m.peak_pct = w.peak_pct;
  m.frames = w.frames;
  m.error_frames = w.error_frames;
  m.selected = w.selected;
}

void to_wire(const msg::TimingStats& m, hil_msgs_TimingStats& w) {
  copy_text(m.node.data(), m.node.size(), w.node, sizeof w.node);
  copy_text(m.path.data(), m.path.size(), w.path, sizeof w.path);
  w.t_ns = m.t_ns;
  const auto k = static_cast<uint8_t>(m.kind);
  w.kind = k <= 5 ? static_cast<hil_msgs_TimingKind>(k) : hil_msgs_TIMING_LOOP_WAKE;
  w.count = m.count;
  w.p50_us = m.p50_us;
  w.p99_us = m.p99_us;
  w.p999_us = m.p999_us;
  w.max_us = m.max_us;
  w.deadline_misses = m.deadline_misses;
  w.overruns = m.overruns;
}
void from_wire(const hil_msgs_TimingStats& w, msg::TimingStats& m) {
  copy_text(w.node, sizeof w.node, m.node.data(), m.node.size());
  copy_text(w.path, sizeof w.path, m.path.data(), m.path.size());
  m.t_ns = w.t_ns;
  const auto k = static_cast<unsigned>(w.kind);
  m.kind = k <= 5 ? static_cast<msg::TimingKind>(k) : msg::TimingKind::loop_wake;
  m.count = w.count;
  m.p50_us = w.p50_us;
  m.p99_us = w.p99_us;
  m.p999_us = w.p999_us;
  m.max_us = w.max_us;
  m.deadline_misses = w.deadline_misses;
  m.overruns = w.overruns;
}

void to_wire(const msg::FaultEvent& m, hil_msgs_FaultEvent& w) {
  w.t_ns = m.t_ns;
  w.tick = m.tick;
  const auto k = static_cast<uint8_t>(m.what);
  w.what = k <= 4 ? static_cast<hil_msgs_FaultEventKind>(k) : hil_msgs_FAULT_REJECTED;
  copy_text(m.node.data(), m.node.size(), w.node, sizeof w.node);
  copy_text(m.fault.data(), m.fault.size(), w.fault, sizeof w.fault);
  copy_text(m.target.data(), m.target.size(), w.target, sizeof w.target);
  copy_text(m.kind.data(), m.kind.size(), w.kind, sizeof w.kind);
  copy_text(m.message.data(), m.message.size(), w.message, sizeof w.message);
}
void from_wire(const hil_msgs_FaultEvent& w, msg::FaultEvent& m) {
  m.t_ns = w.t_ns;
  m.tick = w.tick;
  const auto k = static_cast<unsigned>(w.what);
  m.what = k <= 4 ? static_cast<msg::FaultEventKind>(k) : msg::FaultEventKind::rejected;
  copy_text(w.node, sizeof w.node, m.node.data(), m.node.size());
  copy_text(w.fault, sizeof w.fault, m.fault.data(), m.fault.size());
  copy_text(w.target, sizeof w.target, m.target.data(), m.target.size());
  copy_text(w.kind, sizeof w.kind, m.kind.data(), m.kind.size());
  copy_text(w.message, sizeof w.message, m.message.data(), m.message.size());
}

void to_wire(const msg::FaultCommand& m, hil_msgs_FaultCommand& w) {
  copy_text(m.name.data(), m.name.size(), w.name, sizeof w.name);
  copy_text(m.target.data(), m.target.size(), w.target, sizeof w.target);
  copy_text(m.kind.data(), m.kind.size(), w.kind, sizeof w.kind);
  copy_text(m.params.data(), m.params.size(), w.params, sizeof w.params);
  w.for_s = m.for_s;
  copy_text(m.sender.data(), m.sender.size(), w.sender, sizeof w.sender);
}
void from_wire(const hil_msgs_FaultCommand& w, msg::FaultCommand& m) {
  copy_text(w.name, sizeof w.name, m.name.data(), m.name.size());
  copy_text(w.target, sizeof w.target, m.target.data(), m.target.size());
  copy_text(w.kind, sizeof w.kind, m.kind.data(), m.kind.size());
  copy_text(w.params, sizeof w.params, m.params.data(), m.params.size());
  m.for_s = w.for_s;
  copy_text(w.sender, sizeof w.sender, m.sender.data(), m.sender.size());
}

void to_wire(const msg::NodeHealth& m, hil_msgs_NodeHealth& w) {
  copy_text(m.node.data(), m.node.size(), w.node, sizeof w.node);
  w.t_ns = m.t_ns;
  w.state = to_wire_state(m.state);
  w.errors = m.errors;
  w.warnings = m.warnings;
  copy_text(m.message.data(), m.message.size(), w.message, sizeof w.message);
}
void from_wire(const hil_msgs_NodeHealth& w, msg::NodeHealth& m) {
  copy_text(w.node, sizeof w.node, m.node.data(), m.node.size());
  m.t_ns = w.t_ns;
  m.state = from_wire_state(w.state);
  m.errors = w.errors;
  m.warnings = w.warnings;
  copy_text(w.message, sizeof w.message, m.message.data(), m.message.size());
}

// ---- domain type -> wire type and descriptor ------------------------------------------------

template <class Msg>
struct Wire;

#define HIL_DDS_WIRE(T, QOS)                                                          \
  template <>                                                                         \
  struct Wire<msg::T> {                                                               \
    using type = hil_msgs_##T;                                                        \
    static const dds_topic_descriptor_t* desc() { return &hil_msgs_##T##_desc; }       \
  };
HIL_DDS_TOPICS(HIL_DDS_WIRE)
#undef HIL_DDS_WIRE

}  // namespace

template <class Msg>
const dds_topic_descriptor_t* WireCodec<Msg>::descriptor() noexcept {
  return Wire<Msg>::desc();
}

template <class Msg>
dds_return_t WireCodec<Msg>::write(dds_entity_t writer, const Msg& m, uint32_t seq) noexcept {
  typename Wire<Msg>::type w{};  // zeroed: padding and unused entries go out as zero
  to_wire(m, w);
  w.seq = seq;
  return dds_write(writer, &w);
}

template <class Msg>
dds_return_t WireCodec<Msg>::take(dds_entity_t reader, Msg& out, SampleMeta& meta) noexcept {
  typename Wire<Msg>::type w{};
  void* samples[1] = {&w};  // caller-provided buffer: Cyclone deserialises into it, no loan
  dds_sample_info_t info{};
  const dds_return_t n = dds_take(reader, samples, &info, 1, 1);
  meta.valid = n > 0 && info.valid_data;
  meta.source_ns = info.source_timestamp;
  meta.writer = info.publication_handle;
  meta.seq = w.seq;
  if (meta.valid) from_wire(w, out);
  return n;
}

#define HIL_DDS_INSTANTIATE(T, QOS) template struct WireCodec<msg::T>;
HIL_DDS_TOPICS(HIL_DDS_INSTANTIATE)
#undef HIL_DDS_INSTANTIATE

}  // namespace hil::dds
