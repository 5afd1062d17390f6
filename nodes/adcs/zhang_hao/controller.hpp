#pragma once
/// @file controller.hpp
/// Mode logic of the seed-001 (Zhang & Hao) flight software: a passive state machine that runs
/// once per control period on the estimated state and sequences
///   damping (eq. 16) -> alignment (eqs. 24-25) -> jet_firing (eq. 26) -> maneuver (27-31)
///   -> hold
/// for the two-wheel, one-jet spacecraft, plus the pure six-jet damping baseline
///   six_jet (eqs. 1-15 every period) -> hold.
///
/// Modes (wheels / jets / leaves when, -> next):
///   idle        zero / none / a start_*() call
///   damping     eq. (16), gains d_i / none / t - t_entry >= damping_min_time and
///               |omega| <= damping_exit_rate -> alignment (-> "after" if |H| <= stop)
///   alignment   JetAlignment steering / none / |H| <= stop -> after;
///               is_aligned -> jet_firing
///   jet_firing  JetAlignment steering (holds the pointing) / JetFiring (eq. 26) /
///               |H| <= stop -> after; angle(m, H) > realign_angle -> alignment
///   maneuver    TwoAxisManeuver / none / the maneuver reaches its hold -> hold
///   hold        TwoAxisManeuver hold, or eq. (16) without a target / none /
///               the maneuver replans -> maneuver
///   six_jet     zero (jets only) / SixJetDamping / |H| <= stop -> hold
/// "after" is maneuver if a target was set (set_maneuver_target), else hold. "stop" is
/// firing.stop_momentum_Nms (six_jet.stop_momentum_Nms in six_jet). Transitions are taken at
/// the start of step() from that tick's inputs, at most one per tick, and the new mode's law
/// produces that tick's outputs. Angles and rates are compared with <= / > exactly as written,
/// so aligned_angle < realign_angle gives the firing/alignment pair a hysteresis band.
///
/// Time: t_s in the inputs is the estimate's time [s]; only the damping dwell uses it. Outputs
/// are for the coming control period: wheel torques held over it, each jet opened at its start
/// for its on-time.
///
/// Real-time note: step() allocates nothing, does not block and does not throw; all state is
/// fixed-size and created by the constructor, which validates the parameters and may throw
/// std::invalid_argument naming the field.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "nodes/adcs/zhang_hao/body_model.hpp"
#include "nodes/adcs/zhang_hao/jet_alignment.hpp"
#include "nodes/adcs/zhang_hao/jet_firing.hpp"
#include "nodes/adcs/zhang_hao/maneuver.hpp"

namespace hil::adcs::zhang_hao {

enum class Mode : std::uint8_t { idle, damping, alignment, jet_firing, maneuver, hold, six_jet };

/// Short lower-case name of a mode ("damping", ...), for logs and telemetry.
[[nodiscard]] const char* to_string(Mode mode) noexcept;

struct ZhangHaoParams {
  BodyModel body;
  double period_s = 0.1;  ///< [s] control period; firing.pulse and six_jet.pulse must match
  std::array<double, kWheelCount> damping_gain_Nms_per_rad{6.0, 6.0};  ///< d_i of eq. (16)
  double damping_exit_rate_rad_s = 2e-4;  ///< [rad/s] damping done below this |omega|
  double damping_min_time_s = 10.0;       ///< [s] least time in damping
  /// Steering; its jet_torque_B is overwritten with firing.jet_torque_B (one jet, one truth).
  AlignmentParams alignment;
  double realign_angle_rad = 0.05236;  ///< [rad] firing -> alignment above it (3 deg)
  /// [rad/s] a hold without a maneuver target is complete once |omega| <= this (the paper's
  /// damping accuracy, 4.0e-5 rad/s)
  double complete_rate_rad_s = 4e-5;
  JetFiringParams firing;
  SixJetParams six_jet;
  ManeuverParams maneuver;
};

/// Estimated state at the start of a control period.
struct ZhangHaoInputs {
  double t_s = 0.0;                                          ///< [s] time of the estimate
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();      ///< [rad/s] body rate
  Eigen::Quaterniond q_BN = Eigen::Quaterniond::Identity();  ///< attitude, v_N = R(q_BN) v_B
  std::array<double, kWheelCount> wheel_h_Nms{};             ///< [N m s] absolute rotor momenta
  std::array<bool, kSixJets> six_jet_available = SixJetDamping::kAllSixJets;  ///< six_jet: jets the FDIR lets fire
};

/// Commands for the coming control period, and what the logic saw.
struct ZhangHaoOutputs {
  Mode mode = Mode::idle;                             ///< mode that produced these commands
  std::array<double, kWheelCount> wheel_torque_Nm{};  ///< [N m] motor torques
  double jet_on_time_s = 0.0;                         ///< [s] the single jet
  std::array<double, kSixJets> six_jet_on_time_s{};   ///< [s] the six baseline jets
  Eigen::Vector3d H_B = Eigen::Vector3d::Zero();      ///< [N m s] total momentum estimate
  double misalignment_rad = 0.0;    ///< [rad] angle(m, H) in alignment / jet_firing, else 0
  double attitude_error_rad = 0.0;  ///< [rad] to the maneuver target in maneuver / hold
  /// In hold with nothing left to do: the maneuver done if a target was set, else
  /// |omega| <= complete_rate_rad_s.
  bool complete = false;
};

class ZhangHaoController {
 public:
  /// Validates every sub-law's parameters (their constructors) and: period_s > 0 and equal to
  /// firing.pulse.period_s and six_jet.pulse.period_s, damping gains > 0, damping_exit_rate
  /// > 0, damping_min_time >= 0, complete_rate > 0, realign_angle > alignment.aligned_angle, and
  /// firing.stop_momentum > half the jet's minimum impulse bit (below that the sequence could
  /// stall with momentum the jet cannot remove). Throws std::invalid_argument naming the field.
  explicit ZhangHaoController(const ZhangHaoParams& params);

  /// damping -> alignment -> jet_firing -> (maneuver) -> hold, from time t_s.
  void start_underactuated(double t_s) noexcept;
  /// six_jet -> hold, from time t_s.
  void start_six_jet(double t_s) noexcept;
  /// Straight to the maneuver (a spacecraft already at zero momentum), planned at the next
  /// step() from that step's attitude.
  void start_maneuver(double t_s, const Eigen::Quaterniond& q_target_BN) noexcept;
  /// Maneuver to this attitude once the momentum is removed (or now, if in hold).
  void set_maneuver_target(const Eigen::Quaterniond& q_target_BN) noexcept;
  void clear_maneuver_target() noexcept { has_target_ = false; }

  [[nodiscard]] ZhangHaoOutputs step(const ZhangHaoInputs& in) noexcept;

  [[nodiscard]] Mode mode() const noexcept { return mode_; }
  [[nodiscard]] double mode_entry_time_s() const noexcept { return mode_t0_s_; }
  [[nodiscard]] std::uint32_t transitions() const noexcept { return transitions_; }
  [[nodiscard]] const ZhangHaoParams& params() const noexcept { return params_; }
  [[nodiscard]] const TwoAxisManeuver& maneuver() const noexcept { return maneuver_; }

 private:
  void enter(Mode mode, double t_s) noexcept;
  [[nodiscard]] Mode after_momentum() const noexcept;
  [[nodiscard]] std::array<double, kWheelCount> damping_torque(
      const Eigen::Vector3d& omega) const noexcept;

  ZhangHaoParams params_;
  JetAlignment alignment_;
  JetFiring firing_;
  SixJetDamping six_jet_;
  TwoAxisManeuver maneuver_;
  Mode mode_ = Mode::idle;
  double mode_t0_s_ = 0.0;
  std::uint32_t transitions_ = 0;
  bool has_target_ = false;
  bool maneuver_pending_ = false;  // plan at the next step() from its attitude
  Eigen::Quaterniond q_target_BN_ = Eigen::Quaterniond::Identity();
};

}  // namespace hil::adcs::zhang_hao
