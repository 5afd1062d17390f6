#pragma once
/// @file jet_firing.hpp
/// Jet firing, seed 001 (Zhang & Hao) eq. (26), T_jet = -xi H, realised by an on/off valve, and
/// the six-jet direct-damping baseline of the paper's section 3.
///
/// Pulse-width modulation. A jet of torque magnitude |tau| open for t seconds in a control
/// period T delivers the mean torque |tau| t / T. The valve opens at the start of the period
/// for the commanded on-time. Achievable on-times form the set
///   A = {0} U {t_min + k r : k = 0, 1, ...,  t_min + k r <= t_max}
/// (t_min minimum on-time, r the on-time resolution, t_max <= T the longest pulse allowed in a
/// period; r = 0 means any on-time in [t_min, t_max]).
/// Rounding rule: the demanded on-time d (request + carried residual) is rounded to the NEAREST
/// element of A; an exact tie goes to the SHORTER pulse (never over-deliver on a tie); d above
/// the largest element gives the largest. The residual d - t is carried into the next
/// period's demand, so over any run (no cap binding) the delivered on-time equals the requested
/// on-time to within one rounding step (sigma-delta modulation): no impulse is lost to quantisation
/// or to the per-period limit, it is only delayed.
///
/// Single jet (eq. 26): the jet can only push along tau; the part of -xi H it can realise is
/// the component along tau, so with m = -tau/|tau| and h_m = H . m (the momentum the jet can
/// remove) the request per period is
///   t_req = xi h_m T / |tau|     (h_m > 0; nothing if h_m <= 0)
/// and, because a single jet cannot undo an overshoot, the demand is capped at h_m/|tau|: the
/// remaining along-jet momentum after a pulse is at least -|tau| t_min / 2. Terminal floor
/// (optional, on by default): while h_m >= |tau| t_min / 2 the request is at least
/// min(t_min, h_m/|tau|), so the last few minimum impulse bits are fired in consecutive periods
/// instead of waiting ~1/(xi T) periods each for the proportional demand to accumulate.
/// Stop condition: done when |H| <= stop_momentum; the carry is then cleared.
///
/// Six jets (the paper's baseline, +-x, +-y, +-z): every period select_jets() (eqs. 1-15) gives
/// the on-times that would remove the whole current H; they are scaled by one common factor
/// so that none exceeds t_max (the delivered impulse keeps the direction of the plan), and each
/// jet has its own modulator, capped at its planned on-time. For axis jets of equal torque the
/// total impulse is the L1 norm |H_x| + |H_y| + |H_z|, against |H| for the single aligned jet.
///
/// Real-time note: modulate(), step() allocate nothing, do not block and do not throw.
/// Constructors validate and may throw std::invalid_argument.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <limits>

#include "nodes/adcs/zhang_hao/jet_selection.hpp"

namespace hil::adcs::zhang_hao {

struct PulseParams {
  double period_s = 0.1;        ///< [s] T, the control period
  double min_on_time_s = 1e-3;  ///< [s] t_min > 0, shortest valve pulse
  double resolution_s = 1e-3;   ///< [s] r >= 0, on-time grid step (0: continuous)
  double max_on_time_s = 0.1;   ///< [s] t_max in [t_min, T], longest pulse per period
};

/// Sigma-delta pulse modulator for one valve. State: the carried residual.
class PulseModulator {
 public:
  /// Throws std::invalid_argument naming the field if period <= 0, t_min <= 0, r < 0,
  /// t_max < t_min or t_max > period (or any is not finite).
  explicit PulseModulator(const PulseParams& params);

  /// Nearest achievable on-time to d under the rounding rule above (no state).
  [[nodiscard]] double quantise(double demand_s) const noexcept;

  /// One period: demand = min(request + carry, cap); returns quantise(demand) and carries
  /// demand - on-time. A negative demand (after over-delivery) fires nothing and is carried.
  [[nodiscard]] double modulate(double request_s,
                                double cap_s = std::numeric_limits<double>::infinity()) noexcept;

  void reset() noexcept { carry_s_ = 0.0; }
  [[nodiscard]] double carry_s() const noexcept { return carry_s_; }
  [[nodiscard]] const PulseParams& params() const noexcept { return params_; }

 private:
  PulseParams params_;
  double carry_s_ = 0.0;
};

struct JetFiringParams {
  Eigen::Vector3d jet_torque_B{-2.0, 0.0, 0.0};  ///< [N m] torque of the open jet on the body
  double gain_per_s = 0.01;                      ///< [1/s] xi of eq. (26)
  double stop_momentum_Nms = 5e-4;               ///< [N m s] done when |H| <= this
  bool terminal_floor = true;  ///< request at least one minimum pulse near the end
  PulseParams pulse;
};

struct JetFiringOutput {
  double on_time_s = 0.0;      ///< [s] valve on-time for the coming period
  double request_s = 0.0;      ///< [s] eq. (26) request before modulation
  double along_jet_Nms = 0.0;  ///< [N m s] h_m = H . m, momentum the jet can remove
  bool done = false;           ///< |H| <= stop_momentum
};

/// Eq. (26) for the single jet.
class JetFiring {
 public:
  /// Throws std::invalid_argument naming the field for a zero or non-finite torque,
  /// gain <= 0, gain T >= 1 (the request would exceed the momentum), stop_momentum <= 0 or a
  /// bad PulseParams.
  explicit JetFiring(const JetFiringParams& params);

  void reset() noexcept { modulator_.reset(); }
  /// One control tick with the current total momentum estimate H_B [N m s].
  [[nodiscard]] JetFiringOutput step(const Eigen::Vector3d& H_B) noexcept;
  [[nodiscard]] const JetFiringParams& params() const noexcept { return params_; }
  /// [N m s] the minimum angular-impulse bit |tau| t_min.
  [[nodiscard]] double minimum_impulse_bit_Nms() const noexcept;

 private:
  JetFiringParams params_;
  PulseModulator modulator_;
  double torque_Nm_ = 0.0;
  Eigen::Vector3d m_B_;
};

inline constexpr std::size_t kSixJets = 6;

struct SixJetParams {
  /// [N m] torques of the six jets on the body, default +x, -x, +y, -y, +z, -z at 2 N m.
  std::array<Eigen::Vector3d, kSixJets> jet_torque_B{
      Eigen::Vector3d(2, 0, 0),  Eigen::Vector3d(-2, 0, 0), Eigen::Vector3d(0, 2, 0),
      Eigen::Vector3d(0, -2, 0), Eigen::Vector3d(0, 0, 2),  Eigen::Vector3d(0, 0, -2)};
  double stop_momentum_Nms = 5e-4;  ///< [N m s] done when |H| <= this
  PulseParams pulse;                ///< max_on_time_s is the per-period limit of every jet
};

struct SixJetOutput {
  std::array<double, kSixJets> on_time_s{};            ///< [s] per jet, for the coming period
  JetSelectionStatus status = JetSelectionStatus::ok;  ///< of this period's plan
  double planned_total_s = 0.0;  ///< [s] on-time the plan needs to remove all of H
  bool done = false;             ///< |H| <= stop_momentum
};

/// The direct six-jet damping baseline.
class SixJetDamping {
 public:
  /// Throws std::invalid_argument naming the field for a non-finite or zero jet torque,
  /// stop_momentum <= 0 or a bad PulseParams.
  explicit SixJetDamping(const SixJetParams& params);

  void reset() noexcept;
  /// The jets' plan for the coming period, among the `available` ones (an isolated jet is not);
  /// momentum the available jets cannot remove gives `infeasible` and no firing.
  [[nodiscard]] SixJetOutput step(const Eigen::Vector3d& H_B,
                                  const std::array<bool, kSixJets>& available = kAllSixJets) noexcept;
  static constexpr std::array<bool, kSixJets> kAllSixJets{true, true, true, true, true, true};
  [[nodiscard]] const SixJetParams& params() const noexcept { return params_; }

 private:
  SixJetParams params_;
  std::array<PulseModulator, kSixJets> modulators_;
};

}  // namespace hil::adcs::zhang_hao
