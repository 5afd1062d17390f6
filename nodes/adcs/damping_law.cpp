#include "nodes/adcs/damping_law.hpp"

#include <algorithm>

namespace hil::adcs {

void two_wheel_damping(const Eigen::Vector3d& omega_BN_B, std::span<const DampingWheel> wheels,
                       std::span<double> torque_Nm) noexcept {
  const std::size_t n = std::min(wheels.size(), torque_Nm.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto& w = wheels[i];
    const double tau = w.gain_Nms_per_rad * omega_BN_B.dot(w.axis_B);
    torque_Nm[i] = std::clamp(tau, -w.max_torque_Nm, w.max_torque_Nm);
  }
}

}  // namespace hil::adcs
