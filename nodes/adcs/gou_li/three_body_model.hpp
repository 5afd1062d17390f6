#pragma once
/// @file three_body_model.hpp
/// Generalized inertia of the three-rigid-body, seven-degree-of-freedom satellite of Gou & Li
/// (seed 000): a central body epsilon_c carrying two antennas with two gimbal axes each, the X
/// antenna epsilon_ax on the +X face and the Z antenna epsilon_az on the +Z face.
///
/// Generalized coordinates (the paper's sigma = {Theta_c, Theta_x, Theta_z}, section 2):
///   q = {phi, theta, psi, alpha_x, beta_x, alpha_z, beta_z}            [rad]
/// Body attitude angles are small angles about a fixed nominal attitude with the orbit rate
/// ignored, so omega_BN_B = d(phi, theta, psi)/dt (eq. 1). The antenna angles are large.
///
/// Frames (names follow the testbed dialect: dcm_AB maps B coordinates into A coordinates):
///   B   = epsilon_c, body frame, origin O: a fixed reference point of the body (the paper
///         picks the system centre of mass with the antennas at their nominal position).
///   Ax0 = epsilon_ax^0, X antenna gimbal (mount) frame, origin P_x (mount centre), fixed in B.
///         Paper: its z axis is parallel to OX and its x axis to OY, so dcm_B_Ax0 has columns
///         (Y_B, Z_B, X_B).
///   Ax  = epsilon_ax, X antenna frame, origin P_x: reached from Ax0 by 2(beta_x) then
///         1(alpha_x), i.e. dcm_Ax0_Ax = R2(beta_x) R1(alpha_x).
///   Az0 = epsilon_az^0, Z antenna gimbal frame, parallel to B (paper), origin P_z.
///   Az  = epsilon_az, reached from Az0 by 1(alpha_z) then 2(beta_z):
///         dcm_Az0_Az = R1(alpha_z) R2(beta_z).
///   R1, R2 are right-handed rotations about the current x and y axes (active form).
/// Joint-rate maps (text after Fig. 1): the antenna's angular velocity relative to the body, in
/// its own frame, is omega_ax = S_x {alpha_x', beta_x'}, omega_az = S_z {alpha_z', beta_z'} with
///   S_x = [[1, 0], [0, cos alpha_x], [0, -sin alpha_x]]
///   S_z = [[cos beta_z, 0], [0, 1], [sin beta_z, 0]]   (printed "beta_2": read beta_z).
///
/// Two matrices, both 7x7, symmetric, positive definite, functions of the 4 gimbal angles only
/// (every term is expressed in B, so the small body angles do not enter):
///   simplified (eq. 10): the motion of the reference point O is ignored (O inertially fixed);
///   full       (eq. 11): O moves so that the system centre of mass stays fixed (no external
///              force), i.e. the Schur complement of eq. (10) augmented with the translation.
/// Decisions on the printed formulas (each argued in README.md):
///   - mass properties are about each body's own centre of mass, in its own frame; the
///     parallel-axis theorem moves them to O (eq. 3) and to the mount centres P (eqs. 5-10);
///   - eqs. (7)/(8): I_axc, I_azc have antenna-frame rows (F_ax^T I_axc F_c), so that
///     S_x^T I_axc in eq. (10) is defined; I_axc = I_cax^T, I_azc = I_caz^T;
///   - eq. (10): "I_aux" reads I_axc, and the unknowns are the accelerations;
///   - eq. (11) block (1,3): m_az, not m_ax, and S_z multiplies the whole bracket;
///   - eq. (11) blocks (2,3)/(3,2) (and the d(omega_az)/dt term of eq. 2): the sign is minus,
///     -(m_ax m_az / m) S_x^T rho~_axc C_ax^T C_az rho~_azc^T S_z, as the momentum balance and
///     the kinetic energy both give; with the printed plus sign the matrix is not the inertia
///     of any mechanical system.
///
/// Errors: ThreeBodyModel's constructor throws std::invalid_argument naming the field for
/// non-physical parameters (set-up only). Everything else is noexcept.
/// Real-time note: all queries are fixed-size Eigen arithmetic; no allocation, no blocking.

#include <Eigen/Core>

namespace hil::adcs::gou_li {

inline constexpr int kDof = 7;  ///< generalized coordinates
using Vector7d = Eigen::Matrix<double, kDof, 1>;
using Matrix7d = Eigen::Matrix<double, kDof, kDof>;
using RateMap = Eigen::Matrix<double, 3, 2>;  ///< S_x or S_z

/// Index of each generalized coordinate in q (paper: Theta_x = {alpha_x, beta_x}).
enum Dof : int {
  kPhi = 0,     ///< body roll, about X_B
  kTheta = 1,   ///< body pitch, about Y_B
  kPsi = 2,     ///< body yaw, about Z_B
  kAlphaX = 3,  ///< X antenna inner axis, 1(alpha_x)
  kBetaX = 4,   ///< X antenna outer axis, 2(beta_x)
  kAlphaZ = 5,  ///< Z antenna outer axis, 1(alpha_z)
  kBetaZ = 6,   ///< Z antenna inner axis, 2(beta_z)
};

/// Mass properties of one rigid body in its own frame, about its own centre of mass.
struct RigidBodyMass {
  double mass_kg = 0.0;                                         ///< [kg] > 0
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();              ///< [m] centre of mass from the
                                                                ///< body's reference point
  Eigen::Matrix3d inertia_com_kg_m2 = Eigen::Matrix3d::Zero();  ///< [kg m^2] about the centre
                                                                ///< of mass, symmetric, PD
};

/// The constant parameters of the three-body model (filled by the caller from config).
struct ThreeBodyParams {
  RigidBodyMass body;       ///< epsilon_c: frame B, reference point O (paper: m_c, rho_c, I_c)
  RigidBodyMass antenna_x;  ///< epsilon_ax: frame Ax, reference point P_x (m_ax, rho_ax, I_ax)
  RigidBodyMass antenna_z;  ///< epsilon_az: frame Az, reference point P_z (m_az, rho_az, I_az)
  Eigen::Vector3d r_PxO_B_m = Eigen::Vector3d::Zero();      ///< [m] X mount centre from O (r_ax)
  Eigen::Vector3d r_PzO_B_m = Eigen::Vector3d::Zero();      ///< [m] Z mount centre from O (r_az)
  Eigen::Matrix3d dcm_B_Ax0 = Eigen::Matrix3d::Identity();  ///< X gimbal frame -> B, proper
                                                            ///< rotation
  Eigen::Matrix3d dcm_B_Az0 = Eigen::Matrix3d::Identity();  ///< Z gimbal frame -> B
};

/// The paper's section 3 values: m_c = 597 kg, rho_c = (-88.6, -0.4, -3.0) mm,
/// I_c = [[150.4, 7.3, 5.7], [7.3, 154.1, 3.7], [5.7, 3.7, 159.1]] kg m^2 ("154, 1" read as
/// 154.1), r_ax = (800.4, 2.3, -946.0) mm, r_az = (800.4, 2.3, 934.0) mm, each antenna
/// 17.5 kg with centre of mass (11.7, 3.1, 140) mm and inertia diag(1.4, 1.4, 0.7) kg m^2 in
/// its own frame; dcm_B_Ax0 = columns (Y_B, Z_B, X_B), dcm_B_Az0 = identity.
[[nodiscard]] ThreeBodyParams paper_section3_params();

/// Which generalized inertia: eq. (10) (O fixed) or eq. (11) (O moving, centre of mass fixed).
enum class InertiaModel { kSimplified, kFull };

/// Right-handed rotation about x (R1) and y (R2), active form (maps rotated-frame coordinates
/// into the original frame).
[[nodiscard]] Eigen::Matrix3d rot1(double angle_rad) noexcept;
[[nodiscard]] Eigen::Matrix3d rot2(double angle_rad) noexcept;

/// dcm_Ax0_Ax = R2(beta_x) R1(alpha_x): X antenna frame into its gimbal frame.
[[nodiscard]] Eigen::Matrix3d dcm_Ax0_Ax(double alpha_x_rad, double beta_x_rad) noexcept;
/// dcm_Az0_Az = R1(alpha_z) R2(beta_z): Z antenna frame into its gimbal frame.
[[nodiscard]] Eigen::Matrix3d dcm_Az0_Az(double alpha_z_rad, double beta_z_rad) noexcept;
/// S_x(alpha_x): {alpha_x', beta_x'} -> omega_ax (X antenna relative to B, in Ax) [rad/s].
[[nodiscard]] RateMap rate_map_x(double alpha_x_rad) noexcept;
/// S_z(beta_z): {alpha_z', beta_z'} -> omega_az (Z antenna relative to B, in Az) [rad/s].
[[nodiscard]] RateMap rate_map_z(double beta_z_rad) noexcept;

/// The configuration-dependent tensors of eqs. (3)-(8) in coordinates, at one q.
struct ConfigurationTerms {
  Eigen::Matrix3d C_ax;   ///< dcm_B_Ax: Ax into B
  Eigen::Matrix3d C_az;   ///< dcm_B_Az: Az into B
  RateMap S_x;            ///< eq. S_x
  RateMap S_z;            ///< eq. S_z
  Eigen::Vector3d r_c;    ///< [m] eq. (4): system centre of mass from O, in B
  Eigen::Matrix3d I;      ///< [kg m^2] eq. (3): whole satellite about O, in B
  Eigen::Matrix3d I_cax;  ///< [kg m^2] eq. (5): body-antenna coupling, B rows, Ax columns
  Eigen::Matrix3d I_caz;  ///< [kg m^2] eq. (6): B rows, Az columns
  Eigen::Matrix3d I_ax;   ///< [kg m^2] X antenna about P_x, in Ax (constant)
  Eigen::Matrix3d I_az;   ///< [kg m^2] Z antenna about P_z, in Az (constant)
};

/// Constant model built once from the parameters; the queries are pure functions of q.
class ThreeBodyModel {
 public:
  /// Validates and pre-computes the constant parts. Throws std::invalid_argument naming the
  /// field ("antenna_x.mass_kg", "body.inertia_com_kg_m2", "dcm_B_Ax0", ...) when a mass is
  /// not positive and finite, an inertia is not symmetric (1e-9 relative), not positive
  /// definite or violates the triangle inequality, a vector is not finite, or a mount DCM is
  /// not a proper rotation (1e-9).
  explicit ThreeBodyModel(const ThreeBodyParams& params);

  [[nodiscard]] const ThreeBodyParams& params() const noexcept { return params_; }
  [[nodiscard]] double total_mass_kg() const noexcept { return m_; }  ///< m = m_c + m_ax + m_az

  /// All tensors of eqs. (3)-(8) at q (only the 4 gimbal angles are read).
  [[nodiscard]] ConfigurationTerms terms(const Vector7d& q_rad) const noexcept;

  /// Eq. (10): generalized inertia with the motion of O ignored [kg m^2].
  [[nodiscard]] Matrix7d inertia_simplified(const Vector7d& q_rad) const noexcept;
  /// Eq. (11): generalized inertia with the motion of O kept (sign of the antenna-antenna
  /// block corrected, see the file comment) [kg m^2].
  [[nodiscard]] Matrix7d inertia_full(const Vector7d& q_rad) const noexcept;
  /// One of the two, by kind.
  [[nodiscard]] Matrix7d inertia(const Vector7d& q_rad, InertiaModel kind) const noexcept;

  /// [m] eq. (4): system centre of mass from O, in B.
  [[nodiscard]] Eigen::Vector3d system_com_B(const Vector7d& q_rad) const noexcept;

 private:
  ThreeBodyParams params_;
  double m_ = 0.0;            ///< [kg] total mass
  Eigen::Matrix3d I_body_O_;  ///< [kg m^2] body about O, in B
  Eigen::Matrix3d I_ax_P_;    ///< [kg m^2] X antenna about P_x, in Ax
  Eigen::Matrix3d I_az_P_;    ///< [kg m^2] Z antenna about P_z, in Az
};

/// [3x3] skew-symmetric cross-product matrix: skew(a) b = a x b.
[[nodiscard]] Eigen::Matrix3d skew(const Eigen::Vector3d& a) noexcept;

/// [kg m^2] parallel-axis term m (|d|^2 E - d d^T): the inertia of a point mass m at d.
[[nodiscard]] Eigen::Matrix3d point_mass_inertia(double mass_kg,
                                                 const Eigen::Vector3d& d_m) noexcept;

}  // namespace hil::adcs::gou_li
