#pragma once
/// @file jet_alignment.hpp
/// Jet alignment with the wheels, seed 001 (Zhang & Hao) eqs. (24)-(25): turn the body, using
/// only the two x-y wheels, until the single jet's torque points against the total angular
/// momentum H, so that one jet removes H at the fuel cost |H|/|tau| (eq. 13-15).
///
/// Geometry (eq. 24): m = -tau_jet/|tau_jet| is the jet's "reverse torque" direction (the
/// paper's m, body x in its example: jet on +y, torque along -x). The turn that carries m onto
/// u = H/|H| about an axis q in the x-y plane is in_plane_rotation(m, u): axis q and angle.
/// It is reported for telemetry; it is the exact path only while H = 0.
///
/// Why the command is not a slew about that fixed q: while H != 0 (and it is about 5 N m s
/// after damping in the test scenario) turning the body about an in-plane axis tips H out of
/// the wheel plane; the body must then carry H_z itself and spins about z at
/// omega_z = (H_z - J_zx omega_x - J_zy omega_y) / J_zz, which is of the order of the slew rate
/// or larger (|H|/J_zz = 0.02 rad/s there). A PD slew about q computed afresh every tick then
/// circles without converging on the gyrostat plant, so the law below steers the direction
/// of H in the body instead, with the gyroscopic term included. Its every command is still a
/// rotation about an axis in the x-y plane (the rate about z is never commanded).
///
/// Steering law. In the frame x' = m, y' = e_z x m, z' = e_z, write u by azimuth a and
/// elevation e. Let n_par = cos a x' + sin a y' (the in-plane direction of u) and
/// n_perp = e_z x n_par. With the in-plane rate w = w_par n_par + w_perp n_perp the kinematics
/// du/dt = u x omega give exactly
///   de/dt = w_perp,
///   da/dt = tan(e) w_par - omega_z,
/// omega_z as above. Writing gamma = j.n_par/J_zz, beta = j.n_perp/J_zz (j = (J_zx, J_zy, 0))
/// and a~ = a - beta e,
///   da~/dt = g(e) w_par - c sin(e),   g(e) = tan(e) + gamma,   c = |H|/J_zz.
/// The azimuth moves only when H is tilted out of the wheel plane (e != 0), either by the
/// gyroscopic drift -c sin(e) or by rolling about n_par. The commands are
///   e_des  = s min(E, K |a~|),   K = lambda / (c + v_roll)        (tilt toward the target)
///   w_perp = clip(k_e (e_des - e), +-w_max)                        (elevation loop)
///   w_par  = -v_roll sat(a~/a_roll) sat(g/g_band)                  (roll, always helps)
/// with s = sign(a~), latched while |a~| > pi - hysteresis so that the direction of travel
/// does not chatter where a~ wraps at +-pi. With the tilt and roll unsaturated,
/// da~/dt ~ -(c + v_roll) e, so the azimuth loop is about d2a~/dt2 + k_e da~/dt +
/// lambda k_e a~ = 0 whatever |H| (damping ratio 0.5 sqrt(k_e/lambda) = 0.65 by default).
/// At the target (u = m, omega = 0) every term is zero: the wheels command zero torque. The
/// wheel torques follow from the rate loop rate_tracking_torque(omega, omega_cmd) (eq. 16 on
/// the rate error).
///
/// Real-time note: step() allocates nothing, does not block and does not throw. The
/// constructor validates and may throw std::invalid_argument.

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "nodes/adcs/zhang_hao/body_model.hpp"
#include "nodes/adcs/zhang_hao/in_plane_rotation.hpp"

namespace hil::adcs::zhang_hao {

struct AlignmentParams {
  /// [N m] the single jet's torque on the body (only its direction matters here); must lie in
  /// the body x-y plane. Paper: jet on +y, torque along -x.
  Eigen::Vector3d jet_torque_B{-1.0, 0.0, 0.0};
  double max_tilt_rad = 0.5236;         ///< [rad] E, largest elevation commanded (30 deg)
  double azimuth_rate_per_s = 0.03;     ///< [1/s] lambda, azimuth convergence rate
  double tilt_gain_per_s = 0.05;        ///< [1/s] k_e, elevation loop gain
  double roll_rate_rad_s = 0.003;       ///< [rad/s] v_roll, roll rate about n_par
  double roll_band_rad = 0.01745;       ///< [rad] a_roll, roll fades out inside it (1 deg)
  double roll_gain_band = 0.05;         ///< g_band, roll sign fades near g = 0
  double max_rate_rad_s = 0.01;         ///< [rad/s] w_max, limit on |omega_cmd|
  double rate_gain_Nms_per_rad = 60.0;  ///< [N m s/rad] wheel rate-loop gain
  double wrap_hysteresis_rad = 0.1745;  ///< [rad] latch band at a~ = +-pi (10 deg)
  double aligned_angle_rad = 0.01745;   ///< [rad] aligned: angle(m, H) below this (1 deg)
  double aligned_rate_rad_s = 1e-3;     ///< [rad/s] aligned: |omega| below this
  double min_momentum_Nms = 1e-9;       ///< [N m s] below it H has no direction: hold rate
};

struct AlignmentOutput {
  std::array<double, kWheelCount> wheel_torque_Nm{};      ///< [N m] motor torque commands
  Eigen::Vector3d omega_cmd_B = Eigen::Vector3d::Zero();  ///< [rad/s] commanded in-plane rate
  InPlaneRotation rotation;       ///< eq. (24): axis q in x-y and angle carrying m onto H
  double misalignment_rad = 0.0;  ///< [rad] angle between m and H (0 when H = 0)
  double azimuth_rad = 0.0;       ///< [rad] a~ above
  double elevation_rad = 0.0;     ///< [rad] e above
  bool aligned = false;           ///< is_aligned() of this step's inputs
};

/// Aligned predicate: |H| <= min_momentum, or angle(m, H) <= aligned_angle and
/// |omega| <= aligned_rate.
[[nodiscard]] bool is_aligned(const AlignmentParams& p, const Eigen::Vector3d& omega_BN_B,
                              const Eigen::Vector3d& H_B) noexcept;

/// The steering law as a small passive state machine (its only state is the wrap latch).
class JetAlignment {
 public:
  /// Throws std::invalid_argument naming the field for a bad model (validate()), a zero or
  /// out-of-plane jet torque (|z| > 1e-6 of its norm), or a non-positive gain, rate or band.
  JetAlignment(const BodyModel& model, const AlignmentParams& params);

  /// Forget the wrap latch (call on entering the alignment mode).
  void reset() noexcept { latch_ = 0; }

  /// One control tick: body rate [rad/s] and total momentum H_B [N m s], both body frame.
  [[nodiscard]] AlignmentOutput step(const Eigen::Vector3d& omega_BN_B,
                                     const Eigen::Vector3d& H_B) noexcept;

  [[nodiscard]] const AlignmentParams& params() const noexcept { return params_; }
  /// Unit reverse-torque direction m = -tau/|tau|.
  [[nodiscard]] const Eigen::Vector3d& m_B() const noexcept { return m_B_; }

 private:
  BodyModel model_;
  AlignmentParams params_;
  Eigen::Vector3d m_B_;
  std::int8_t latch_ = 0;  // travel direction sign of a~ (0: not chosen yet)
};

}  // namespace hil::adcs::zhang_hao
