#include "nodes/adcs/gou_li/slew_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace hil::adcs::gou_li {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument("slew parameter '" + field + "': " + why);
}

void validate(const SlewParams& p) {
  if (!std::isfinite(p.start_time_s)) fail("start_time_s", "must be finite");
  if (!std::isfinite(p.start_angle_rad)) fail("start_angle_rad", "must be finite");
  if (!std::isfinite(p.total_angle_rad)) fail("total_angle_rad", "must be finite");
  if (std::isnan(p.max_rate_rad_s) || p.max_rate_rad_s <= 0.0) {
    fail("max_rate_rad_s", "must be positive (or +inf for a triangular slew)");
  }
  if (!std::isfinite(p.accel_rad_s2) || p.accel_rad_s2 <= 0.0) {
    fail("accel_rad_s2", "must be positive and finite");
  }
  if (!std::isfinite(p.corner_time_s) || p.corner_time_s < 0.0) {
    fail("corner_time_s", "must be zero or positive and finite");
  }
}

// Shape of one accelerate phase reaching rate v (the decelerate phase mirrors it).
struct Phase {
  double ramp_s = 0.0;  // duration of each jerk ramp (0: sharp corners)
  double hold_s = 0.0;  // duration at peak acceleration
  double peak_accel = 0.0;
  [[nodiscard]] double duration() const { return 2.0 * ramp_s + hold_s; }
};

Phase phase_for_rate(double v, double a, double t_j) {
  Phase ph;
  if (t_j <= 0.0) {
    ph.hold_s = v / a;
    ph.peak_accel = a;
  } else if (v >= a * t_j) {
    ph.ramp_s = t_j;
    ph.hold_s = std::max(0.0, v / a - t_j);
    ph.peak_accel = a;
  } else {  // the ramps meet before the acceleration reaches a
    const double jerk = a / t_j;
    ph.ramp_s = std::sqrt(v / jerk);
    ph.peak_accel = jerk * ph.ramp_s;
  }
  return ph;
}

// Accelerate plus decelerate travel at peak rate v. The rate curve of each phase is point-
// symmetric about its midpoint, so its mean is v/2 and the two phases cover v * duration.
double phase_travel(double v, double a, double t_j) {
  return v * phase_for_rate(v, a, t_j).duration();
}

// Peak rate of a slew of travel D without cruise (inverse of phase_travel, closed form).
double peak_rate_without_cruise(double D, double a, double t_j) {
  if (t_j <= 0.0) return std::sqrt(a * D);  // D = v^2 / a
  if (D >= 2.0 * a * t_j * t_j) {           // D = v^2 / a + v t_j
    return 0.5 * a * (-t_j + std::sqrt(t_j * t_j + 4.0 * D / a));
  }
  const double jerk = a / t_j;  // D = 2 jerk tau^3, v = jerk tau^2
  const double tau = std::cbrt(D / (2.0 * jerk));
  return jerk * tau * tau;
}

}  // namespace

SlewProfile::SlewProfile(const SlewParams& params) : params_(params) {
  validate(params_);
  const double t0 = params_.start_time_s;
  const double D = std::abs(params_.total_angle_rad);
  const double s = params_.total_angle_rad < 0.0 ? -1.0 : 1.0;
  const double a = params_.accel_rad_s2;
  const double t_j = params_.corner_time_s;
  end_angle_rad_ = params_.start_angle_rad + params_.total_angle_rad;
  end_time_s_ = t0;
  if (D == 0.0) return;

  double v = params_.max_rate_rad_s;
  if (!std::isfinite(v) || phase_travel(v, a, t_j) > D) v = peak_rate_without_cruise(D, a, t_j);
  const Phase ph = phase_for_rate(v, a, t_j);
  peak_rate_ = v;
  peak_accel_ = ph.peak_accel;
  accel_phase_s_ = ph.duration();
  cruise_s_ = std::max(0.0, (D - phase_travel(v, a, t_j)) / v);

  // (duration, acceleration at segment start, jerk) before the sign is applied.
  struct Piece {
    double duration, accel0, jerk;
  };
  const double j = ph.ramp_s > 0.0 ? ph.peak_accel / ph.ramp_s : 0.0;
  const double ap = ph.peak_accel;
  const std::array<Piece, kMaxSegments> pieces{{
      {ph.ramp_s, 0.0, j},    // acceleration ramps up
      {ph.hold_s, ap, 0.0},   // constant acceleration
      {ph.ramp_s, ap, -j},    // acceleration ramps down
      {cruise_s_, 0.0, 0.0},  // constant rate
      {ph.ramp_s, 0.0, -j},   // deceleration ramps up
      {ph.hold_s, -ap, 0.0},  // constant deceleration
      {ph.ramp_s, -ap, j},    // deceleration ramps down
  }};

  double t = t0;
  double angle = params_.start_angle_rad;
  double rate = 0.0;
  for (const Piece& pc : pieces) {
    if (pc.duration <= 0.0) continue;
    Segment& sg = segments_[count_++];
    sg.t0_s = t;
    sg.angle0_rad = angle;
    sg.rate0_rad_s = rate;
    sg.accel0_rad_s2 = s * pc.accel0;
    sg.jerk_rad_s3 = s * pc.jerk;
    const double T = pc.duration;
    angle += T * (rate + T * (sg.accel0_rad_s2 / 2.0 + T * sg.jerk_rad_s3 / 6.0));
    rate += T * (sg.accel0_rad_s2 + T * sg.jerk_rad_s3 / 2.0);
    t += T;
  }
  end_time_s_ = t;
}

double SlewProfile::segment_start_s(std::size_t i) const noexcept {
  return i < count_ ? segments_[i].t0_s : end_time_s_;
}

AxisSetpoint SlewProfile::at(double t_s) const noexcept {
  if (count_ == 0 || t_s < segments_[0].t0_s) {
    return {count_ == 0 ? end_angle_rad_ : params_.start_angle_rad, 0.0, 0.0};
  }
  if (t_s >= end_time_s_) return {end_angle_rad_, 0.0, 0.0};
  std::size_t k = 0;
  while (k + 1 < count_ && t_s >= segments_[k + 1].t0_s) ++k;
  const Segment& sg = segments_[k];
  const double tau = t_s - sg.t0_s;
  AxisSetpoint out;
  out.accel_rad_s2 = sg.accel0_rad_s2 + tau * sg.jerk_rad_s3;
  out.rate_rad_s = sg.rate0_rad_s + tau * (sg.accel0_rad_s2 + tau * sg.jerk_rad_s3 / 2.0);
  out.angle_rad =
      sg.angle0_rad +
      tau * (sg.rate0_rad_s + tau * (sg.accel0_rad_s2 / 2.0 + tau * sg.jerk_rad_s3 / 6.0));
  return out;
}

SlewParams without_cruise(const SlewParams& p) {
  const SlewProfile full(p);  // validates
  SlewParams out = p;
  const double s = p.total_angle_rad < 0.0 ? -1.0 : 1.0;
  out.total_angle_rad =
      full.peak_rate_rad_s() > 0.0
          ? s * phase_travel(full.peak_rate_rad_s(), p.accel_rad_s2, p.corner_time_s)
          : 0.0;
  return out;
}

SlewParams triangular(const SlewParams& p) noexcept {
  SlewParams out = p;
  out.max_rate_rad_s = std::numeric_limits<double>::infinity();
  return out;
}

SlewParams with_end_angle(const SlewParams& p, double end_angle_rad) noexcept {
  SlewParams out = p;
  out.total_angle_rad = end_angle_rad - p.start_angle_rad;
  return out;
}

SlewParams paper_fig2_slew() {
  SlewParams p;
  p.start_time_s = 10.0;
  p.start_angle_rad = 0.0;
  p.total_angle_rad = 60.0 * kDeg;
  p.max_rate_rad_s = 2.0 * kDeg;
  p.accel_rad_s2 = 0.2 * kDeg;
  p.corner_time_s = 0.0;
  return p;
}

std::array<SlewParams, kDof> paper_section3_command() {
  std::array<SlewParams, kDof> axes{};  // body axes: total 0, held at zero
  const SlewParams z = paper_fig2_slew();
  const SlewParams x = without_cruise(z);
  axes[kAlphaX] = x;
  axes[kBetaX] = x;
  axes[kAlphaZ] = z;
  axes[kBetaZ] = z;
  return axes;
}

CommandGenerator::CommandGenerator(const std::array<SlewParams, kDof>& axes) {
  for (std::size_t i = 0; i < axes.size(); ++i) {
    try {
      axes_[i] = SlewProfile(axes[i]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("command axis " + std::to_string(i) + ": " + e.what());
    }
  }
}

void CommandGenerator::sample(double t_s, GeneralizedSetpoint& out) const noexcept {
  for (int i = 0; i < kDof; ++i) {
    const AxisSetpoint sp = axes_[static_cast<std::size_t>(i)].at(t_s);
    out.q_rad(i) = sp.angle_rad;
    out.qd_rad_s(i) = sp.rate_rad_s;
    out.qdd_rad_s2(i) = sp.accel_rad_s2;
  }
}

GeneralizedSetpoint CommandGenerator::at(double t_s) const noexcept {
  GeneralizedSetpoint out;
  sample(t_s, out);
  return out;
}

const SlewProfile& CommandGenerator::axis(int dof) const noexcept {
  return axes_[static_cast<std::size_t>(std::clamp(dof, 0, kDof - 1))];
}

double CommandGenerator::end_time_s() const noexcept {
  double t = axes_[0].end_time_s();
  for (const SlewProfile& a : axes_) t = std::max(t, a.end_time_s());
  return t;
}

}  // namespace hil::adcs::gou_li
