#include "nodes/gimbal_driver/gimbal_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace hil::gimbal_driver {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// Object indices (gimbal_motor.eds).
constexpr uint16_t kMode = 0x2000;
constexpr uint16_t kPositionCmd = 0x2001;
constexpr uint16_t kRateCmd = 0x2002;
constexpr uint16_t kTorqueCmd = 0x2003;
constexpr uint16_t kEncoder = 0x2100;
constexpr uint16_t kMeasuredRate = 0x2101;
constexpr uint16_t kStatus = 0x2102;
constexpr uint16_t kCurrent = 0x2103;
constexpr uint16_t kAppliedTorque = 0x2104;
constexpr uint16_t kPositionLimit = 0x2200;
constexpr uint16_t kRateLimit = 0x2201;
constexpr uint16_t kMaxTorque = 0x2202;
constexpr uint16_t kFaults = 0x2203;
constexpr uint16_t kBacklashGrowth = 0x2204;

int32_t sat_i32(double v) noexcept {
  if (!std::isfinite(v)) return 0;
  constexpr double lo = std::numeric_limits<int32_t>::min();
  constexpr double hi = std::numeric_limits<int32_t>::max();
  return static_cast<int32_t>(std::llround(std::clamp(v, lo, hi)));
}

int16_t sat_i16(double v) noexcept {
  if (!std::isfinite(v)) return 0;
  constexpr double lo = std::numeric_limits<int16_t>::min();
  constexpr double hi = std::numeric_limits<int16_t>::max();
  return static_cast<int16_t>(std::llround(std::clamp(v, lo, hi)));
}

double sign(double v) noexcept { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

// Difference of two encoder readings, wrapped into one half turn either way.
int64_t wrap_counts(int64_t d, unsigned bits) noexcept {
  const int64_t full = int64_t{1} << bits;
  const int64_t half = full / 2;
  d = ((d + half) % full + full) % full - half;
  return d;
}

std::string hex_sub(uint16_t index, uint8_t sub) {
  std::ostringstream os;
  os << "0x" << std::hex << std::uppercase << index << "sub" << static_cast<unsigned>(sub);
  return os.str();
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("gimbal model: " + what);
}

}  // namespace

double GimbalParams::encoder_lsb_rad() const noexcept {
  return 2.0 * kPi / std::ldexp(1.0, static_cast<int>(encoder_bits));
}

// ---- Building blocks ------------------------------------------------------------------------

double braking_speed(double distance, double accel, double dt) noexcept {
  if (!(distance > 0.0)) return 0.0;
  // In units of a dt^2 (distance) and a dt (speed): moving with m this step and then with
  // m - 1, m - 2, ... down to the last positive term covers g(m) = (n + 1) m - n (n + 1) / 2
  // for n < m <= n + 1 (n integer). g is piecewise linear and increasing; invert it.
  const double G = distance / (accel * dt * dt);
  double n = std::ceil(0.5 * (std::sqrt(1.0 + 8.0 * G) - 1.0)) - 1.0;
  // Guard the rounding of the square root at the breakpoints G = n (n + 1) / 2.
  if (n < 0.0) n = 0.0;
  if (0.5 * n * (n + 1.0) >= G && n > 0.0) n -= 1.0;
  if (0.5 * (n + 1.0) * (n + 2.0) < G) n += 1.0;
  const double m = G / (n + 1.0) + 0.5 * n;
  return m * accel * dt;
}

namespace {
Reference advance(Reference s, double v_des, double accel_limit, double dt) noexcept {
  const double dv_max = accel_limit * dt;
  s.rate_rad_s += std::clamp(v_des - s.rate_rad_s, -dv_max, dv_max);
  s.angle_rad += s.rate_rad_s * dt;
  return s;
}
}  // namespace

Reference position_reference_step(Reference s, double target, double rate_limit, double accel_limit,
                                  double dt) noexcept {
  const double e = target - s.angle_rad;
  const double v_des = sign(e) * std::min(rate_limit, braking_speed(std::abs(e), accel_limit, dt));
  Reference n = advance(s, v_des, accel_limit, dt);
  // Landing: the braking curve ends exactly on the target; put r there (rounding would leave a
  // residue of 1e-17 rad that the next steps chase).
  if (std::abs(target - n.angle_rad) <= 1e-12) n.angle_rad = target;
  return n;
}

Reference rate_reference_step(Reference s, double rate_cmd, double lo, double hi, double rate_limit,
                              double accel_limit, double dt, bool* braking) noexcept {
  double v_des = std::clamp(rate_cmd, -rate_limit, rate_limit);
  bool cut = false;
  if (v_des > 0.0) {
    const double ahead = hi - s.angle_rad;
    const double v_max = braking_speed(ahead, accel_limit, dt);
    if (v_max < v_des) {
      v_des = v_max;
      cut = true;
    }
  } else if (v_des < 0.0) {
    const double ahead = s.angle_rad - lo;
    const double v_max = braking_speed(ahead, accel_limit, dt);
    if (v_max < -v_des) {
      v_des = -v_max;
      cut = true;
    }
  }
  if (braking != nullptr) *braking = cut;
  return advance(s, v_des, accel_limit, dt);
}

double play(double y, double x, double b) noexcept {
  const double half = 0.5 * std::max(b, 0.0);
  if (x - y > half) return x - half;
  if (y - x > half) return x + half;
  return y;
}

double quantise(double x, double step) noexcept {
  return step > 0.0 ? step * std::round(x / step) : x;
}

int32_t encoder_counts(double angle_rad, unsigned bits) noexcept {
  if (!std::isfinite(angle_rad)) return 0;
  const double lsb = 2.0 * kPi / std::ldexp(1.0, static_cast<int>(bits));
  const double w = std::remainder(angle_rad, 2.0 * kPi);
  return static_cast<int32_t>(wrap_counts(std::llround(w / lsb), bits));
}

// ---- Loader ---------------------------------------------------------------------------------

namespace {
enum class Bound { closed, open };
double ranged(const config::YamlReader& m, const std::string& key, double lo, Bound lo_b, double hi,
              Bound hi_b) {
  const config::YamlReader v = m.at(key);
  const double x = v.as_double();
  const bool ok_lo = lo_b == Bound::closed ? x >= lo : x > lo;
  const bool ok_hi = hi_b == Bound::closed ? x <= hi : x < hi;
  if (!std::isfinite(x) || !ok_lo || !ok_hi) {
    std::ostringstream os;
    os << "must be in " << (lo_b == Bound::closed ? "[" : "(") << lo << ", " << hi
       << (hi_b == Bound::closed ? "]" : ")") << ", got " << x;
    throw v.error(os.str());
  }
  return x;
}
}  // namespace

GimbalParams load_gimbal_params(const config::YamlReader& model) {
  model.check_keys({"step_deg", "backlash_deg", "encoder_bits", "torque_constant_Nm_per_A",
                    "gear_ratio", "gear_efficiency", "max_torque_Nm", "rate_limit_deg_s",
                    "accel_limit_deg_s2", "servo_bandwidth_rad_s", "servo_damping",
                    "joint_inertia_kg_m2", "in_position_window_deg", "hard_stop_deg",
                    "soft_limit_margin_deg", "hard_stop_bandwidth_rad_s", "hard_stop_damping"});
  constexpr auto C = Bound::closed;
  constexpr auto O = Bound::open;
  GimbalParams p;
  p.step_rad = ranged(model, "step_deg", 0.0, C, 1.0, C) * kDeg;
  p.backlash_rad = ranged(model, "backlash_deg", 0.0, C, 1.0, C) * kDeg;
  {
    const config::YamlReader v = model.at("encoder_bits");
    const int64_t bits = v.as_int();
    if (bits < 8 || bits > 24) {
      throw v.error("must be an integer in [8, 24], got " + std::to_string(bits));
    }
    p.encoder_bits = static_cast<unsigned>(bits);
  }
  p.torque_constant_Nm_per_A = ranged(model, "torque_constant_Nm_per_A", 0.0, O, 10.0, C);
  p.gear_ratio = ranged(model, "gear_ratio", 1.0, C, 10000.0, C);
  p.gear_efficiency = ranged(model, "gear_efficiency", 0.0, O, 1.0, C);
  const double max_torque = ranged(model, "max_torque_Nm", 0.0, O, 10.0, C);
  p.rate_limit_rad_s = ranged(model, "rate_limit_deg_s", 0.0, O, 10.0, C) * kDeg;
  p.accel_limit_rad_s2 = ranged(model, "accel_limit_deg_s2", 0.0, O, 100.0, C) * kDeg;
  p.servo_bandwidth_rad_s = ranged(model, "servo_bandwidth_rad_s", 0.0, O, 100.0, C);
  p.servo_damping = ranged(model, "servo_damping", 0.0, O, 5.0, C);
  const double inertia = ranged(model, "joint_inertia_kg_m2", 0.0, O, 1000.0, C);
  p.in_position_window_rad = ranged(model, "in_position_window_deg", 0.0, C, 10.0, C) * kDeg;
  const double stop_deg = ranged(model, "hard_stop_deg", 0.0, O, 180.0, C);
  p.soft_limit_margin_rad = ranged(model, "soft_limit_margin_deg", 0.0, C, stop_deg, O) * kDeg;
  p.hard_stop_bandwidth_rad_s = ranged(model, "hard_stop_bandwidth_rad_s", 0.0, O, 1000.0, C);
  p.hard_stop_damping = ranged(model, "hard_stop_damping", 0.0, C, 5.0, C);
  for (AxisParams& a : p.axes) {
    a.max_torque_Nm = max_torque;
    a.inertia_kg_m2 = inertia;
    a.min_rad = -stop_deg * kDeg;
    a.max_rad = stop_deg * kDeg;
  }
  return p;
}

// ---- Model ----------------------------------------------------------------------------------

GimbalMotorModel::GimbalMotorModel(const GimbalParams& params, double control_period_s)
    : p_(params), dt_(control_period_s), lsb_(params.encoder_lsb_rad()) {
  require(p_.axis_count >= 1 && p_.axis_count <= kMaxAxes, "axis_count must be 1 or 2");
  require(std::isfinite(dt_) && dt_ > 0.0, "control period must be > 0");
  for (std::size_t i = 0; i < kMaxAxes; ++i) {
    const AxisParams& a = p_.axes[i];
    const std::string n = "axis " + std::to_string(i + 1) + ": ";
    require(std::isfinite(a.max_torque_Nm) && a.max_torque_Nm > 0.0,
            n + "max_torque_Nm must be finite and > 0");
    require(std::isfinite(a.inertia_kg_m2) && a.inertia_kg_m2 > 0.0,
            n + "inertia_kg_m2 must be finite and > 0");
    require(std::isfinite(a.min_rad) && std::isfinite(a.max_rad) &&
                a.min_rad + p_.soft_limit_margin_rad < 0.0 &&
                a.max_rad - p_.soft_limit_margin_rad > 0.0,
            n + "hard stops must be finite with min_rad + margin < 0 < max_rad - margin");
  }
  require(p_.step_rad >= 0.0 && p_.backlash_rad >= 0.0, "step and backlash must be >= 0");
  require(p_.encoder_bits >= 8 && p_.encoder_bits <= 24, "encoder_bits must be in 8..24");
  require(p_.output_torque_constant() > 0.0, "torque constant, gear ratio, efficiency must be > 0");
  require(p_.rate_limit_rad_s > 0.0 && p_.accel_limit_rad_s2 > 0.0,
          "rate and acceleration limits must be > 0");
  require(p_.servo_bandwidth_rad_s > 0.0 && p_.servo_damping > 0.0,
          "servo bandwidth and damping must be > 0");
  require(p_.hard_stop_bandwidth_rad_s > 0.0 && p_.hard_stop_damping >= 0.0,
          "hard stop bandwidth must be > 0, damping >= 0");
  require(p_.in_position_window_rad >= 0.0 && p_.soft_limit_margin_rad >= 0.0,
          "in-position window and soft limit margin must be >= 0");
  // A sampled-data PD (torque held for dt) is stable and well damped for w dt well below 1.
  require(p_.servo_bandwidth_rad_s * dt_ <= 0.5,
          "servo_bandwidth_rad_s x control period must be <= 0.5 (SYNC too slow for the servo)");
  require(p_.hard_stop_bandwidth_rad_s * dt_ <= 0.5,
          "hard_stop_bandwidth_rad_s x control period must be <= 0.5 (SYNC too slow for the "
          "emulated stop)");
  for (std::size_t i = 0; i < kMaxAxes; ++i) {
    const AxisParams& a = p_.axes[i];
    const double soft = std::min(std::min(-a.min_rad, a.max_rad) - p_.soft_limit_margin_rad, kPi);
    soft_limit_urad_[i] = static_cast<int32_t>(std::floor(soft * 1e6));
    rate_limit_urad_s_[i] = sat_i32(p_.rate_limit_rad_s * 1e6);
    max_torque_uNm_[i] = sat_i32(a.max_torque_Nm * 1e6);
  }
}

double GimbalMotorModel::configured_soft_limit_rad(std::size_t axis) const noexcept {
  return axis < kMaxAxes ? soft_limit_urad_[axis] * 1e-6 : 0.0;
}

void GimbalMotorModel::configure() {
  if (!attached()) throw std::logic_error("gimbal model: configure() before attach()");
  canopen::ObjectDictionary& od = node().od();
  // The dictionary must carry every object the model uses, with the model's types.
  struct Need {
    uint16_t index;
    std::size_t size;
  };
  constexpr Need needs[] = {{kMode, 1},          {kPositionCmd, 4},   {kRateCmd, 4},
                            {kTorqueCmd, 4},     {kEncoder, 4},       {kMeasuredRate, 4},
                            {kStatus, 2},        {kCurrent, 2},       {kAppliedTorque, 4},
                            {kPositionLimit, 4}, {kRateLimit, 4},     {kMaxTorque, 4},
                            {kFaults, 1},        {kBacklashGrowth, 4}};
  for (const Need& n : needs) {
    for (uint8_t sub = 1; sub <= kMaxAxes; ++sub) {
      const canopen::SubObject* s = od.find(n.index, sub);
      require(s != nullptr && s->size() == n.size && canopen::is_numeric(s->type()),
              "dictionary lacks " + hex_sub(n.index, sub) + " of " + std::to_string(n.size) +
                  " bytes (not config/devices/gimbal_motor.eds with the torque mode objects?)");
    }
  }
  for (std::size_t i = 0; i < kMaxAxes; ++i) {
    const auto sub = static_cast<uint8_t>(i + 1);
    const std::pair<uint16_t, int32_t> writes[] = {{kPositionLimit, soft_limit_urad_[i]},
                                                   {kRateLimit, rate_limit_urad_s_[i]},
                                                   {kMaxTorque, max_torque_uNm_[i]}};
    for (const auto& [index, value] : writes) {
      const canopen::AbortCode c = od.set<int32_t>(index, sub, value);
      if (c != canopen::AbortCode::none) {
        std::ostringstream os;
        os << "object " << hex_sub(index, sub) << " refused the configured value " << value
           << " (SDO abort 0x" << std::hex << static_cast<uint32_t>(c)
           << "): outside the EDS limits";
        throw std::invalid_argument("gimbal model: " + os.str());
      }
    }
  }
  configured_ = true;
}

void GimbalMotorModel::write_configured() noexcept {
  canopen::ObjectDictionary& od = node().od();
  for (std::size_t i = 0; i < kMaxAxes; ++i) {
    const auto sub = static_cast<uint8_t>(i + 1);
    (void)od.set<int32_t>(kPositionLimit, sub, soft_limit_urad_[i]);
    (void)od.set<int32_t>(kRateLimit, sub, rate_limit_urad_s_[i]);
    (void)od.set<int32_t>(kMaxTorque, sub, max_torque_uNm_[i]);
  }
}

void GimbalMotorModel::reset_state() noexcept {
  for (Axis& s : ax_) {
    const double angle = s.angle;
    const double rate = s.rate;
    s = Axis{};
    s.angle = angle;  // the plant does not move at a reset
    s.rate = rate;
  }
  stop_mask_ = 0;
  jam_mask_ = 0;
}

void GimbalMotorModel::on_reset(canopen::NmtCommand which, int64_t /*now_ns*/) noexcept {
  if (which != canopen::NmtCommand::reset_node) return;
  // Reset node restored the EDS defaults and forgot the active EMCYs: start over.
  reset_state();
  if (configured_ && attached()) write_configured();
}

void GimbalMotorModel::set_joint_state(std::size_t axis, double angle_rad,
                                       double rate_rad_s) noexcept {
  if (axis >= p_.axis_count) return;
  if (!std::isfinite(angle_rad) || !std::isfinite(rate_rad_s)) {
    ++counters_.bad_inputs;
    return;
  }
  ax_[axis].angle = angle_rad;
  ax_[axis].rate = rate_rad_s;
}

void GimbalMotorModel::step(uint64_t /*tick*/, bool enabled, int64_t now_ns) noexcept {
  ++counters_.steps;
  if (!enabled) ++counters_.stopped_steps;
  uint8_t stop_mask = 0;
  uint8_t jam_mask = 0;
  for (std::size_t a = 0; a < p_.axis_count; ++a) {
    step_axis(a, enabled);
    if (ax_[a].stop_side != 0) stop_mask |= static_cast<uint8_t>(1u << a);
    if (ax_[a].jam_flagged) jam_mask |= static_cast<uint8_t>(1u << a);
  }
  update_emcy(kEmcyHardStop, canopen::emcy::kRegManufacturer, stop_mask, stop_mask_, now_ns);
  update_emcy(kEmcyJammed, canopen::emcy::kRegGeneric, jam_mask, jam_mask_, now_ns);
}

void GimbalMotorModel::update_emcy(uint16_t code, uint8_t reg_bits, uint8_t mask,
                                   uint8_t& prev_mask, int64_t now_ns) noexcept {
  const auto entered = static_cast<uint8_t>(mask & ~prev_mask);
  if (entered != 0) {
    const std::size_t a = (entered & 1u) != 0 ? 0 : 1;
    const Axis& s = ax_[a];
    const int16_t angle_mrad = sat_i16(s.enc * 1e3);
    uint8_t side = 0;
    if (code == kEmcyHardStop) side = s.stop_side > 0 ? 1 : 2;
    const uint8_t mfr[5] = {static_cast<uint8_t>(a + 1), mask, side,
                            static_cast<uint8_t>(static_cast<uint16_t>(angle_mrad) & 0xFF),
                            static_cast<uint8_t>(static_cast<uint16_t>(angle_mrad) >> 8)};
    (void)node().raise_emcy(code, reg_bits, mfr, now_ns);
    ++counters_.emcy_raised;
  } else if (mask == 0 && prev_mask != 0) {
    (void)node().clear_emcy(code, now_ns);
    ++counters_.emcy_cleared;
  }
  prev_mask = mask;
}

void GimbalMotorModel::step_axis(std::size_t a, bool enabled) noexcept {
  Axis& s = ax_[a];
  const AxisParams& ap = p_.axes[a];
  canopen::ObjectDictionary& od = node().od();
  const auto sub = static_cast<uint8_t>(a + 1);

  const uint8_t mode = od.get<uint8_t>(kMode, sub).value_or(0);
  const uint8_t faults = od.get<uint8_t>(kFaults, sub).value_or(0);
  const double growth = std::max(0, od.get<int32_t>(kBacklashGrowth, sub).value_or(0)) * 1e-6;
  const double soft = std::max(0, od.get<int32_t>(kPositionLimit, sub).value_or(0)) * 1e-6;
  const double w_lim = std::max(0, od.get<int32_t>(kRateLimit, sub).value_or(0)) * 1e-6;
  const double tau_max =
      std::min(std::max(0, od.get<int32_t>(kMaxTorque, sub).value_or(0)) * 1e-6, ap.max_torque_Nm);
  const double J = ap.inertia_kg_m2;

  // Encoder on the output.
  if ((faults & fault::kEncoderGlitch) != 0 && s.enc_valid) {
    s.meas_rate = 0.0;  // frozen reading
    ++counters_.encoder_glitched;
  } else {
    const int32_t n = encoder_counts(s.angle, p_.encoder_bits);
    const int64_t d = s.enc_valid ? wrap_counts(int64_t{n} - s.counts, p_.encoder_bits) : 0;
    s.meas_rate = static_cast<double>(d) * lsb_ / dt_;
    s.counts = n;
    s.enc_valid = true;
  }
  s.enc = static_cast<double>(s.counts) * lsb_;

  // Commanded travel: the soft limit intersected with the hard stops less the margin.
  const double lo = std::max(-soft, ap.min_rad + p_.soft_limit_margin_rad);
  const double hi = std::min(soft, ap.max_rad - p_.soft_limit_margin_rad);

  bool at_limit = false;
  bool in_position = false;
  double tau = 0.0;
  if (!enabled) {
    s.ref_valid = false;
  } else {
    if (s.mode != 0xFF && mode != s.mode) ++counters_.mode_changes;
    if (mode != s.mode || !s.ref_valid) {
      s.ref = Reference{s.enc, std::clamp(s.meas_rate, -w_lim, w_lim)};
      s.y = s.enc;
      s.y_rate = 0.0;
      s.ref_valid = true;
    }
    s.mode = mode;
    if (mode == static_cast<uint8_t>(ControlMode::torque)) {
      const double cmd = od.get<int32_t>(kTorqueCmd, sub).value_or(0) * 1e-6;
      tau = std::clamp(cmd, -tau_max, tau_max);
      if (tau != cmd) ++counters_.torque_limited;
      if (std::abs(s.meas_rate) > w_lim && tau * s.meas_rate > 0.0) {
        tau = 0.0;
        ++counters_.rate_cut;
      }
    } else {
      double target = 0.0;
      if (mode == static_cast<uint8_t>(ControlMode::position)) {
        const double cmd = od.get<int32_t>(kPositionCmd, sub).value_or(0) * 1e-6;
        target = std::clamp(cmd, lo, hi);
        at_limit = target != cmd;
        s.ref = position_reference_step(s.ref, target, w_lim, p_.accel_limit_rad_s2, dt_);
      } else {
        const double cmd = od.get<int32_t>(kRateCmd, sub).value_or(0) * 1e-6;
        s.ref =
            rate_reference_step(s.ref, cmd, lo, hi, w_lim, p_.accel_limit_rad_s2, dt_, &at_limit);
      }
      if (at_limit) ++counters_.position_limited;
      const double r_q = quantise(s.ref.angle_rad, p_.step_rad);
      const double b = p_.backlash_rad + growth;
      s.y = play(s.y, r_q, b);
      bool engaged = true;
      if (b > 0.0) {
        const double d = r_q - s.y;
        engaged = s.ref.rate_rad_s * d > 0.0 && std::abs(d) >= 0.5 * b * (1.0 - 1e-9);
      }
      s.y_rate = engaged ? s.ref.rate_rad_s : 0.0;
      const double w = p_.servo_bandwidth_rad_s;
      const double cmd_tau =
          J * (w * w * (s.y - s.enc) + 2.0 * p_.servo_damping * w * (s.y_rate - s.meas_rate));
      tau = std::clamp(cmd_tau, -tau_max, tau_max);
      if (tau != cmd_tau) ++counters_.torque_limited;
      if (mode == static_cast<uint8_t>(ControlMode::position)) {
        in_position = !at_limit && s.ref.angle_rad == target && s.ref.rate_rad_s == 0.0 &&
                      std::abs(target - s.enc) <= p_.in_position_window_rad;
      }
    }
  }
  s.tau_m = tau;
  s.current = tau / p_.output_torque_constant();

  // Mechanics the device emulates: a seized gear and the hard stops (true angle and rate).
  const double ws = p_.hard_stop_bandwidth_rad_s;
  const double zs = p_.hard_stop_damping;
  const bool jam = (faults & fault::kJammed) != 0;
  if (jam && !s.jammed) s.jam_angle = s.angle;
  s.jammed = jam;
  s.jam_flagged = jam && (faults & fault::kJamUnflagged) == 0;
  double tau_out = tau;
  if (jam) {
    tau_out = -J * (ws * ws * (s.angle - s.jam_angle) + 2.0 * zs * ws * s.rate);
    ++counters_.jammed;
  }
  double tau_stop = 0.0;
  s.stop_side = 0;
  if (s.angle > ap.max_rad) {
    s.stop_side = 1;
    tau_stop = std::min(0.0, -J * (ws * ws * (s.angle - ap.max_rad) + 2.0 * zs * ws * s.rate));
  } else if (s.angle < ap.min_rad) {
    s.stop_side = -1;
    tau_stop = std::max(0.0, -J * (ws * ws * (s.angle - ap.min_rad) + 2.0 * zs * ws * s.rate));
  }
  if (s.stop_side != 0) {
    at_limit = true;
    ++counters_.at_hard_stop;
  }
  s.tau_joint = tau_out + tau_stop;

  uint16_t st = 0;
  if (enabled && !s.jam_flagged) st |= status::kReady;
  if (in_position) st |= status::kInPosition;
  if (at_limit) st |= status::kAtLimit;
  if (s.jam_flagged) st |= status::kFault;
  if (s.enc_valid) st |= status::kHomed;
  s.status = st;

  (void)od.set<int32_t>(kEncoder, sub, sat_i32(s.enc * 1e6));
  (void)od.set<int32_t>(kMeasuredRate, sub, sat_i32(s.meas_rate * 1e6));
  (void)od.set<uint16_t>(kStatus, sub, st);
  (void)od.set<int16_t>(kCurrent, sub, sat_i16(s.current * 1e3));
  (void)od.set<int32_t>(kAppliedTorque, sub, sat_i32(s.tau_m * 1e6));
}

// ---- Getters --------------------------------------------------------------------------------

double GimbalMotorModel::joint_torque_Nm(std::size_t axis) const noexcept {
  return axis < p_.axis_count ? ax_[axis].tau_joint : 0.0;
}
double GimbalMotorModel::motor_torque_Nm(std::size_t axis) const noexcept {
  return axis < p_.axis_count ? ax_[axis].tau_m : 0.0;
}
double GimbalMotorModel::encoder_angle_rad(std::size_t axis) const noexcept {
  return axis < p_.axis_count ? ax_[axis].enc : 0.0;
}
double GimbalMotorModel::measured_rate_rad_s(std::size_t axis) const noexcept {
  return axis < p_.axis_count ? ax_[axis].meas_rate : 0.0;
}
double GimbalMotorModel::current_A(std::size_t axis) const noexcept {
  return axis < p_.axis_count ? ax_[axis].current : 0.0;
}
uint16_t GimbalMotorModel::status_word(std::size_t axis) const noexcept {
  return axis < p_.axis_count ? ax_[axis].status : uint16_t{0};
}
Reference GimbalMotorModel::reference(std::size_t axis) const noexcept {
  return axis < p_.axis_count ? ax_[axis].ref : Reference{};
}
double GimbalMotorModel::output_target_rad(std::size_t axis) const noexcept {
  return axis < p_.axis_count ? ax_[axis].y : 0.0;
}

}  // namespace hil::gimbal_driver
