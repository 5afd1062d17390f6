#pragma once
/// @file spacecraft.hpp
/// The constant spacecraft model loaded from config/spacecraft/*.yaml: a rigid central body
/// carrying reaction-wheel rotors. (Model apart from state: nothing here changes during a run.)

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "bus/dds/messages.hpp"

namespace hil::config {

/// One reaction-wheel rotor, symmetric about its spin axis.
struct WheelSpec {
  std::string name;                      ///< unique within the spacecraft, e.g. "rw_x"
  Eigen::Vector3d axis_B{1.0, 0.0, 0.0};  ///< unit spin axis in the body frame
  double inertia_kg_m2 = 0.0;            ///< [kg m^2] rotor inertia about its spin axis, > 0
  double max_torque_Nm = 0.0;            ///< [N m] motor torque limit, > 0
  double max_speed_rad_s = 0.0;          ///< [rad/s] rotor speed limit (relative to body), > 0
};

/// Rigid body with rotors (a gyrostat).
struct SpacecraftModel {
  std::string name;
  std::filesystem::path file;      ///< where it was loaded from
  double mass_kg = 0.0;            ///< [kg] total mass
  Eigen::Matrix3d inertia_B_kg_m2 = Eigen::Matrix3d::Identity();  ///< [kg m^2] total inertia about
                                   ///< the centre of mass, rotors included, body axes
  std::vector<WheelSpec> wheels;   ///< at most msg::kMaxWheels

  /// Index of the wheel with this name, or -1.
  [[nodiscard]] int wheel_index(const std::string& wheel_name) const;
};

/// Loads and validates a spacecraft file. Throws ConfigError naming file, line and key for a
/// missing key, a wrong type, a non-symmetric or non-positive-definite inertia, a zero axis, a
/// non-positive rotor parameter, duplicate wheel names or more than msg::kMaxWheels wheels.
SpacecraftModel load_spacecraft(const std::filesystem::path& file);

}  // namespace hil::config
