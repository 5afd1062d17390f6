#pragma once
/// @file run_metrics.hpp
/// What a run is judged on, computed from the plant's truth once per control tick: rates,
/// momentum bookkeeping (conservation up to the external torque impulse, what the jets removed
/// and delivered), attitude error against a target, settle time. The criteria of a scenario
/// refer to these names. Not real-time critical (one update per tick, no allocation).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "nodes/common/node_runtime.hpp"

namespace hil::dynamics {

/// The plant's state at the end of a tick, and what acted on it during the tick.
struct TickSample {
  double t_s = 0.0;                         ///< [s] sim time at the end of the tick
  Eigen::Quaterniond q_BN = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_BN_B = Eigen::Vector3d::Zero();  ///< [rad/s]
  Eigen::Vector3d H_B = Eigen::Vector3d::Zero();          ///< [N m s] total momentum, B
  Eigen::Vector3d H_N = Eigen::Vector3d::Zero();          ///< [N m s] total momentum, N
  Eigen::Vector3d body_H_N = Eigen::Vector3d::Zero();     ///< [N m s] body part (rotors locked), N
  Eigen::Vector3d ext_impulse_N = Eigen::Vector3d::Zero();  ///< [N m s] external torque impulse
                                                           ///< over this tick, N
  double jet_impulse_Nms = 0.0;  ///< [N m s] jets' torque-impulse magnitude over this tick
};

struct SettleThresholds {
  double attitude_deg = 1.0;  ///< settled when the attitude error stays below this
  double rate_deg_s = 0.1;    ///< and the rate stays below this
};

class RunMetrics {
 public:
  RunMetrics(std::optional<Eigen::Quaterniond> target_q_BN, SettleThresholds settle = {});

  void start(const TickSample& initial);
  void observe(const TickSample& s);

  /// Attitude error [deg] of q_BN against the target (0 without a target).
  [[nodiscard]] double attitude_error_deg(const Eigen::Quaterniond& q_BN) const;
  [[nodiscard]] double jet_impulse_Nms() const { return jet_impulse_; }

  /// Writes every metric into the node's metrics file.
  void write(node::MetricsFile& m, double wall_s) const;

 private:
  std::optional<Eigen::Quaterniond> target_;
  SettleThresholds settle_;
  TickSample first_, last_;
  Eigen::Vector3d ext_impulse_N_ = Eigen::Vector3d::Zero();
  double max_drift_ = 0.0;
  double jet_impulse_ = 0.0;
  std::optional<double> l1_over_l2_;
  double l1_at_firing_Nms_ = 0.0;
  std::optional<double> settled_since_;
  double max_rate_ = 0.0;
};

}  // namespace hil::dynamics
