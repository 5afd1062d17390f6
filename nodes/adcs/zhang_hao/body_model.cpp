#include "nodes/adcs/zhang_hao/body_model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>

#include "nodes/adcs/damping_law.hpp"

namespace hil::adcs::zhang_hao {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("zhang_hao::BodyModel: " + field + ": " + what);
}

}  // namespace

BodyModel validate(const BodyModel& model) {
  BodyModel m = model;
  const Eigen::Matrix3d& J = m.J_B_kg_m2;
  if (!J.allFinite()) fail("J_B_kg_m2", "not finite");
  if ((J - J.transpose()).cwiseAbs().maxCoeff() > 1e-9 * J.cwiseAbs().maxCoeff()) {
    fail("J_B_kg_m2", "not symmetric");
  }
  if (!(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(J).eigenvalues().minCoeff() > 0.0)) {
    fail("J_B_kg_m2", "not positive definite");
  }
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    const std::string idx = "[" + std::to_string(i) + "]";
    Eigen::Vector3d& a = m.wheel_axis_B[i];
    const double n = a.norm();
    if (!std::isfinite(n) || n == 0.0) fail("wheel_axis_B" + idx, "zero or not finite");
    a /= n;
    if (std::abs(a.z()) > 1e-9) fail("wheel_axis_B" + idx, "not in the body x-y plane");
    if (!(m.wheel_max_torque_Nm[i] > 0.0) || !std::isfinite(m.wheel_max_torque_Nm[i])) {
      fail("wheel_max_torque_Nm" + idx, "must be finite and > 0");
    }
  }
  if (m.wheel_axis_B[0].cross(m.wheel_axis_B[1]).norm() < 0.1) {
    fail("wheel_axis_B", "the two axes are (nearly) parallel");
  }
  return m;
}

Eigen::Vector3d total_momentum_B(const BodyModel& model, const Eigen::Vector3d& omega_BN_B,
                                 const std::array<double, kWheelCount>& wheel_h_Nms) {
  Eigen::Vector3d H = model.J_B_kg_m2 * omega_BN_B;
  for (std::size_t i = 0; i < kWheelCount; ++i) H += wheel_h_Nms[i] * model.wheel_axis_B[i];
  return H;
}

std::array<double, kWheelCount> rate_tracking_torque(const BodyModel& model,
                                                     double gain_Nms_per_rad,
                                                     const Eigen::Vector3d& omega_BN_B,
                                                     const Eigen::Vector3d& omega_cmd_B) noexcept {
  std::array<DampingWheel, kWheelCount> wheels{};
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    wheels[i] = {model.wheel_axis_B[i], gain_Nms_per_rad, model.wheel_max_torque_Nm[i]};
  }
  std::array<double, kWheelCount> tau{};
  two_wheel_damping(omega_BN_B - omega_cmd_B, wheels, tau);
  return tau;
}

Eigen::Vector3d wheel_rate_plane_normal_B(const BodyModel& model) noexcept {
  return (model.J_B_kg_m2 * Eigen::Vector3d::UnitZ()).normalized();
}

}  // namespace hil::adcs::zhang_hao
