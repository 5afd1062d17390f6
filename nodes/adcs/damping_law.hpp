#pragma once
/// @file damping_law.hpp
/// Two-wheel rate damping, eq. (16) of Zhang & Hao (seed 001):
///   dh_i/dt = d_i (omega . e_i),  d_i > 0,
/// i.e. each wheel's motor torque is proportional to the body rate along its axis, so the
/// wheels absorb the body's momentum. With wheels on x and y only, the energy function of eq.
/// (20) still decays; the rest state is globally stable and the spin about z (wheels at rest)
/// is a singular, unstable equilibrium. The torque is clipped to each wheel's limit.
///
/// Real-time note: pure, no allocation.

#include <Eigen/Core>
#include <cstddef>
#include <span>

namespace hil::adcs {

struct DampingWheel {
  Eigen::Vector3d axis_B{1.0, 0.0, 0.0};  ///< unit spin axis e_i, body frame
  double gain_Nms_per_rad = 0.0;          ///< [N m s/rad] d_i > 0
  double max_torque_Nm = 0.0;             ///< [N m] command clip, > 0
};

/// Fills torque_Nm[i] = clip(d_i (omega_BN_B . e_i), +-max_i) for each wheel.
/// torque_Nm.size() must equal wheels.size().
void two_wheel_damping(const Eigen::Vector3d& omega_BN_B, std::span<const DampingWheel> wheels,
                       std::span<double> torque_Nm) noexcept;

}  // namespace hil::adcs
