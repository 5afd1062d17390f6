#pragma once
/// @file pid_feedforward.hpp
/// Attitude and antenna-tracking control law of Gou & Li (seed 000), eq. (13): the
/// "dynamics-control integrated standard form" of the plant I_gs(sigma) sigma'' = M closed by
/// a PID on every degree of freedom plus a feedforward built from estimates of the generalized
/// inertia split into its diagonal D and its off-diagonal part U:
///
///   e      = sigma_c - sigma,  e' = sigma_c' - sigma'              (per degree of freedom)
///   Sigma' = K_i e                                                (integrator state, [N m])
///   M      = K_p e + K_d e' + Sigma + D sigma''_hat + U sigma''_hat
///
/// with K_p, K_i, K_d diagonal. As in the paper's simulation (section 3), the estimates are
/// the command ("estimates of rate and acceleration taken as the command values"): D and U
/// are evaluated at the commanded angles and sigma''_hat = sigma_c''; so with the full
/// feedforward the feedforward torque is I_gs(sigma_c) sigma_c''. D and U are taken from the
/// simplified inertia of eq. (10) by default ("D and U simplified"); eq. (11) can be chosen.
/// Velocity-product terms are ignored, as the paper does (slow-motion assumption).
///
/// Outputs (generalized forces, order of Dof): tau(0..2) is the torque the reaction wheels
/// must exert on the body, in B [N m] (the caller maps it to wheels: sum of wheel momentum
/// rates = -tau_B); tau(3..6) are the gimbal motor torques M_alpha_x, M_beta_x, M_alpha_z,
/// M_beta_z [N m] (the projections S^T M_a of eq. 10, i.e. the motor torques about each axis).
/// Sign: a positive error (command ahead of the measurement) gives a positive torque.
///
/// Discrete form used by update() (time step dt, forward-Euler integral, anti-windup):
///   u_k       = K_p e_k + K_d e'_k + Sigma_k + ff_k
///   tau_k     = clamp(u_k, +-output_limit)
///   Sigma_k+1 = clamp(Sigma_k + K_i e_k dt, +-integral_limit), except that the increment is
///               dropped while u_k is beyond the output limit and the increment would push it
///               further (conditional integration).
///
/// Errors: the constructor and design_gains() throw std::invalid_argument naming the field
/// (set-up). At run time update() returns a status: kBadTimeStep (dt not positive and finite:
/// the output is computed, the integrator is not advanced), kNonFiniteInput (a command or
/// measurement is NaN/inf: zero torque, state untouched).
/// Real-time note: update() is noexcept, allocates nothing, reads no clock and does no I/O;
/// the only state is PidFeedforwardState (the integrators), so runs replay bit for bit.

#include <array>

#include "nodes/adcs/gou_li/slew_profile.hpp"
#include "nodes/adcs/gou_li/three_body_model.hpp"

namespace hil::adcs::gou_li {

/// PID gains and limits of one degree of freedom.
struct PidAxisGains {
  double kp_Nm_per_rad = 0.0;      ///< [N m/rad] >= 0
  double ki_Nm_per_rad_s = 0.0;    ///< [N m/(rad s)] >= 0
  double kd_Nm_s_per_rad = 0.0;    ///< [N m s/rad] >= 0
  double integral_limit_Nm = 0.0;  ///< [N m] > 0 (may be +inf): |Sigma| bound
  double output_limit_Nm = 0.0;    ///< [N m] > 0 (may be +inf): |tau| bound
};

/// Which part of the inertia estimate feeds forward.
enum class Feedforward {
  kOff,       ///< PID only (the comparison case)
  kDiagonal,  ///< D sigma_c'' only
  kFull,      ///< (D + U) sigma_c'' (the paper's "PID + full feedforward")
};

struct PidFeedforwardConfig {
  std::array<PidAxisGains, kDof> axes{};
  Feedforward feedforward = Feedforward::kFull;
  InertiaModel feedforward_model = InertiaModel::kSimplified;  ///< estimate of I_gs
};

/// Pole-placement design rule, per degree of freedom, for the decoupled axis J s^2 = u:
/// the closed-loop polynomial J s^3 + K_d s^2 + K_p s + K_i is placed at
/// (s^2 + 2 zeta w s + w^2)(s + c w), i.e.
///   K_d = J (2 zeta + c) w,   K_p = J (1 + 2 zeta c) w^2,   K_i = J c w^3,
/// with J the diagonal of the generalized inertia at the nominal configuration, w the body
/// bandwidth for the three attitude axes and the antenna bandwidth for the four gimbal axes
/// (the paper: the antenna loops must be much faster than the body loop).
struct GainDesign {
  double body_bandwidth_rad_s = 0.3;     ///< [rad/s] > 0
  double antenna_bandwidth_rad_s = 3.0;  ///< [rad/s] > 0
  double damping_ratio = 0.8;            ///< zeta > 0
  double integral_pole_ratio = 0.2;      ///< c >= 0 (0: PD)
  double body_torque_limit_Nm = 0.2;     ///< [N m] > 0, reaction-wheel torque per axis
  double gimbal_torque_limit_Nm = 0.1;   ///< [N m] > 0, gimbal motor torque
  double integral_limit_fraction = 0.5;  ///< in (0, 1]: integral limit / output limit
};

/// Gains for every degree of freedom from the rule above. axis_inertia_kg_m2 must be positive
/// and finite. Throws std::invalid_argument naming the field.
[[nodiscard]] std::array<PidAxisGains, kDof> design_gains(const Vector7d& axis_inertia_kg_m2,
                                                          const GainDesign& design);

/// [kg m^2] diagonal of the generalized inertia at q_nominal (default: all angles zero).
[[nodiscard]] Vector7d nominal_axis_inertia(const ThreeBodyModel& model,
                                            const Vector7d& q_nominal = Vector7d::Zero(),
                                            InertiaModel kind = InertiaModel::kSimplified);

/// Measured generalized coordinates and rates (attitude angles and body rate from the
/// attitude estimate, gimbal angles and rates from the encoders).
struct GeneralizedMeasurement {
  Vector7d q_rad = Vector7d::Zero();     ///< [rad]
  Vector7d qd_rad_s = Vector7d::Zero();  ///< [rad/s]
};

/// The controller's only state.
struct PidFeedforwardState {
  Vector7d integral_Nm = Vector7d::Zero();  ///< [N m] Sigma
};

enum class ControlStatus { kOk, kBadTimeStep, kNonFiniteInput };

struct ControlOutput {
  Vector7d tau_Nm = Vector7d::Zero();            ///< [N m] generalized torque after the limits
  Vector7d pid_Nm = Vector7d::Zero();            ///< [N m] K_p e + K_d e' + Sigma_k
  Vector7d feedforward_Nm = Vector7d::Zero();    ///< [N m] (D [+ U]) sigma_c''
  Vector7d error_rad = Vector7d::Zero();         ///< [rad] e = sigma_c - sigma
  Vector7d error_rate_rad_s = Vector7d::Zero();  ///< [rad/s] e'
  std::array<bool, kDof> saturated{};            ///< output limit active on this axis
  ControlStatus status = ControlStatus::kOk;

  /// [N m] torque on the body, B frame (to be produced by the reaction wheels).
  [[nodiscard]] Eigen::Vector3d torque_body_B_Nm() const noexcept { return tau_Nm.head<3>(); }
  /// [N m] gimbal motor torques {M_alpha_x, M_beta_x, M_alpha_z, M_beta_z}.
  [[nodiscard]] Eigen::Vector4d gimbal_torque_Nm() const noexcept { return tau_Nm.tail<4>(); }
};

/// The constant law (model + gains); state is passed in, so one law serves replays.
class PidFeedforwardLaw {
 public:
  /// Copies the model. Throws std::invalid_argument naming "axes[i].<field>" for a negative or
  /// non-finite gain or a non-positive limit.
  PidFeedforwardLaw(const ThreeBodyModel& model, const PidFeedforwardConfig& config);

  /// One control tick: measurement at time k, command at time k, dt = t_k+1 - t_k [s].
  [[nodiscard]] ControlOutput update(PidFeedforwardState& state, const GeneralizedSetpoint& cmd,
                                     const GeneralizedMeasurement& meas,
                                     double dt_s) const noexcept;

  /// [N m] the feedforward alone: per the configured mode, from I_gs(q_cmd) and qdd_cmd.
  [[nodiscard]] Vector7d feedforward(const GeneralizedSetpoint& cmd) const noexcept;

  [[nodiscard]] const PidFeedforwardConfig& config() const noexcept { return config_; }
  [[nodiscard]] const ThreeBodyModel& model() const noexcept { return model_; }

 private:
  ThreeBodyModel model_;
  PidFeedforwardConfig config_;
};

}  // namespace hil::adcs::gou_li
