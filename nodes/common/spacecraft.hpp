#pragma once
/// @file spacecraft.hpp
/// The constant spacecraft model loaded from config/spacecraft/*.yaml: a rigid central body
/// carrying reaction-wheel rotors and thrusters, and optionally a tree of rigid appendages
/// (antennas, booms) on revolute joints (gimbals). (Model apart from state: nothing here
/// changes during a run.)
///
/// Frames and points:
///   B  the central body frame, origin O (a fixed reference point of the body; it need not be
///      a centre of mass). Every `_B` quantity is in B components, positions relative to O.
///   M  an appendage's mount frame: fixed in its parent's frame P, origin at the joint origin
///      (mount_m), axes dcm_PM (v_P = dcm_PM v_M).
///   A  an appendage's own frame, reached from M by its joints in order: joint k turns the
///      frame by +angle_k (right-handed) about its axis, the axis having the same components
///      in the frame before and after that joint. All joints of one appendage pass through the
///      joint origin; the frames between them are massless. At zero angles A = M.
///      With joints [{axis: y}, {axis: x}]: dcm_MA = R_y(q_0) R_x(q_1) (active rotations),
///      the "2(beta) then 1(alpha)" sequence of seed 000.
///
/// YAML schema (units in the key names; `notes` is allowed everywhere and ignored):
///   name, description
///   body:       {mass_kg, inertia_kg_m2 (3 rows or a diagonal; about the body's centre of
///                mass, rotors included), com_B_m (optional, default 0)}
///   wheels:     [{name, axis_B, inertia_kg_m2, max_torque_Nm, max_speed_rad_s}]
///   thrusters:  [{name, thrust_N, min_on_time_s (opt, 0), isp_s (opt, unknown),
///                 either position_B_m + direction_B (one nozzle)
///                 or     torque_direction_B + arm_m (a balanced pair: a pure couple)}]
///   appendages: [{name, parent (body | appendage name), mount_m, mount_dcm_PM (opt, I),
///                 joints: [{name, axis (x|y|z|-x|-y|-z or 3 numbers), min_rad, max_rad,
///                           max_torque_Nm (all three optional)}]  (1 to 3 joints,
///                           consecutive axes not parallel),
///                 mass_kg, com_m, inertia_kg_m2}]

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "bus/dds/messages.hpp"

namespace hil::config {

/// Thrusters per spacecraft: what the bus carries (msg::kMaxThrusters).
inline constexpr std::size_t kMaxThrusters = msg::kMaxThrusters;
/// Revolute joints per spacecraft, all appendages together (msg::kMaxJoints).
inline constexpr std::size_t kMaxJoints = msg::kMaxJoints;

/// One reaction-wheel rotor, symmetric about its spin axis.
struct WheelSpec {
  std::string name;                       ///< unique within the spacecraft, e.g. "rw_x"
  Eigen::Vector3d axis_B{1.0, 0.0, 0.0};  ///< unit spin axis in the body frame
  double inertia_kg_m2 = 0.0;             ///< [kg m^2] rotor inertia about its spin axis, > 0
  double max_torque_Nm = 0.0;             ///< [N m] motor torque limit, > 0
  double max_speed_rad_s = 0.0;           ///< [rad/s] rotor speed limit (relative to body), > 0
};

/// One thruster on the central body. Either a single nozzle, whose force acts along
/// direction_B through position_B_m (its torque about the system centre of mass c is
/// (position_B_m - c) x F, so it changes as appendages move), or a balanced pair of nozzles
/// fired together (kCouple): no net force, a pure torque thrust_N * arm_m along
/// torque_direction_B wherever the centre of mass is. The couple form models the paired jets
/// of a "pure torque" jet set (seed 001's six-jet baseline, torques along +-x, +-y, +-z).
struct ThrusterSpec {
  enum class Kind { kForce, kCouple };
  std::string name;  ///< unique within the spacecraft
  Kind kind = Kind::kForce;
  Eigen::Vector3d position_B_m = Eigen::Vector3d::Zero();  ///< [m] nozzle, from O (kForce)
  Eigen::Vector3d direction_B = Eigen::Vector3d::UnitX();  ///< unit direction of the force ON
                                                           ///< the spacecraft (kForce)
  Eigen::Vector3d torque_direction_B = Eigen::Vector3d::UnitX();  ///< unit (kCouple)
  double arm_m = 0.0;          ///< [m] distance between the pair's lines of action (kCouple)
  double thrust_N = 0.0;       ///< [N] force of one nozzle when open, > 0
  double min_on_time_s = 0.0;  ///< [s] shortest valve opening, >= 0
  double isp_s = 0.0;          ///< [s] specific impulse, > 0 when given; 0 = not given

  /// Nozzles that open together: 1, or 2 for a couple (propellant flow is per nozzle).
  [[nodiscard]] int nozzle_count() const { return kind == Kind::kCouple ? 2 : 1; }
  /// [N] net force on the spacecraft at full thrust, B components (zero for a couple).
  [[nodiscard]] Eigen::Vector3d force_B_N() const;
  /// [N m] torque at full thrust about the point about_B_m (from O, B components).
  [[nodiscard]] Eigen::Vector3d torque_B_Nm(const Eigen::Vector3d& about_B_m) const;
};

/// One revolute joint (gimbal axis) of an appendage, driven by a torque motor.
struct JointSpec {
  std::string name;                                 ///< unique within the spacecraft
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< unit rotation axis, same components in
                                                    ///< the frames before and after the joint
  double min_rad = -std::numeric_limits<double>::infinity();       ///< [rad] travel limit
  double max_rad = std::numeric_limits<double>::infinity();        ///< [rad] travel limit, > min
  double max_torque_Nm = std::numeric_limits<double>::infinity();  ///< [N m] motor limit, > 0
};

/// One rigid appendage hinged to the central body or to another appendage.
struct AppendageSpec {
  std::string name;       ///< unique within the spacecraft, not "body"
  std::string parent;     ///< "body" or another appendage's name
  int parent_index = -1;  ///< -1: the central body; otherwise an index into appendages
  Eigen::Vector3d mount_m = Eigen::Vector3d::Zero();  ///< [m] joint origin in the parent frame,
                                                      ///< from the parent's origin
  Eigen::Matrix3d mount_dcm_PM = Eigen::Matrix3d::Identity();  ///< mount frame M into parent
                                                               ///< frame P, proper rotation
  std::vector<JointSpec> joints;  ///< parent to this body, 1 to 3; consecutive axes not
                                  ///< parallel. With 3, the mass matrix is singular where the
                                  ///< three axes become coplanar (gimbal lock): the frames
                                  ///< between the joints are massless.
  std::size_t first_joint = 0;    ///< spacecraft-wide index of joints[0] (joints are numbered
                                  ///< appendage by appendage in file order)
  double mass_kg = 0.0;           ///< [kg] > 0
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();  ///< [m] centre of mass in the own frame A,
                                                    ///< from the joint origin
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Identity();  ///< [kg m^2] about its centre
                                                                ///< of mass, A axes
};

/// The spacecraft: a central body with rotors and thrusters, plus appendages. Without
/// appendages this is a rigid body with rotors (a gyrostat) and mass_kg / inertia_B_kg_m2 are
/// those of the whole spacecraft; with appendages they are the central body's alone.
struct SpacecraftModel {
  std::string name;
  std::filesystem::path file;  ///< where it was loaded from
  double mass_kg = 0.0;        ///< [kg] mass of the central body (rotors included)
  /// [kg m^2] inertia of the central body (rotors included) about its own centre of mass,
  /// body axes.
  Eigen::Matrix3d inertia_B_kg_m2 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d com_B_m = Eigen::Vector3d::Zero();  ///< [m] central body centre of mass
                                                      ///< from O, body axes
  std::vector<WheelSpec> wheels;          ///< on the central body, at most msg::kMaxWheels
  std::vector<ThrusterSpec> thrusters;    ///< on the central body, at most kMaxThrusters
  std::vector<AppendageSpec> appendages;  ///< any order; parent_index links the tree

  /// Index of the wheel with this name, or -1.
  [[nodiscard]] int wheel_index(const std::string& wheel_name) const;
  /// Index of the thruster with this name, or -1.
  [[nodiscard]] int thruster_index(const std::string& thruster_name) const;
  /// Index of the appendage with this name, or -1.
  [[nodiscard]] int appendage_index(const std::string& appendage_name) const;
  /// Spacecraft-wide index of the joint with this name, or -1.
  [[nodiscard]] int joint_index(const std::string& joint_name) const;
  /// Number of joints of all appendages.
  [[nodiscard]] std::size_t joint_count() const;
  /// [kg] central body plus appendages.
  [[nodiscard]] double total_mass_kg() const;
  /// True when thrusters a and b give the same torque about the centre of mass (to 1e-9
  /// relative): one can stand in for the other (a redundant jet).
  [[nodiscard]] bool same_torque(std::size_t a, std::size_t b) const;
};

/// Loads and validates a spacecraft file. Throws ConfigError naming file, line and key for a
/// missing or unknown key, a wrong type, a non-symmetric or non-positive-definite inertia (or
/// one violating the triangle inequality), a zero axis or direction, a non-positive rotor,
/// thruster or appendage parameter, duplicate names (wheels, thrusters, appendages, joints),
/// more than msg::kMaxWheels wheels, kMaxThrusters thrusters or kMaxJoints joints, a thruster
/// given both or neither of its two forms, an unknown appendage parent, a cycle in the
/// appendage tree, an appendage without joints or with more than 3, an unknown joint axis, a
/// joint axis parallel to the previous one (1e-6), min_rad >= max_rad, or a mount_dcm_PM that
/// is not a proper rotation (1e-9).
SpacecraftModel load_spacecraft(const std::filesystem::path& file);

}  // namespace hil::config
