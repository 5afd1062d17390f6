#pragma once
/// @file slew_profile.hpp
/// Command generator for the tracking signal of Fig. 2 of Gou & Li (seed 000): a slew that
/// accelerates, holds a constant rate and decelerates (a trapezoidal rate profile), evaluated
/// in exact piecewise closed form (angle, rate and acceleration at any time t).
///
/// Shape (one axis, D = |total_angle|, s = sign(total_angle), a = accel, v = peak rate):
///   t < t0                hold start angle, zero rate
///   accelerate            rate rises from 0 to s v at s a           (duration v/a)
///   cruise                constant rate s v                         (duration (D - v^2/a)/v)
///   decelerate            rate falls to 0 at -s a                   (duration v/a)
///   t >= t_end            hold start + total, zero rate
/// If D < max_rate^2 / accel the cruise vanishes and the profile is triangular with peak rate
/// v = sqrt(a D) (the angle, not the rate limit, decides). max_rate = +inf asks for the
/// triangular shape directly.
///
/// Optional jerk-limited corners (corner_time_s = t_j > 0): each acceleration step becomes a
/// linear ramp of duration t_j (jerk a / t_j), the classical seven-segment "S-curve"; the rate
/// is then C1 and the acceleration continuous. The peak acceleration, the rate limit and the
/// total angle are kept; each accelerate or decelerate phase lasts v/a + t_j, so the slew
/// takes t_j longer than the sharp trapezoid of the same v. When the angle is too short for
/// the acceleration to reach a, the ramps meet and the peak acceleration is lower.
/// corner_time_s = 0 (the default) is the sharp trapezoid of the paper.
///
/// Variants used by the paper's scenario (section 3): both Z antenna axes follow Fig. 2; the X
/// antenna follows "Fig. 2 with the constant-rate segment removed" (without_cruise(): the same
/// accelerate and decelerate phases joined at the peak rate, so the X slew is shorter in angle
/// and time). triangular() gives the other reading: the same end angle, no cruise, a higher
/// peak rate. The paper prints no amplitude or duration for Fig. 2; paper_fig2_slew() chooses
/// 60 deg at 2 deg/s and 0.2 deg/s^2 starting at t = 10 s (see README.md).
///
/// Errors: the SlewProfile constructor and without_cruise() throw std::invalid_argument
/// naming the field for a non-finite value, accel <= 0, max_rate <= 0 or corner_time < 0.
/// Real-time note: at() and CommandGenerator::sample() are noexcept, allocate nothing and read
/// no clock (time is the argument).

#include <array>
#include <cstddef>

#include "nodes/adcs/gou_li/three_body_model.hpp"

namespace hil::adcs::gou_li {

/// One axis slew.
struct SlewParams {
  double start_time_s = 0.0;     ///< [s] t0, start of the acceleration
  double start_angle_rad = 0.0;  ///< [rad] angle held before t0
  double total_angle_rad = 0.0;  ///< [rad] signed travel (end angle = start + total)
  double max_rate_rad_s = 1.0;   ///< [rad/s] > 0, cruise rate; +inf: triangular
  double accel_rad_s2 = 1.0;     ///< [rad/s^2] > 0, finite
  double corner_time_s = 0.0;    ///< [s] >= 0, jerk ramp at each corner; 0: sharp trapezoid
};

/// Angle, rate and acceleration of one axis at one instant.
struct AxisSetpoint {
  double angle_rad = 0.0;     ///< [rad]
  double rate_rad_s = 0.0;    ///< [rad/s]
  double accel_rad_s2 = 0.0;  ///< [rad/s^2]
};

/// The profile of one axis, precomputed as at most seven constant-jerk segments.
class SlewProfile {
 public:
  static constexpr std::size_t kMaxSegments = 7;

  /// Holds angle 0 forever.
  SlewProfile() noexcept = default;
  /// Precomputes the segments. Throws std::invalid_argument (see the file comment).
  explicit SlewProfile(const SlewParams& params);

  /// Closed-form setpoint at time t_s [s]; before the start and after the end the angle is
  /// held with zero rate and acceleration. Segments are closed on the left. A NaN time gives
  /// NaN setpoints (PidFeedforwardLaw then reports kNonFiniteInput and outputs zero torque).
  [[nodiscard]] AxisSetpoint at(double t_s) const noexcept;

  [[nodiscard]] const SlewParams& params() const noexcept { return params_; }
  [[nodiscard]] double end_time_s() const noexcept { return end_time_s_; }        ///< [s]
  [[nodiscard]] double end_angle_rad() const noexcept { return end_angle_rad_; }  ///< [rad]
  [[nodiscard]] double peak_rate_rad_s() const noexcept { return peak_rate_; }    ///< [rad/s] >= 0
  /// [rad/s^2] >= 0; equals accel unless jerk-limited corners meet.
  [[nodiscard]] double peak_accel_rad_s2() const noexcept { return peak_accel_; }
  /// [s] duration of the accelerate phase (the decelerate phase is as long).
  [[nodiscard]] double accel_phase_s() const noexcept { return accel_phase_s_; }
  [[nodiscard]] double cruise_s() const noexcept { return cruise_s_; }  ///< [s] cruise duration

  /// Number of non-empty segments (0 for a zero-angle slew) and their start times [s]; the
  /// profile is a cubic polynomial in t between consecutive boundaries.
  [[nodiscard]] std::size_t segment_count() const noexcept { return count_; }
  [[nodiscard]] double segment_start_s(std::size_t i) const noexcept;

 private:
  struct Segment {
    double t0_s = 0.0;
    double angle0_rad = 0.0;
    double rate0_rad_s = 0.0;
    double accel0_rad_s2 = 0.0;
    double jerk_rad_s3 = 0.0;
  };

  SlewParams params_{};
  std::array<Segment, kMaxSegments> segments_{};
  std::size_t count_ = 0;
  double end_time_s_ = 0.0;
  double end_angle_rad_ = 0.0;
  double peak_rate_ = 0.0;
  double peak_accel_ = 0.0;
  double accel_phase_s_ = 0.0;
  double cruise_s_ = 0.0;
};

/// The paper's X antenna variant: the same accelerate and decelerate phases as `p` with the
/// cruise removed (total angle reduced to the acceleration-phase travel, same peak rate).
[[nodiscard]] SlewParams without_cruise(const SlewParams& p);
/// The same start, end angle and acceleration as `p` with no rate limit: triangular.
[[nodiscard]] SlewParams triangular(const SlewParams& p) noexcept;
/// `p` re-aimed at an absolute end angle [rad].
[[nodiscard]] SlewParams with_end_angle(const SlewParams& p, double end_angle_rad) noexcept;

/// The Fig. 2 slew chosen for the testbed (the paper gives no numbers): t0 = 10 s, start 0,
/// 60 deg at 2 deg/s with 0.2 deg/s^2 (10 s accelerate, 20 s cruise, 10 s decelerate, end at
/// t = 50 s), sharp corners.
[[nodiscard]] SlewParams paper_fig2_slew();

/// Commanded angles, rates and accelerations of all 7 degrees of freedom (order of Dof).
struct GeneralizedSetpoint {
  Vector7d q_rad = Vector7d::Zero();       ///< [rad]
  Vector7d qd_rad_s = Vector7d::Zero();    ///< [rad/s]
  Vector7d qdd_rad_s2 = Vector7d::Zero();  ///< [rad/s^2]
};

/// Seven independent axis profiles sampled together.
class CommandGenerator {
 public:
  /// Throws std::invalid_argument (from SlewProfile) naming the axis index.
  explicit CommandGenerator(const std::array<SlewParams, kDof>& axes);

  /// Fills out with every axis at time t_s [s]. noexcept, no allocation.
  void sample(double t_s, GeneralizedSetpoint& out) const noexcept;
  [[nodiscard]] GeneralizedSetpoint at(double t_s) const noexcept;

  [[nodiscard]] const SlewProfile& axis(int dof) const noexcept;
  /// [s] the latest end time over all axes.
  [[nodiscard]] double end_time_s() const noexcept;

 private:
  std::array<SlewProfile, kDof> axes_{};
};

/// Section 3 scenario: the body holds zero attitude (three constant-zero axes), both Z antenna
/// axes follow paper_fig2_slew(), both X antenna axes follow without_cruise(paper_fig2_slew()).
[[nodiscard]] std::array<SlewParams, kDof> paper_section3_command();

}  // namespace hil::adcs::gou_li
