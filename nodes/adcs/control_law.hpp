#pragma once
/// @file control_law.hpp
/// The flight software's view of one control tick: what it measured (AdcsInput) and what it
/// commands (AdcsOutput), and the interface every control law implements. The node gathers the
/// inputs of tick k (gyro and star tracker of tick k; wheel speeds as last reported by the
/// wheels over CAN) and calls step() once per tick.
///
/// Real-time note: step() must not allocate or block; laws size everything at construction.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string_view>

#include "bus/dds/messages.hpp"

namespace hil::adcs {

struct AdcsInput {
  int64_t t_ns = 0;
  uint64_t tick = 0;
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();  ///< [rad/s] gyro
  bool omega_valid = false;
  Eigen::Quaterniond q_BN = Eigen::Quaterniond::Identity();  ///< star tracker
  bool q_valid = false;
  std::array<double, msg::kMaxWheels> wheel_speed_rad_s{};  ///< [rad/s] relative to the body,
                                                            ///< as last reported (tick k-1)
  /// [N m s] absolute rotor momentum at tick k: the momentum the last report implies
  /// (I (Omega + a . omega) at tick k-1) plus the torque the wheel reported applying since.
  std::array<double, msg::kMaxWheels> wheel_h_Nms{};
  bool wheel_speed_valid = false;  ///< false until every wheel has reported once
  /// Wheels the flight software's FDIR lets the law use (not isolated, device up).
  std::array<bool, msg::kMaxWheels> wheel_available = [] {
    std::array<bool, msg::kMaxWheels> a{};
    a.fill(true);
    return a;
  }();
  /// Joints whose gimbal device the FDIR lets the law drive (not jammed or failed, device up).
  std::array<bool, msg::kMaxJoints> joint_available = [] {
    std::array<bool, msg::kMaxJoints> a{};
    a.fill(true);
    return a;
  }();
  /// Jets the flight software's FDIR lets the law fire (not isolated; their latch open).
  std::array<bool, msg::kMaxThrusters> jet_available = [] {
    std::array<bool, msg::kMaxThrusters> a{};
    a.fill(true);
    return a;
  }();
  std::array<double, msg::kMaxJoints> joint_angle_rad{};
  std::array<double, msg::kMaxJoints> joint_rate_rad_s{};
  bool joints_valid = false;
};

struct AdcsOutput {
  std::array<double, msg::kMaxWheels> wheel_torque_Nm{};   ///< [N m] motor torque on each rotor
  std::array<double, msg::kMaxThrusters> jet_on_time_s{};  ///< [s] from the start of the period
  std::array<double, msg::kMaxJoints> joint_torque_Nm{};   ///< [N m] gimbal motor torques
};

/// What a law needs measured before it can run a tick.
struct LawNeeds {
  bool attitude = false;
  bool wheel_speeds = false;
  bool joints = false;
};

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  ControlLaw() = default;
  ControlLaw(const ControlLaw&) = delete;
  ControlLaw& operator=(const ControlLaw&) = delete;

  [[nodiscard]] virtual LawNeeds needs() const noexcept = 0;
  /// One control tick. `out` comes zeroed.
  virtual void step(const AdcsInput& in, AdcsOutput& out) noexcept = 0;
  /// Current mode, for logs and telemetry ("damping", "align", ...).
  [[nodiscard]] virtual std::string_view mode() const noexcept = 0;
  /// The angle each joint was commanded to at the last step [rad], by joint index, for the
  /// FDIR (gimbal_fdir.hpp). False when the law tracks no joint angles or the step did not run.
  [[nodiscard]] virtual bool joint_command(std::array<double, msg::kMaxJoints>& /*angle_rad*/) const noexcept {
    return false;
  }
};

}  // namespace hil::adcs
