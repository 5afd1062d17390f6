#pragma once
/// @file gyrostat.hpp
/// Exact rotational dynamics of a rigid body carrying symmetric rotors (reaction wheels): a
/// gyrostat. Model apart from state: GyrostatModel is built once from the spacecraft config,
/// GyrostatState is what evolves, and step() is a pure function of (model, state, input, dt)
/// that replays bit for bit.
///
/// Equations (body frame B, inertial frame N, rotor i with unit axis a_i and axial inertia I_i,
/// h_i its absolute axial momentum I_i (a_i . omega + Omega_i), Omega_i its speed relative to B):
///   J_hat = J - sum_i I_i a_i a_i^T                (J: total inertia, rotors included)
///   H_B   = J_hat omega + sum_i h_i a_i             (total angular momentum, body frame)
///   J_hat domega/dt = -omega x H_B - sum_i tau_i a_i + tau_ext_B
///   dh_i/dt = tau_i                                   (motor torque on rotor i)
///   dq_BN/dt = 1/2 q_BN (x) (0, omega)               (Hamilton product; v_N = R(q_BN) v_B)
/// No small-angle or slow-motion simplification. With tau_ext = 0 the inertial momentum
/// H_N = R(q_BN) H_B is conserved whatever the motor torques are (they are internal).
///
/// Real-time note: step() allocates nothing and does not block.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>

#include "bus/dds/messages.hpp"
#include "nodes/common/spacecraft.hpp"

namespace hil::dynamics {

inline constexpr std::size_t kMaxWheels = msg::kMaxWheels;

/// Constant model, derived once from the spacecraft configuration.
struct GyrostatModel {
  Eigen::Matrix3d J_hat;      ///< [kg m^2] inertia with rotor axial inertias removed
  Eigen::Matrix3d J_hat_inv;  ///< inverse of J_hat
  std::size_t wheel_count = 0;
  std::array<Eigen::Vector3d, kMaxWheels> axis_B{};     ///< unit spin axes
  std::array<double, kMaxWheels> rotor_inertia{};       ///< [kg m^2] axial
};

/// Builds the model. Throws std::invalid_argument if J_hat is not positive definite.
GyrostatModel make_model(const config::SpacecraftModel& sc);

struct GyrostatState {
  Eigen::Quaterniond q_BN = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();  ///< [rad/s]
  std::array<double, kMaxWheels> h{};                    ///< [N m s] absolute rotor momentum
};

struct GyrostatInput {
  std::array<double, kMaxWheels> wheel_torque_Nm{};  ///< [N m] motor torque on each rotor
  Eigen::Vector3d tau_ext_B = Eigen::Vector3d::Zero();  ///< [N m] external torque, body frame
};

/// One fixed RK4 step of length dt [s]; the quaternion is renormalised afterwards.
void step(const GyrostatModel& model, GyrostatState& state, const GyrostatInput& input, double dt);

/// [N m s] total angular momentum in body and inertial frames.
[[nodiscard]] Eigen::Vector3d momentum_B(const GyrostatModel& model, const GyrostatState& state);
[[nodiscard]] Eigen::Vector3d momentum_N(const GyrostatModel& model, const GyrostatState& state);
/// [N m s] the part of momentum_B carried by the body alone: J_hat omega + sum I_i a_i (a_i.omega)
/// i.e. with the rotors locked to the body (Omega_i = 0).
[[nodiscard]] Eigen::Vector3d body_momentum_B(const GyrostatModel& model,
                                              const GyrostatState& state);
/// [J] rotational kinetic energy.
[[nodiscard]] double kinetic_energy(const GyrostatModel& model, const GyrostatState& state);
/// [rad/s] rotor i's speed relative to the body.
[[nodiscard]] double wheel_speed(const GyrostatModel& model, const GyrostatState& state,
                                 std::size_t i);
/// Absolute rotor momentum that gives relative speed `speed` at body rate omega.
[[nodiscard]] double wheel_momentum_for_speed(const GyrostatModel& model,
                                              const Eigen::Vector3d& omega, std::size_t i,
                                              double speed);

}  // namespace hil::dynamics
