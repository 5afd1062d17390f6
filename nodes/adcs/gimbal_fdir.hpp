#pragma once
/// @file gimbal_fdir.hpp
/// Fault detection of the antenna gimbals, in the flight software: the angle residual of each
/// joint, commanded against measured, by two measurements.
///
/// The law tracks a commanded angle per joint (seed 000: the Fig. 2 slews, or the angle an
/// antenna is held at) on the antenna encoders the sensors node reads (EncoderSample, the
/// independent measurement); the gimbal drive reports its own encoder over CAN
/// (GimbalTelemetry, the device's measurement). For tick k:
///     r_dev = theta_cmd(k) - theta_device(k),   r_ind = theta_cmd(k) - theta_sensor(k).
/// A healthy axis under PID + feedforward keeps both near the encoders' resolution (0.0011 deg
/// at most in the shipped tracking run, mid-slew); a symptom is |r_dev| > threshold (0.25 deg),
/// and `persistence` consecutive symptoms are a verdict, once per episode:
/// - not_following: the independent residual is a symptom over the same ticks too: the joint
///   does not follow its command (a jammed axis; its drive's EMCY usually says so first);
/// - encoder_disagrees: the antenna follows (r_ind small) but the drive's encoder does not
///   (a frozen reading, gimbal_encoder_glitch, which the drive cannot tell: no EMCY comes).
/// An axis whose command stands still shows neither (nothing to tell apart). A gap in the
/// reports (stale telemetry, a silent device, a tick the law did not command: a blinded star
/// tracker) starts the count again, after `settle_ticks` reports in which nothing is judged:
/// a joint left uncommanded lags its command when the law takes over again, and catches up.
///
/// Real-time note: fixed-size state; no allocation, no exceptions after construction.

#include <array>
#include <cstddef>
#include <cstdint>

#include "bus/dds/messages.hpp"

namespace hil::adcs {

struct GimbalFdirParams {
  std::size_t joints = 0;
  double threshold_rad = 0.25 * 3.14159265358979323846 / 180.0;  ///< [rad] |r| above this is a symptom
  int persistence = 3;  ///< consecutive symptoms before a verdict, >= 1
  int settle_ticks = 100;  ///< reports not judged after a gap (the flight software: 2 s)
};

enum class GimbalVerdict : uint8_t { none, not_following, encoder_disagrees };

class GimbalFdir {
 public:
  explicit GimbalFdir(const GimbalFdirParams& p) noexcept : p_(p) { last_tick_.fill(-2); }  // the first report is a gap

  /// The residuals of joint `j` at `tick` [rad]. A verdict once per episode (see the file
  /// comment); the episode ends when |r_dev| falls back below the threshold.
  GimbalVerdict report(std::size_t j, int64_t tick, double r_device, double r_independent) noexcept {
    if (j >= p_.joints || j >= msg::kMaxJoints) return GimbalVerdict::none;
    if (tick != last_tick_[j] + 1) {  // a gap: the count starts again, once the joint has settled
      run_[j] = ind_run_[j] = 0;
      settle_[j] = p_.settle_ticks;
    }
    last_tick_[j] = tick;
    if (settle_[j] > 0) {
      --settle_[j];
      return GimbalVerdict::none;
    }
    if (!symptom(r_device)) {
      run_[j] = ind_run_[j] = 0;
      reported_[j] = false;
      return GimbalVerdict::none;
    }
    ++symptoms_;
    ind_run_[j] = symptom(r_independent) ? ind_run_[j] + 1 : 0;
    if (++run_[j] < p_.persistence || reported_[j]) return GimbalVerdict::none;
    reported_[j] = true;
    return ind_run_[j] >= p_.persistence ? GimbalVerdict::not_following : GimbalVerdict::encoder_disagrees;
  }
  [[nodiscard]] uint64_t symptoms() const noexcept { return symptoms_; }
  [[nodiscard]] const GimbalFdirParams& params() const noexcept { return p_; }

 private:
  [[nodiscard]] bool symptom(double r) const noexcept {
    const double a = r < 0 ? -r : r;
    return a > p_.threshold_rad;  // NaN is no symptom
  }
  GimbalFdirParams p_;
  std::array<int64_t, msg::kMaxJoints> last_tick_{};
  std::array<int, msg::kMaxJoints> run_{}, ind_run_{}, settle_{};
  std::array<bool, msg::kMaxJoints> reported_{};
  uint64_t symptoms_ = 0;
};

}  // namespace hil::adcs
