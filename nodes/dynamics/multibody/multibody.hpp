#pragma once
/// @file multibody.hpp
/// Exact nonlinear dynamics of a free-floating spacecraft made of rigid bodies: a central body
/// (6 degrees of freedom) carrying reaction-wheel rotors and thrusters, plus a tree of
/// appendages on revolute joints (gimbals), the frames between the joints of one appendage
/// being massless. No small-angle, slow-motion or fixed-centre-of-mass simplification: the
/// central body translates as the appendages move, so the system centre of mass stays on its
/// inertial line and the total linear momentum is conserved without external force.
///
/// Model apart from state (as gyrostat.hpp): MultibodyModel is built once from the
/// spacecraft configuration; MultibodyState is what evolves; MultibodyWorkspace holds every
/// buffer, sized at configure time; step() is a pure function of (model, state, input, dt)
/// that replays bit for bit.
///
/// Conventions (the testbed dialect, see README.md of this folder):
///   q_BN        Hamilton quaternion, scalar first, v_N = R(q_BN) v_B;
///               dq_BN/dt = 1/2 q_BN (x) (0, omega_BN_B)  (same as gyrostat.hpp)
///   O           the central body's reference point (origin of B); r_N, v_N are its inertial
///               position and velocity
///   joint j     angle q_j [rad], rate dq_j/dt [rad/s]; its motor torque acts on the child
///               about +axis and on the parent about -axis
///   rotor i     h_i [N m s] absolute axial momentum I_i (a_i . omega + Omega_i), as gyrostat
///   nu          generalized velocity, dimension 6 + n (n = unlocked joints):
///               nu = (omega_BN_B, v_B, dq/dt of the unlocked joints in joint order), with
///               v_B = R(q_BN)^T v_N; the base part is the body's spatial velocity at O in B
///               components ([angular; linear], Featherstone ordering)
///
/// Equations: M(q) dnu/dt + C(q, nu, h) = tau, tau = (0_6, joint motor torques); M is the
/// composite-rigid-body mass matrix (CRBA), C the recursive Newton-Euler bias (RNEA) that
/// carries the gyroscopic and centrifugal terms, the rotors' momentum (omega x sum h_i a_i and
/// the motor reaction -sum tau_i a_i) and the external forces on the central body. The rotor
/// states obey dh_i/dt = tau_i. Integration: fixed-step classic RK4 on (q_BN, r_N, v_N,
/// omega_BN_B, joint angles and rates, h), quaternion renormalised after each step.
///
/// With no appendages this reduces to gyrostat.hpp exactly (same equations; agreement to
/// round-off is tested).
///
/// Errors: make_multibody() and lock_joint() throw std::invalid_argument with a clear text
/// (set-up only). step() and the queries never throw.
///
/// Real-time note: step() and every query that takes a MultibodyWorkspace allocate nothing
/// (proven by a test with a counting operator new and under EIGEN_RUNTIME_NO_MALLOC) and do
/// not block. mass_matrix() and attitude_joint_inertia() return dynamic matrices (they
/// allocate): analysis and set-up only.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "bus/dds/messages.hpp"
#include "nodes/common/spacecraft.hpp"

namespace hil::multibody {

inline constexpr std::size_t kMaxWheels = msg::kMaxWheels;
inline constexpr std::size_t kMaxJoints = config::kMaxJoints;
inline constexpr std::size_t kMaxThrusters = config::kMaxThrusters;
inline constexpr std::size_t kMaxPointForces = 8;         ///< extra point forces per input
inline constexpr std::size_t kMaxDof = 6 + kMaxJoints;    ///< generalized velocities
inline constexpr std::size_t kMaxLinks = 1 + kMaxJoints;  ///< central body + one per joint

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
/// Dynamic size, fixed capacity: lives inside its owner, never on the heap.
using MatrixDof = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                static_cast<int>(kMaxDof), static_cast<int>(kMaxDof)>;
using VectorDof =
    Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, static_cast<int>(kMaxDof), 1>;

/// One rigid link of the kinematic tree: the central body (link 0) or the frame after one
/// joint. An appendage with k joints gives k links; only the last carries its mass.
struct Link {
  int parent = -1;  ///< parent link index (< this index); -1 for link 0
  Eigen::Vector3d r_P_m = Eigen::Vector3d::Zero();       ///< [m] joint origin in the parent frame
  Eigen::Matrix3d dcm_PM = Eigen::Matrix3d::Identity();  ///< frame before the joint -> parent
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();       ///< unit joint axis (same in both frames)
  int joint = -1;                                        ///< spacecraft joint index; -1 for link 0
  int appendage = -1;                               ///< appendage whose last joint this is, else -1
  double mass_kg = 0.0;                             ///< [kg] 0 for massless intermediate frames
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();  ///< [m] from the link origin, link axes
  Matrix6d inertia = Matrix6d::Zero();  ///< spatial inertia about the link origin, link axes
};

/// Constant model, derived once from the spacecraft configuration (and lock_joint()).
struct MultibodyModel {
  std::vector<Link> links;                      ///< [0] = central body; parents before children
  std::size_t joint_count = 0;                  ///< all joints, locked or not
  std::size_t dof_count = 6;                    ///< 6 + unlocked joints
  std::array<int, kMaxJoints> link_of_joint{};  ///< joint -> link index
  std::array<int, kMaxJoints> dof_of_joint{};   ///< joint -> index in nu, -1 when locked
  std::array<int, kMaxJoints> appendage_of_joint{};  ///< joint -> appendage index
  std::array<bool, kMaxJoints> locked{};             ///< joint held at locked_angle_rad
  std::array<double, kMaxJoints> locked_angle_rad{};
  std::vector<std::string> joint_names;      ///< spacecraft joint order
  std::vector<std::string> appendage_names;  ///< spacecraft appendage order
  std::vector<int> last_link_of_appendage;   ///< appendage -> link of its own frame A
  double total_mass_kg = 0.0;                ///< [kg]

  std::size_t wheel_count = 0;
  std::array<Eigen::Vector3d, kMaxWheels> wheel_axis_B{};  ///< unit spin axes
  std::array<double, kMaxWheels> rotor_inertia_kg_m2{};    ///< axial

  std::size_t thruster_count = 0;
  std::array<Eigen::Vector3d, kMaxThrusters> thruster_point_B_m{};    ///< [m] from O
  std::array<Eigen::Vector3d, kMaxThrusters> thruster_force_dir_B{};  ///< unit, 0 for couples
  std::array<Eigen::Vector3d, kMaxThrusters> thruster_couple_B_m{};   ///< [m] arm * torque
                                                                      ///< direction, 0 for
                                                                      ///< single nozzles
};

/// Builds the model: central body with the rotors' axial inertia removed (as gyrostat), one
/// link per joint, appendages ordered so that parents precede children. Throws
/// std::invalid_argument when the body inertia without the rotors is not positive definite or
/// the configuration has more joints, wheels or thrusters than the fixed capacities.
[[nodiscard]] MultibodyModel make_multibody(const config::SpacecraftModel& sc);

/// Holds joint `joint` at angle_rad with zero rate: it leaves the degrees of freedom, its two
/// sides move as one rigid body. Set-up only (call before making the workspace and state).
/// Throws std::invalid_argument for an unknown joint.
void lock_joint(MultibodyModel& model, std::size_t joint, double angle_rad);

/// Spacecraft-wide index of the joint with this name, or -1.
[[nodiscard]] int joint_index(const MultibodyModel& model, const std::string& name);

/// What evolves. Joint entries beyond model.joint_count and wheel entries beyond
/// model.wheel_count are unused. A locked joint's entries are reset to its locked angle and a
/// zero rate by step().
struct MultibodyState {
  Eigen::Quaterniond q_BN = Eigen::Quaterniond::Identity();  ///< v_N = R(q_BN) v_B
  Eigen::Vector3d r_N = Eigen::Vector3d::Zero();             ///< [m] position of O, inertial
  Eigen::Vector3d v_N = Eigen::Vector3d::Zero();             ///< [m/s] velocity of O, inertial
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();      ///< [rad/s]
  std::array<double, kMaxJoints> joint_angle_rad{};          ///< [rad] spacecraft joint order
  std::array<double, kMaxJoints> joint_rate_rad_s{};         ///< [rad/s] 0 for locked joints
  std::array<double, kMaxWheels> h{};                        ///< [N m s] absolute rotor momentum
};

/// A state at rest with every locked joint at its locked angle.
[[nodiscard]] MultibodyState make_state(const MultibodyModel& model);

/// A force on the central body through a point fixed in it.
struct PointForce {
  Eigen::Vector3d point_B_m = Eigen::Vector3d::Zero();  ///< [m] from O
  Eigen::Vector3d force_B_N = Eigen::Vector3d::Zero();  ///< [N] B components
};

/// Held constant over one step.
struct MultibodyInput {
  std::array<double, kMaxJoints> joint_torque_Nm{};        ///< [N m] gimbal motor torques (ignored
                                                           ///< for locked joints); no clamping here
  std::array<double, kMaxWheels> wheel_torque_Nm{};        ///< [N m] motor torque on each rotor
  std::array<double, kMaxThrusters> thrust_N{};            ///< [N] force of each nozzle of model
                                                           ///< thruster i (0 = closed)
  std::array<PointForce, kMaxPointForces> point_forces{};  ///< further forces on the body
  std::size_t point_force_count = 0;                       ///< used entries of point_forces
  Eigen::Vector3d tau_ext_B = Eigen::Vector3d::Zero();     ///< [N m] external torque, B
};

/// Every buffer step() and the queries use, sized once for one model.
struct MultibodyWorkspace {
  explicit MultibodyWorkspace(const MultibodyModel& model);

  // Per link, link frame: rotation parent->link (dcm_LP), joint origin in the parent, Plucker
  // transform parent->link, spatial velocity, bias acceleration and force, composite inertia.
  std::vector<Eigen::Matrix3d> dcm_LP;
  std::vector<Eigen::Vector3d> r_P;
  std::vector<Matrix6d> X;
  std::vector<Vector6d> V, A, f;
  std::vector<Matrix6d> Ic;
  MatrixDof M;
  VectorDof rhs;
  Eigen::LLT<MatrixDof> llt;
};

/// One fixed RK4 step of length dt [s]; the quaternion is renormalised afterwards.
void step(const MultibodyModel& model, MultibodyState& state, const MultibodyInput& input,
          double dt, MultibodyWorkspace& ws);

/// Time derivative of the generalized velocity at (state, input): dnu/dt, size dof_count.
void generalized_acceleration(const MultibodyModel& model, const MultibodyState& state,
                              const MultibodyInput& input, MultibodyWorkspace& ws,
                              VectorDof& nu_dot);

/// nu = (omega_BN_B, v_B, rates of the unlocked joints), size dof_count.
[[nodiscard]] VectorDof generalized_velocity(const MultibodyModel& model,
                                             const MultibodyState& state);

/// [N s] total linear momentum, inertial components.
[[nodiscard]] Eigen::Vector3d linear_momentum_N(const MultibodyModel& model,
                                                const MultibodyState& state,
                                                MultibodyWorkspace& ws);
/// [N m s] total angular momentum about the system centre of mass, inertial components.
[[nodiscard]] Eigen::Vector3d angular_momentum_com_N(const MultibodyModel& model,
                                                     const MultibodyState& state,
                                                     MultibodyWorkspace& ws);
/// [N m s] total angular momentum about the inertial origin, inertial components.
[[nodiscard]] Eigen::Vector3d angular_momentum_origin_N(const MultibodyModel& model,
                                                        const MultibodyState& state,
                                                        MultibodyWorkspace& ws);
/// [J] kinetic energy (bodies and rotors).
[[nodiscard]] double kinetic_energy(const MultibodyModel& model, const MultibodyState& state,
                                    MultibodyWorkspace& ws);

/// Mass properties of the whole spacecraft frozen in its present configuration.
struct CompositeBody {
  double mass_kg = 0.0;                               ///< [kg]
  Eigen::Vector3d com_B_m = Eigen::Vector3d::Zero();  ///< [m] system centre of mass from O
  /// [kg m^2] about the system centre of mass, B axes, the rotors' axial part included.
  Eigen::Matrix3d inertia_com_B_kg_m2 = Eigen::Matrix3d::Zero();
};
[[nodiscard]] CompositeBody composite_body(const MultibodyModel& model, const MultibodyState& state,
                                           MultibodyWorkspace& ws);
/// [m] system centre of mass, inertial position.
[[nodiscard]] Eigen::Vector3d com_N(const MultibodyModel& model, const MultibodyState& state,
                                    MultibodyWorkspace& ws);

/// Pose of an appendage's own frame A in the central body frame.
struct AppendagePose {
  Eigen::Matrix3d dcm_BA = Eigen::Matrix3d::Identity();  ///< v_B = dcm_BA v_A
  Eigen::Vector3d r_B_m = Eigen::Vector3d::Zero();       ///< [m] origin of A from O
};
[[nodiscard]] AppendagePose appendage_pose(const MultibodyModel& model, const MultibodyState& state,
                                           std::size_t appendage);

/// [kg, kg m, kg m^2] generalized mass matrix M(q), (6 + n) square, in nu coordinates;
/// symmetric positive definite. Rotor axial inertias are not in it (their momentum is a
/// state). Allocates.
[[nodiscard]] Eigen::MatrixXd mass_matrix(const MultibodyModel& model, const MultibodyState& state,
                                          MultibodyWorkspace& ws);

/// [kg m^2] the "attitude + joints" inertia, (3 + n) square, coordinates (omega_BN_B, joint
/// rates): M with the translation eliminated by linear momentum conservation (p = 0, the
/// central body translating so that the system centre of mass stays fixed), i.e. the Schur
/// complement M_rr - M_rv M_vv^-1 M_vr. For the three-body satellite of seed 000 this is the
/// 7x7 generalized inertia of its eq. (11) (eq. (10) is M_rr, the block with O held fixed).
/// Allocates.
[[nodiscard]] Eigen::MatrixXd attitude_joint_inertia(const MultibodyModel& model,
                                                     const MultibodyState& state,
                                                     MultibodyWorkspace& ws);

/// [rad/s] rotor i's speed relative to the body.
[[nodiscard]] double wheel_speed(const MultibodyModel& model, const MultibodyState& state,
                                 std::size_t i);

/// True when every joint angle is within its configured travel. (The plant does not stop a
/// joint at its limit: the gimbal driver must; this reports a violation.)
[[nodiscard]] bool joints_within_limits(const config::SpacecraftModel& sc,
                                        const MultibodyState& state);

}  // namespace hil::multibody
