#pragma once
/// @file body_model.hpp
/// What the seed-001 (Zhang & Hao) flight software knows about its spacecraft: the body inertia
/// and the two coplanar reaction wheels, plus the total-momentum estimate and the wheel-rate
/// loop that every wheel law of this folder ends in.
///
/// Frames and signs (README "Names and units"): body frame B, inertial frame N, q_BN Hamilton
/// and scalar first with v_N = R(q_BN) v_B, omega_BN_B the body rate in B. A positive wheel
/// torque tau_i spins rotor i up along its axis e_i and pushes the body by -tau_i e_i.
///
/// Total angular momentum, body frame:
///   H_B = J omega_BN_B + sum_i h_i e_i
/// where h_i is rotor i's ABSOLUTE axial momentum I_i (e_i . omega + Omega_i) and J is the
/// inertia with the rotors' axial inertia taken out (J_total - sum_i I_i e_i e_i^T; what the
/// plant calls J_hat). This pairing is exact; J_total with the rotor momentum relative to the
/// body would be equally exact.
///
/// The paper's configuration is assumed and checked: both wheel axes lie in the body x-y plane
/// (the paper's "xoy plane") and are not parallel. Every rotation these laws command is about
/// an axis the wheels can drive.
///
/// Real-time note: everything here is pure, allocates nothing and does not block, except
/// validate() which may throw and is meant for set-up.

#include <Eigen/Core>
#include <array>
#include <cstddef>

namespace hil::adcs::zhang_hao {

inline constexpr std::size_t kWheelCount = 2;

/// Constant model of the spacecraft as the controller sees it.
struct BodyModel {
  /// [kg m^2] body inertia about the centre of mass, rotors' axial inertia removed (see above),
  /// body axes; symmetric positive definite.
  Eigen::Matrix3d J_B_kg_m2 = Eigen::Matrix3d::Identity();
  /// Unit spin axes e_1, e_2 in the body x-y plane (the paper puts them on x and y).
  std::array<Eigen::Vector3d, kWheelCount> wheel_axis_B{Eigen::Vector3d::UnitX(),
                                                        Eigen::Vector3d::UnitY()};
  /// [N m] motor torque limit of each wheel, > 0. Every command is clipped to it.
  std::array<double, kWheelCount> wheel_max_torque_Nm{0.1, 0.1};
};

/// Checks a model and returns it with unit wheel axes. Throws std::invalid_argument whose text
/// names the offending field (`J_B_kg_m2`, `wheel_axis_B[i]`, `wheel_max_torque_Nm[i]`) for a
/// non-finite, non-symmetric or non-positive-definite inertia, a zero or non-finite axis, an
/// axis out of the body x-y plane (|z| > 1e-9 after normalising), parallel axes (sine of the
/// angle between them < 0.1) or a non-positive torque limit.
[[nodiscard]] BodyModel validate(const BodyModel& model);

/// [N m s] H_B = J omega + sum_i h_i e_i.
[[nodiscard]] Eigen::Vector3d total_momentum_B(const BodyModel& model,
                                               const Eigen::Vector3d& omega_BN_B,
                                               const std::array<double, kWheelCount>& wheel_h_Nms);

/// Wheel-rate loop shared by the alignment and maneuver laws: eq. (16)'s damping law applied
/// to the rate error, tau_i = clip(k (omega - omega_cmd) . e_i, +-max_i), through
/// hil::adcs::two_wheel_damping. k [N m s/rad] > 0. With omega_cmd = 0 it is eq. (16) itself.
/// Only the components of omega_cmd along the wheel axes matter: the rate about the body z
/// axis follows from the momentum (it is not commanded).
[[nodiscard]] std::array<double, kWheelCount> rate_tracking_torque(
    const BodyModel& model, double gain_Nms_per_rad, const Eigen::Vector3d& omega_BN_B,
    const Eigen::Vector3d& omega_cmd_B) noexcept;

/// Normal of the plane of body rates the wheels can produce when the total momentum is zero:
/// omega = -J^-1 sum h_i e_i lies in the plane perpendicular to J e_z (unit, z > 0). It is e_z
/// when J has no x-z or y-z products of inertia; the paper's "xoy plane" is this plane.
[[nodiscard]] Eigen::Vector3d wheel_rate_plane_normal_B(const BodyModel& model) noexcept;

}  // namespace hil::adcs::zhang_hao
