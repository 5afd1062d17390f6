#pragma once
/// @file maneuver.hpp
/// Full three-axis maneuver of a zero-momentum spacecraft with two x-y wheels, seed 001
/// (Zhang & Hao) section 2, eqs. (27)-(31): two successive rotations about axes the wheels can
/// drive. First the body axis whose turn is smaller is carried onto its target direction by a
/// rotation about an in-plane axis (eq. 28 for x, eq. 30 for y); then the body turns about
/// that (now aligned, in-plane) axis until the other axis is on target.
///
/// Notation: q_err = q_BN^-1 (x) q_target_BN is the turn from the present to the target body
/// frame, in present body axes; e_xf = q_err e_x and e_yf = q_err e_y are the target
/// directions of the body axes seen from the body (eq. 27: C_x = e_x x e_xf, C_y = e_y x e_yf).
///
/// The plane. With zero total momentum the wheels produce body rates omega = -J^-1 sum h_i e_i,
/// i.e. rates in the plane perpendicular to n = J e_z / |J e_z| (body_model.hpp). n = e_z
/// without x-z, y-z products of inertia, and then everything below is the paper's xoy plane.
/// With products the plan uses n (0.83 deg from e_z for the test spacecraft): rotations
/// about axes perpendicular to n are exactly what the wheels can do, and the two body
/// directions aligned are a = e_x (or e_y) projected into that plane and its in-plane
/// companion (n x a for x first, a x n for y first). The target attitude is reached when both
/// are on target, whatever n.
///
/// Execution, one stage at a time (the axis choice is latched for the whole plan):
///  - first_rotation about the plan's fixed body axis q (in-plane): rate along q from the
///    remaining signed angle theta about q, rate(theta) = min(w_max, sqrt(2 alpha |theta|),
///    k |theta|) sign(theta); plus a cross-track term along n x q, k_c c (b . n) with
///    c = b . q - a . q, which keeps the target direction b on the circle about q that
///    passes through a (it decays as dc/dt = -k_c (b . n)^2 c, effective mid-turn).
///    Ends when angle(a, b) <= stage_angle and |omega| <= stage_rate.
///  - second_rotation about the body axis a: rate from the signed angle phi about a between
///    the companion and its target, plus -k_h (b . n) along n x a to hold a on target (rolling
///    about a mixes a's in-plane error into the out-of-plane one, so both are removed).
///    Ends when |phi| <= stage_angle and |omega| <= stage_rate.
///  - hold: rate command k_h delta projected on the plane, delta the rotation vector of q_err
///    (the component along n cannot be commanded). done when |delta| <= done_angle and
///    |omega| <= done_rate.
/// Chatter-avoiding switching rule. The paper reports the rotation axis switching between x
/// and y near the target. Here the x/y choice is made once per plan and kept until that plan's
/// hold stage; a new plan is made only (i) from hold when |delta| > replan_angle, which is
/// larger than done_angle (hysteresis), or (ii) at the end of the first rotation if the
/// remaining angle about q is spent but a is still off target (off the circle), and at most
/// max_replans times per start(). Near +-pi the remaining angle keeps the sign already being
/// flown (latch), so a half turn never reverses on rounding.
///
/// Real-time note: step() and start() allocate nothing, do not block, do not throw. The
/// constructor validates and may throw std::invalid_argument.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "nodes/adcs/zhang_hao/body_model.hpp"
#include "nodes/adcs/zhang_hao/in_plane_rotation.hpp"

namespace hil::adcs::zhang_hao {

enum class BodyAxis : std::uint8_t { x, y };
enum class ManeuverStage : std::uint8_t { idle, first_rotation, second_rotation, hold };

/// The two rotations of eqs. (27)-(31).
struct TwoRotationPlan {
  Eigen::Vector3d C_x_B = Eigen::Vector3d::Zero();  ///< eq. (27) e_x x e_xf
  Eigen::Vector3d C_y_B = Eigen::Vector3d::Zero();  ///< eq. (27) e_y x e_yf
  InPlaneRotation x_rotation;         ///< eq. (28): carries (projected) e_x onto its target
  InPlaneRotation y_rotation;         ///< eq. (30): carries (projected) e_y onto its target
  BodyAxis first_axis = BodyAxis::x;  ///< the smaller of the two turns (x on a tie)
  InPlaneRotation first;              ///< x_rotation or y_rotation
  Eigen::Vector3d first_body_axis_B = Eigen::Vector3d::UnitX();  ///< a (unit, in-plane)
  double second_angle_rad = 0.0;  ///< [rad] signed turn about a after the first, in (-pi, pi]
  double total_angle_rad = 0.0;   ///< [rad] first.angle + |second|
};

/// Eqs. (27)-(31) for the present and target attitudes; plane normal n_B (unit) defaults to
/// the body z axis (use wheel_rate_plane_normal_B() for a body with products of inertia).
[[nodiscard]] TwoRotationPlan plan_two_rotations(
    const Eigen::Quaterniond& q_BN, const Eigen::Quaterniond& q_target_BN,
    const Eigen::Vector3d& n_B = Eigen::Vector3d::UnitZ()) noexcept;

/// [rad] Angle of the rotation between two attitudes, in [0, pi].
[[nodiscard]] double attitude_error_rad(const Eigen::Quaterniond& q_BN,
                                        const Eigen::Quaterniond& q_target_BN) noexcept;

struct ManeuverParams {
  double max_rate_rad_s = 0.01745;      ///< [rad/s] w_max, rate limit (1 deg/s)
  double max_accel_rad_s2 = 2e-4;       ///< [rad/s^2] alpha of the braking profile
  double angle_gain_per_s = 0.05;       ///< [1/s] k, linear end of the profile
  double cross_track_gain_per_s = 0.1;  ///< [1/s] k_c
  double hold_gain_per_s = 0.05;        ///< [1/s] k_h
  double rate_gain_Nms_per_rad = 60.0;  ///< [N m s/rad] wheel rate-loop gain
  double stage_angle_rad = 0.00873;     ///< [rad] end of a rotation (0.5 deg)
  double stage_rate_rad_s = 8.73e-4;    ///< [rad/s] end of a rotation (0.05 deg/s)
  double done_angle_rad = 0.00873;      ///< [rad] done (0.5 deg)
  double done_rate_rad_s = 8.73e-4;     ///< [rad/s] done (0.05 deg/s)
  double replan_angle_rad = 0.01745;    ///< [rad] hold replans above it (1 deg), > done
  double wrap_hysteresis_rad = 0.0873;  ///< [rad] direction latch band at +-pi (5 deg)
  int max_replans = 3;                  ///< new plans allowed per start()
  bool use_wheel_rate_plane = true;     ///< plane normal J e_z (true) or e_z (false)
};

struct ManeuverOutput {
  std::array<double, kWheelCount> wheel_torque_Nm{};      ///< [N m]
  Eigen::Vector3d omega_cmd_B = Eigen::Vector3d::Zero();  ///< [rad/s]
  ManeuverStage stage = ManeuverStage::idle;
  BodyAxis first_axis = BodyAxis::x;  ///< of the plan being flown
  double attitude_error_rad = 0.0;    ///< [rad] angle of q_err
  double stage_remaining_rad = 0.0;   ///< [rad] signed angle left in the current rotation
  bool done = false;                  ///< hold reached and within done_angle / done_rate
};

class TwoAxisManeuver {
 public:
  /// Throws std::invalid_argument naming the field for a bad model or a non-positive gain,
  /// rate, angle or band, replan_angle <= done_angle or max_replans < 0.
  TwoAxisManeuver(const BodyModel& model, const ManeuverParams& params);

  /// Plans eqs. (27)-(31) from q_BN to q_target_BN and begins the first rotation.
  void start(const Eigen::Quaterniond& q_BN, const Eigen::Quaterniond& q_target_BN) noexcept;
  /// Back to idle (rate hold).
  void stop() noexcept { stage_ = ManeuverStage::idle; }

  /// One control tick with the estimated body rate and attitude.
  [[nodiscard]] ManeuverOutput step(const Eigen::Vector3d& omega_BN_B,
                                    const Eigen::Quaterniond& q_BN) noexcept;

  [[nodiscard]] ManeuverStage stage() const noexcept { return stage_; }
  [[nodiscard]] const TwoRotationPlan& plan() const noexcept { return plan_; }
  [[nodiscard]] int replans() const noexcept { return replans_; }
  [[nodiscard]] const Eigen::Vector3d& plane_normal_B() const noexcept { return n_B_; }
  [[nodiscard]] const ManeuverParams& params() const noexcept { return params_; }

 private:
  void replan(const Eigen::Quaterniond& q_BN) noexcept;
  [[nodiscard]] double slew_rate(double angle_rad) const noexcept;
  [[nodiscard]] double latched(double angle_rad) noexcept;

  BodyModel model_;
  ManeuverParams params_;
  Eigen::Vector3d n_B_;
  Eigen::Quaterniond q_target_BN_ = Eigen::Quaterniond::Identity();
  TwoRotationPlan plan_;
  ManeuverStage stage_ = ManeuverStage::idle;
  int replans_ = 0;
  std::int8_t direction_ = 0;  // sign latched for the rotation being flown
};

}  // namespace hil::adcs::zhang_hao
