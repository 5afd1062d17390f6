#include "nodes/rw_driver/reaction_wheel_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "nodes/common/yaml_reader.hpp"

namespace hil::rw_driver {

namespace {

// One parameter: its yaml key, where it lives in the struct, and its admissible range.
struct Field {
  const char* key;
  double ReactionWheelParams::*member;
  double low;
  double high;
  bool low_open;  // (low, high] instead of [low, high]
};

// The yaml keys (the two spacecraft fields are not among them).
constexpr std::array<Field, 23> kFields{{
    {"torque_constant_Nm_A", &ReactionWheelParams::torque_constant_Nm_A, 0.0, 1.0, true},
    {"max_current_A", &ReactionWheelParams::max_current_A, 0.0, 30.0, true},
    {"winding_resistance_ohm", &ReactionWheelParams::winding_resistance_ohm, 0.0, 100.0, true},
    {"motor_time_constant_s", &ReactionWheelParams::motor_time_constant_s, 0.0, 1.0, true},
    {"coulomb_friction_Nm", &ReactionWheelParams::coulomb_friction_Nm, 0.0, 0.01, false},
    {"viscous_friction_Nm_s_rad", &ReactionWheelParams::viscous_friction_Nm_s_rad, 0.0, 1e-3,
     false},
    {"friction_smoothing_rad_s", &ReactionWheelParams::friction_smoothing_rad_s, 0.0, 10.0, true},
    {"tach_resolution_rad_s", &ReactionWheelParams::tach_resolution_rad_s, 0.001, 1.0, false},
    {"current_resolution_A", &ReactionWheelParams::current_resolution_A, 0.001, 1.0, false},
    {"speed_kp_Nm_s_rad", &ReactionWheelParams::speed_kp_Nm_s_rad, 0.0, 10.0, false},
    {"speed_ki_Nm_rad", &ReactionWheelParams::speed_ki_Nm_rad, 0.0, 100.0, false},
    {"thermal_capacity_J_K", &ReactionWheelParams::thermal_capacity_J_K, 0.0, 1e5, true},
    {"thermal_resistance_K_W", &ReactionWheelParams::thermal_resistance_K_W, 0.0, 1000.0, true},
    {"ambient_temperature_C", &ReactionWheelParams::ambient_temperature_C, -100.0, 150.0, false},
    {"friction_heat_fraction", &ReactionWheelParams::friction_heat_fraction, 0.0, 1.0, false},
    {"overtemperature_C", &ReactionWheelParams::overtemperature_C, -100.0, 200.0, false},
    {"overtemperature_hysteresis_K", &ReactionWheelParams::overtemperature_hysteresis_K, 0.0, 100.0,
     false},
    {"overspeed_factor", &ReactionWheelParams::overspeed_factor, 1.0, 2.0, false},
    {"overcurrent_time_s", &ReactionWheelParams::overcurrent_time_s, 0.0, 10.0, false},
    {"seizure_time_constant_s", &ReactionWheelParams::seizure_time_constant_s, 0.001, 1.0, false},
    {"stall_torque_Nm", &ReactionWheelParams::stall_torque_Nm, 0.0, 1.0, true},
    {"stall_speed_rad_s", &ReactionWheelParams::stall_speed_rad_s, 0.0, 10.0, true},
    {"stall_time_s", &ReactionWheelParams::stall_time_s, 0.0, 10.0, false},
}};

bool in_range(const Field& f, double v) {
  return std::isfinite(v) && (f.low_open ? v > f.low : v >= f.low) && v <= f.high;
}

std::string range_text(const Field& f) {
  return std::string(f.low_open ? "(" : "[") + std::to_string(f.low) + ", " +
         std::to_string(f.high) + "]";
}

// Ranges that depend on two fields; returns an empty string when fine.
std::string cross_check(const ReactionWheelParams& p, const char** key) {
  if (p.overtemperature_C <= p.ambient_temperature_C) {
    *key = "overtemperature_C";
    return "must be above ambient_temperature_C";
  }
  if (p.overtemperature_hysteresis_K >= p.overtemperature_C - p.ambient_temperature_C) {
    *key = "overtemperature_hysteresis_K";
    return "must be below overtemperature_C - ambient_temperature_C";
  }
  return {};
}

[[nodiscard]] double quantise(double x, double r) noexcept { return r * std::round(x / r); }

template <typename T>
[[nodiscard]] T saturate_round(double x) noexcept {
  constexpr double lo = static_cast<double>(std::numeric_limits<T>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<T>::max());
  const double r = std::round(x);
  if (!(r >= lo)) return std::numeric_limits<T>::min();  // also NaN
  if (r > hi) return std::numeric_limits<T>::max();
  return static_cast<T>(r);
}

void store_le16(uint8_t* b, uint16_t v) noexcept {
  b[0] = static_cast<uint8_t>(v & 0xFF);
  b[1] = static_cast<uint8_t>(v >> 8);
}
void store_le32(uint8_t* b, uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
}

}  // namespace

void validate_reaction_wheel_params(const ReactionWheelParams& p) {
  if (!(std::isfinite(p.max_torque_Nm) && p.max_torque_Nm > 0.0 && p.max_torque_Nm <= 1.0)) {
    throw std::invalid_argument("reaction wheel max_torque_Nm " + std::to_string(p.max_torque_Nm) +
                                " outside (0, 1] (0x2200 limits)");
  }
  if (!(std::isfinite(p.max_speed_rad_s) && p.max_speed_rad_s > 0.0 &&
        p.max_speed_rad_s <= 1000.0)) {
    throw std::invalid_argument("reaction wheel max_speed_rad_s " +
                                std::to_string(p.max_speed_rad_s) +
                                " outside (0, 1000] (0x2201 limits)");
  }
  if (!(std::isfinite(p.rotor_inertia_kg_m2) && p.rotor_inertia_kg_m2 > 0.0 &&
        p.rotor_inertia_kg_m2 <= 100.0)) {
    throw std::invalid_argument("reaction wheel rotor_inertia_kg_m2 " +
                                std::to_string(p.rotor_inertia_kg_m2) + " outside (0, 100]");
  }
  for (const Field& f : kFields) {
    const double v = p.*f.member;
    if (!in_range(f, v)) {
      throw std::invalid_argument("reaction wheel " + std::string(f.key) + " " + std::to_string(v) +
                                  " outside " + range_text(f));
    }
  }
  const char* key = nullptr;
  const std::string why = cross_check(p, &key);
  if (!why.empty()) throw std::invalid_argument("reaction wheel " + std::string(key) + " " + why);
}

ReactionWheelParams load_reaction_wheel_params(const config::YamlReader& model) {
  std::set<std::string> allowed;
  for (const Field& f : kFields) allowed.insert(f.key);
  model.check_keys(allowed);
  ReactionWheelParams p;
  for (const Field& f : kFields) {
    const config::YamlReader v = model.at(f.key);
    const double x = v.as_double();
    if (!in_range(f, x)) throw v.error("value " + v.as_string() + " outside " + range_text(f));
    p.*f.member = x;
  }
  const char* key = nullptr;
  const std::string why = cross_check(p, &key);
  if (!why.empty()) throw model.at(key).error(why);
  return p;
}

ReactionWheelModel::ReactionWheelModel(const ReactionWheelParams& p, double control_period_s)
    : p_(p), dt_(control_period_s), temperature_C_(p.ambient_temperature_C) {
  if (!(std::isfinite(control_period_s) && control_period_s > 0.0 && control_period_s <= 10.0)) {
    throw std::invalid_argument("reaction wheel control period " +
                                std::to_string(control_period_s) + " s outside (0, 10]");
  }
  validate_reaction_wheel_params(p_);
  const double tau = p_.motor_time_constant_s;
  lag_a_ = std::exp(-dt_ / tau);
  lag_mean_ = tau / dt_ * (1.0 - lag_a_);
  lag_sq_ = tau / (2.0 * dt_) * (1.0 - lag_a_ * lag_a_);
  thermal_a_ = std::exp(-dt_ / (p_.thermal_resistance_K_W * p_.thermal_capacity_J_K));
  // Smallest n with n dt > t_oc (the 1e-9 keeps 0.05 / 0.01 from landing on 4.999...).
  overcurrent_periods_ = static_cast<uint64_t>(std::floor(p_.overcurrent_time_s / dt_ + 1e-9)) + 1;
  seize_a_ = std::exp(-dt_ / p_.seizure_time_constant_s);
  // Periods covering the stall time (the 1e-9 keeps 0.1 / 0.02 from landing on 5.000...1).
  stall_periods_ = std::max<uint64_t>(
      1, static_cast<uint64_t>(std::ceil(p_.stall_time_s / dt_ - 1e-9)));
}

void ReactionWheelModel::configure() {
  if (!attached()) throw std::logic_error("ReactionWheelModel::configure before attach");
  struct Need {
    uint16_t index;
    std::size_t size;
  };
  constexpr std::array<Need, 12> kNeeded{{{rw_od::kControlMode, 1},
                                          {rw_od::kTorqueCommand, 4},
                                          {rw_od::kSpeedCommand, 4},
                                          {rw_od::kMeasuredSpeed, 4},
                                          {rw_od::kAppliedTorque, 4},
                                          {rw_od::kCurrent, 2},
                                          {rw_od::kTemperature, 2},
                                          {rw_od::kStatusWord, 2},
                                          {rw_od::kSaturationCount, 4},
                                          {rw_od::kMaxTorque, 4},
                                          {rw_od::kMaxSpeed, 4},
                                          {0x1001, 1}}};
  auto need = [&](uint16_t index, uint8_t sub, std::size_t size) {
    const canopen::SubObject* s = node().od().find(index, sub);
    if (s == nullptr || s->size() != size) {
      char hex[16];
      if (sub == 0) {
        std::snprintf(hex, sizeof hex, "0x%04X", index);
      } else {
        std::snprintf(hex, sizeof hex, "0x%04Xsub%u", index, static_cast<unsigned>(sub));
      }
      throw std::invalid_argument(
          std::string("reaction wheel model: object ") + hex +
          (s == nullptr ? " missing from the dictionary" : " has another size than the EDS's"));
    }
  };
  for (const Need& n : kNeeded) need(n.index, 0, n.size);
  need(rw_od::kFaultInjection, rw_od::kFaultSeized, 1);
  need(rw_od::kFaultInjection, rw_od::kFaultFriction, 2);
  need(rw_od::kFaultInjection, rw_od::kFaultTorque, 2);
  need(rw_od::kFaultInjection, rw_od::kFaultTachStuck, 1);
  need(rw_od::kFaultInjection, rw_od::kFaultPowerOff, 4);
  node().od().set_write_hook(rw_od::kFaultInjection, [this](const canopen::WriteRequest& r) {
    return on_fault_write(r);
  });
  max_torque_raw_ = saturate_round<int32_t>(p_.max_torque_Nm * 1e6);
  max_speed_raw_ = saturate_round<int32_t>(p_.max_speed_rad_s * 1e3);
  if (node().od().set<int32_t>(rw_od::kMaxTorque, 0, max_torque_raw_) != canopen::AbortCode::none) {
    throw std::invalid_argument("reaction wheel max_torque_Nm " + std::to_string(p_.max_torque_Nm) +
                                " outside the limits of 0x2200");
  }
  if (node().od().set<int32_t>(rw_od::kMaxSpeed, 0, max_speed_raw_) != canopen::AbortCode::none) {
    throw std::invalid_argument("reaction wheel max_speed_rad_s " +
                                std::to_string(p_.max_speed_rad_s) +
                                " outside the limits of 0x2201");
  }
  configured_ = true;
  speed_meas_rad_s_ = quantise(rotor_speed_rad_s_, p_.tach_resolution_rad_s);
  write_faults();
  write_measured();
}

void ReactionWheelModel::write_faults() noexcept {
  canopen::ObjectDictionary& od = node().od();
  (void)od.set<uint8_t>(rw_od::kFaultInjection, rw_od::kFaultSeized, seized_ ? 1 : 0);
  (void)od.set<uint16_t>(rw_od::kFaultInjection, rw_od::kFaultFriction, friction_permille_);
  (void)od.set<uint16_t>(rw_od::kFaultInjection, rw_od::kFaultTorque, torque_permille_);
  (void)od.set<uint8_t>(rw_od::kFaultInjection, rw_od::kFaultTachStuck, tach_stuck_ ? 1 : 0);
}

void ReactionWheelModel::read_faults() noexcept {
  const canopen::ObjectDictionary& od = node().od();
  seized_ = od.get<uint8_t>(rw_od::kFaultInjection, rw_od::kFaultSeized).value_or(0) != 0;
  // The EDS limits bound SDO writes; the clamps guard a dictionary without them.
  friction_permille_ = std::min<uint16_t>(
      od.get<uint16_t>(rw_od::kFaultInjection, rw_od::kFaultFriction).value_or(1000), 60000);
  torque_permille_ = std::min<uint16_t>(
      od.get<uint16_t>(rw_od::kFaultInjection, rw_od::kFaultTorque).value_or(1000), 1000);
  const bool stuck =
      od.get<uint8_t>(rw_od::kFaultInjection, rw_od::kFaultTachStuck).value_or(0) != 0;
  // Frozen at what 0x2100 held when it was set: the previous period's reading.
  if (stuck && !tach_stuck_) tach_frozen_rad_s_ = speed_meas_rad_s_;
  tach_stuck_ = stuck;
}

canopen::AbortCode ReactionWheelModel::on_fault_write(const canopen::WriteRequest& r) noexcept {
  // Already length- and range-checked by the dictionary (EDS limits).
  const uint32_t v = canopen::detail::load_le(r.data);
  const canopen::SubObject* cur = node().od().find(r.index, r.sub);
  const uint32_t old = cur != nullptr ? cur->as_u32() : 0;
  auto injected = [&](uint64_t& kind) {
    ++kind;
    ++counters_.faults_injected;
  };
  switch (r.sub) {
    case rw_od::kFaultSeized:
      if (v != 0 && old == 0) injected(counters_.fault_seized);
      break;
    case rw_od::kFaultFriction:
      if (v != 1000 && v != old) injected(counters_.fault_friction);
      break;
    case rw_od::kFaultTorque:
      if (v != 1000 && v != old) injected(counters_.fault_torque);
      break;
    case rw_od::kFaultTachStuck:
      if (v != 0 && old == 0) injected(counters_.fault_tach_stuck);
      break;
    case rw_od::kFaultPowerOff:
      if (v != 0) {
        injected(counters_.fault_power_off);
        request_power_off(static_cast<int64_t>(v) * 1'000'000);
      }
      break;
    default:
      break;
  }
  return canopen::AbortCode::none;
}

void ReactionWheelModel::on_power(bool on, int64_t /*now_ns*/) noexcept {
  if (!on) {
    stall_armed_ = false;
    stall_run_ = 0;
    return;
  }
  // Power-up: the electronics start from scratch and the power cycle clears the injected
  // faults; Node::boot follows (reset node: on_reset writes this state into the dictionary).
  ++counters_.power_ups;
  seized_ = false;
  friction_permille_ = 1000;
  torque_permille_ = 1000;
  tach_stuck_ = false;
  tach_frozen_rad_s_ = 0.0;
  motor_state_Nm_ = 0.0;
  integral_Nm_ = 0.0;
  speed_loop_active_ = false;
  overcurrent_run_ = 0;
  stall_armed_ = false;
  stall_run_ = 0;
  derating_ = temperature_C_ > p_.overtemperature_C;
  current_A_ = 0.0;
  speed_meas_rad_s_ = quantise(rotor_speed_rad_s_, p_.tach_resolution_rad_s);
}

void ReactionWheelModel::set_rotor_speed(double w_rad_s) noexcept {
  if (!std::isfinite(w_rad_s)) {
    ++counters_.invalid_rotor_speed;
    return;
  }
  rotor_speed_rad_s_ = w_rad_s;
}

void ReactionWheelModel::write_limits() noexcept {
  if (!configured_) return;
  (void)node().od().set<int32_t>(rw_od::kMaxTorque, 0, max_torque_raw_);
  (void)node().od().set<int32_t>(rw_od::kMaxSpeed, 0, max_speed_raw_);
}

void ReactionWheelModel::write_measured() noexcept {
  canopen::ObjectDictionary& od = node().od();
  (void)od.set<int32_t>(rw_od::kMeasuredSpeed, 0, saturate_round<int32_t>(speed_meas_rad_s_ * 1e3));
  (void)od.set<int32_t>(rw_od::kAppliedTorque, 0,
                        saturate_round<int32_t>(p_.torque_constant_Nm_A * current_A_ * 1e6));
  (void)od.set<int16_t>(rw_od::kCurrent, 0, saturate_round<int16_t>(current_A_ * 1e3));
  (void)od.set<int16_t>(rw_od::kTemperature, 0, saturate_round<int16_t>(temperature_C_ * 10.0));
  (void)od.set<uint16_t>(rw_od::kStatusWord, 0, status_);
  (void)od.set<uint32_t>(rw_od::kSaturationCount, 0, saturation_count_);
}

void ReactionWheelModel::on_reset(canopen::NmtCommand which, int64_t /*now_ns*/) noexcept {
  if (which != canopen::NmtCommand::reset_node || !attached()) return;
  write_limits();
  // The producer forgot every active error: forget the latches so that a condition still
  // present is raised again at the next step.
  overspeed_latched_ = overcurrent_latched_ = overtemperature_latched_ = false;
  stall_latched_ = false;
  integral_Nm_ = 0.0;
  speed_loop_active_ = false;
  overcurrent_run_ = 0;
  stall_armed_ = false;
  stall_run_ = 0;
  saturation_count_ = 0;
  last_error_register_ = 0;
  status_ = 0;
  if (configured_) {
    write_faults();  // physical: they survive the reset (the stack restored the defaults)
    write_measured();
  }
}

void ReactionWheelModel::step(uint64_t /*tick*/, bool enabled, int64_t now_ns) noexcept {
  canopen::ObjectDictionary& od = node().od();
  ++counters_.syncs;
  const bool on = powered();
  if (on) read_faults();  // off: the dictionary is dead, the faults in effect stay
  if (seized_) ++counters_.seized_syncs;

  const double w = rotor_speed_rad_s_;
  const double w_meas = tach_stuck_ ? tach_frozen_rad_s_ : quantise(w, p_.tach_resolution_rad_s);
  // Object units to SI by division: 100000 / 1e6 is exactly the double nearest 0.1.
  const double tau_max = od.get<int32_t>(rw_od::kMaxTorque, 0).value_or(max_torque_raw_) / 1e6;
  const double w_max = od.get<int32_t>(rw_od::kMaxSpeed, 0).value_or(max_speed_raw_) / 1e3;
  const double kt = p_.torque_constant_Nm_A;
  const double tau_i = kt * p_.max_current_A;

  double d = 0.0;
  double i_dem = 0.0;
  bool torque_limited = false;
  bool speed_limited = false;
  bool current_limited = false;
  if (enabled && on) {
    const bool speed_mode = od.get<uint8_t>(rw_od::kControlMode, 0).value_or(0) == 1;
    double r = 0.0;
    double e = 0.0;
    if (speed_mode) {
      ++counters_.speed_mode_syncs;
      if (!speed_loop_active_) integral_Nm_ = std::clamp(motor_state_Nm_, -tau_i, tau_i);
      speed_loop_active_ = true;
      const double w_cmd =
          std::clamp(od.get<int32_t>(rw_od::kSpeedCommand, 0).value_or(0) / 1e3, -w_max, w_max);
      e = w_cmd - w_meas;
      r = p_.speed_kp_Nm_s_rad * e + integral_Nm_;
    } else {
      speed_loop_active_ = false;
      integral_Nm_ = 0.0;
      r = od.get<int32_t>(rw_od::kTorqueCommand, 0).value_or(0) / 1e6;
    }
    const double d1 = std::clamp(r, -tau_max, tau_max);
    torque_limited = d1 != r;
    double d2 = d1;
    if (std::abs(w_meas) >= w_max && d1 * w_meas > 0.0) d2 = 0.0;
    speed_limited = d2 != d1;
    const double d3 = derating_ ? 0.0 : d2;
    if (derating_) ++counters_.derated;
    i_dem = d3 / kt;
    d = std::clamp(d3, -tau_i, tau_i);
    current_limited = d != d3;
    if (speed_mode) {
      const bool held = d != r && e * r > 0.0;
      if (!held) {
        integral_Nm_ = std::clamp(integral_Nm_ + p_.speed_ki_Nm_rad * e * dt_, -tau_i, tau_i);
      }
    }
  } else {
    if (on) {
      ++counters_.disabled_syncs;
    } else {
      ++counters_.powered_off_syncs;
    }
    speed_loop_active_ = false;
    integral_Nm_ = 0.0;
  }
  if (torque_limited) ++counters_.torque_limited;
  if (speed_limited) ++counters_.speed_limited;
  if (current_limited) ++counters_.current_limited;
  const bool saturated = torque_limited || speed_limited || current_limited;
  if (saturated) {
    ++counters_.saturations;
    ++saturation_count_;
  }

  // Motor torque lag, exact over the period; no supply: no current, no torque at once.
  double x_mean = 0.0;
  double x2_mean = 0.0;
  if (on) {
    const double delta = motor_state_Nm_ - d;
    x_mean = d + delta * lag_mean_;
    x2_mean = d * d + 2.0 * d * delta * lag_mean_ + delta * delta * lag_sq_;
    motor_state_Nm_ = d + delta * lag_a_;
  } else {
    motor_state_Nm_ = 0.0;
  }
  // What reaches the rotor (torque loss).
  const double y = x_mean * (torque_permille_ / 1000.0);

  // Bearing: friction at the true speed, or the seized lock.
  double f = 0.0;
  double rotor = 0.0;
  double w_bar = w;
  if (seized_) {
    const double lock = p_.rotor_inertia_kg_m2 * w * (1.0 - seize_a_) / dt_;
    f = y + lock;
    rotor = -lock;
    w_bar = 0.5 * w * (1.0 + seize_a_);
  } else {
    const double k_f = friction_permille_ / 1000.0;
    const double w_s = p_.friction_smoothing_rad_s * std::max(1.0, k_f);
    f = k_f * (p_.coulomb_friction_Nm * std::tanh(w / w_s) + p_.viscous_friction_Nm_s_rad * w);
    rotor = y - f;
  }

  // Thermal node, exact for the period's mean power.
  const double p_cu = p_.winding_resistance_ohm * x2_mean / (kt * kt);
  const double p_heat = p_cu + p_.friction_heat_fraction * std::max(0.0, f * w_bar);
  const double t_ss = p_.ambient_temperature_C + p_.thermal_resistance_K_W * p_heat;
  temperature_C_ = t_ss + (temperature_C_ - t_ss) * thermal_a_;
  if (temperature_C_ > p_.overtemperature_C) {
    derating_ = true;
  } else if (derating_ && temperature_C_ < p_.overtemperature_C - p_.overtemperature_hysteresis_K) {
    derating_ = false;
  }

  demand_Nm_ = d;
  motor_mean_Nm_ = x_mean;
  delivered_Nm_ = y;
  friction_Nm_ = f;
  rotor_torque_Nm_ = rotor;
  current_A_ = quantise(x_mean / kt, p_.current_resolution_A);
  if (!on) return;  // dead electronics: nothing measured, written or raised
  speed_meas_rad_s_ = w_meas;

  status_ = 0;
  if (enabled && !derating_) status_ |= kStatusReady;
  if (torque_limited || current_limited) status_ |= kStatusTorqueSaturated;
  if (std::abs(w_meas) >= w_max) status_ |= kStatusSpeedLimit;
  if (derating_) status_ |= kStatusOverTemperature;

  // EMCYs.
  std::array<uint8_t, 5> mfr{};
  const int32_t w_raw = saturate_round<int32_t>(w_meas * 1e3);
  store_le32(mfr.data(), static_cast<uint32_t>(w_raw));
  const bool overspeed = std::abs(w_meas) > p_.overspeed_factor * w_max;
  if (overspeed && !overspeed_latched_) ++counters_.overspeed_emcys;
  (void)emcy_condition(overspeed, overspeed_latched_, kEmcyOverSpeed,
                       canopen::emcy::kRegManufacturer, mfr, now_ns);

  overcurrent_run_ = std::abs(i_dem) > p_.max_current_A ? overcurrent_run_ + 1 : 0;
  const bool overcurrent = overcurrent_run_ >= overcurrent_periods_;
  mfr = {};
  store_le16(mfr.data(), static_cast<uint16_t>(saturate_round<int16_t>(i_dem * 1e3)));
  store_le16(mfr.data() + 2, saturate_round<uint16_t>(p_.max_current_A * 1e3));
  if (overcurrent && !overcurrent_latched_) ++counters_.overcurrent_emcys;
  (void)emcy_condition(overcurrent, overcurrent_latched_, kEmcyOverCurrent,
                       canopen::emcy::kRegCurrent, mfr, now_ns);

  mfr = {};
  store_le16(mfr.data(), static_cast<uint16_t>(saturate_round<int16_t>(temperature_C_ * 10.0)));
  store_le16(mfr.data() + 2,
             static_cast<uint16_t>(saturate_round<int16_t>(p_.overtemperature_C * 10.0)));
  if (derating_ && !overtemperature_latched_) ++counters_.overtemperature_emcys;
  (void)emcy_condition(derating_, overtemperature_latched_, kEmcyOverTemperature,
                       canopen::emcy::kRegTemperature, mfr, now_ns);

  // Stall: the period that ended at this SYNC started slow under a high demand (armed) and
  // ended slow too.
  const bool slow = std::abs(w_meas) < p_.stall_speed_rad_s;
  stall_run_ = stall_armed_ && slow ? stall_run_ + 1 : 0;
  const bool stall = stall_run_ >= stall_periods_;
  stall_armed_ = slow && std::abs(d) > p_.stall_torque_Nm;
  mfr = {};
  store_le16(mfr.data(), static_cast<uint16_t>(saturate_round<int16_t>(i_dem * 1e3)));
  store_le16(mfr.data() + 2, static_cast<uint16_t>(saturate_round<int16_t>(w_meas * 1e3)));
  if (stall && !stall_latched_) ++counters_.stall_emcys;
  (void)emcy_condition(stall, stall_latched_, kEmcyMotorBlocked, canopen::emcy::kRegCurrent, mfr,
                       now_ns);

  const uint16_t previous_status = od.get<uint16_t>(rw_od::kStatusWord, 0).value_or(0);
  write_measured();
  const uint8_t reg = od.get<uint8_t>(0x1001, 0).value_or(0);
  if (status_ != previous_status || reg != last_error_register_) {
    if (node().request_tpdo(2, now_ns)) ++counters_.tpdo2_requests;
  }
  last_error_register_ = reg;
}

}  // namespace hil::rw_driver
