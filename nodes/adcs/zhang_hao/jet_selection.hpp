#pragma once
/// @file jet_selection.hpp
/// Fuel-optimal jet selection, seed 001 (Zhang & Hao) section 1.1, eqs. (1)-(15).
///
/// n jets; jet i, open for dt_i seconds, removes dt_i m_i of angular momentum, where m_i
/// [N m s per second of on-time = N m] is "the reverse of the angular momentum the jet produces
/// per unit time" (the paper's wording): m_i = -tau_i, tau_i the jet's torque on the body, body
/// frame. Removing the momentum p [N m s] with least propellant is the linear programme
///   minimise f = sum_i dt_i   subject to   sum_i dt_i m_i = p,  dt_i >= 0     (eqs. 1-2)
/// (propellant is proportional to total on-time when the jets have the same thrust).
///
/// Fixed attitude (eqs. 3-12): the optimum is a basic solution, at most three jets with
/// linearly independent m_j, m_k, m_l (eq. 3-4); eqs. (6)-(12) show it is optimal exactly when
/// every other jet's coordinates in that basis sum to at most 1. select_jets() solves the LP
/// exactly by enumerating every linearly independent support of 1, 2 or 3 jets (at most
/// C(16,3) = 560 3x3 solves), solving it, and keeping the cheapest non-negative solution. Every
/// basic feasible solution is one of these, and a bounded feasible LP attains its optimum at one,
/// so the result is the LP optimum; coplanar or collinear jet sets (rank < 3) are handled by the
/// 1- and 2-jet supports. If no support reproduces p, p is outside the cone of the m_i: the
/// status says `infeasible` and no jet fires.
///
/// Free attitude (eqs. 13-15): |p| = |sum dt_i m_i| <= max_i |m_i| sum dt_i, so no jet set can
/// remove p in less than |p| / |m_max| seconds, and one jet achieves it once the spacecraft is
/// turned so that the strongest jet's m_max points along p (the momentum is fixed in inertial
/// space, the attitude is not). optimal_attitude() gives that turn.
///
/// Real-time note: pure, no allocation, no exceptions, bounded time (n <= kMaxJets).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace hil::adcs::zhang_hao {

/// Largest jet set select_jets() accepts.
inline constexpr std::size_t kMaxJets = 16;

enum class JetSelectionStatus : std::uint8_t {
  ok,             ///< optimum found (p = 0 gives all on-times zero, no active jet)
  infeasible,     ///< p is not in the cone {sum dt_i m_i, dt_i >= 0}: the jets cannot remove it
  invalid_input,  ///< no jets, more than kMaxJets, or a non-finite m_i or p
};

/// Result of select_jets().
struct JetSelection {
  JetSelectionStatus status = JetSelectionStatus::invalid_input;
  std::array<double, kMaxJets> on_time_s{};  ///< [s] dt_i for every jet (0 if unused)
  std::array<std::size_t, 3> active{};       ///< indices of the jets with dt_i > 0
  std::size_t active_count = 0;              ///< 0..3
  double total_on_time_s = 0.0;              ///< [s] f = sum dt_i
  double residual_Nms = 0.0;                 ///< [N m s] |sum dt_i m_i - p| of the answer
};

/// Tolerances of select_jets(); the defaults suit jet sets whose |m_i| are within a few orders
/// of magnitude of each other.
struct JetSelectionTolerances {
  /// Supports whose |det| (3 jets) or |m_j x m_k| (2 jets) is below this fraction of the
  /// product of the norms are treated as linearly dependent.
  double independence = 1e-10;
  /// A candidate is accepted when |sum dt m - p| <= this x (|p| + max|m_i| f): p is in its span
  /// and its coefficients are non-negative up to rounding.
  double residual = 1e-9;
};

/// Exact LP optimum of eqs. (1)-(2) for jets m (body frame, [N m]) and momentum p [N m s].
/// Ties between supports of equal cost (within 1e-12 relative) go to the smaller support, then
/// to the lower jet indices.
[[nodiscard]] JetSelection select_jets(std::span<const Eigen::Vector3d> m_B,
                                       const Eigen::Vector3d& p_B,
                                       const JetSelectionTolerances& tol = {}) noexcept;

/// Convenience for damping: the jets' torques tau_i on the body [N m] and the momentum H_B to
/// remove; calls select_jets(m_i = -tau_i, p = H_B).
[[nodiscard]] JetSelection select_jets_to_remove(std::span<const Eigen::Vector3d> torque_B,
                                                 const Eigen::Vector3d& H_B,
                                                 const JetSelectionTolerances& tol = {}) noexcept;

/// The globally optimal attitude change of eqs. (13)-(15).
struct AttitudeChoice {
  bool valid = false;   ///< false for no jets, a zero strongest jet, or p = 0
  std::size_t jet = 0;  ///< index of the strongest jet (lowest index on a tie)
  /// Body rotation, in body axes, that turns m_max onto p: R(q_turn) m_max/|m_max| = p/|p|. It
  /// is the shortest such rotation (angle = angle between m_max and p; for antiparallel vectors
  /// a half turn about an axis perpendicular to m_max).
  Eigen::Quaterniond q_turn = Eigen::Quaterniond::Identity();
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitX();  ///< unit rotation axis of q_turn
  double angle_rad = 0.0;                             ///< [rad] in [0, pi]
  /// Attitude to turn to: q_BN_target = q_BN (x) q_turn. There the momentum reads
  /// |p| m_max/|m_max| in body axes.
  Eigen::Quaterniond q_target_BN = Eigen::Quaterniond::Identity();
  double on_time_s = 0.0;  ///< [s] |p| / |m_max|, the single jet's on-time there
};

/// Eqs. (13)-(15) for jets m (body frame, [N m]), momentum p_B [N m s] at attitude q_BN.
[[nodiscard]] AttitudeChoice optimal_attitude(std::span<const Eigen::Vector3d> m_B,
                                              const Eigen::Vector3d& p_B,
                                              const Eigen::Quaterniond& q_BN) noexcept;

}  // namespace hil::adcs::zhang_hao
