#include "nodes/dynamics/run_metrics.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace hil::dynamics {

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
}

RunMetrics::RunMetrics(std::optional<Eigen::Quaterniond> target_q_BN, SettleThresholds settle)
    : target_(target_q_BN), settle_(settle) {}

double RunMetrics::attitude_error_deg(const Eigen::Quaterniond& q_BN) const {
  return target_ ? q_BN.angularDistance(*target_) * kRadToDeg : 0.0;
}

void RunMetrics::start(const TickSample& initial) {
  first_ = last_ = initial;
  max_rate_ = initial.omega_BN_B.norm();
}

void RunMetrics::observe(const TickSample& s) {
  ext_impulse_N_ += s.ext_impulse_N;
  const double h0 = std::max(first_.H_N.norm(), 1e-12);
  // Conservation check that holds with jets firing too: H_N(t) = H_N(0) + external impulse.
  max_drift_ = std::max(max_drift_, (s.H_N - first_.H_N - ext_impulse_N_).norm() / h0);
  if (s.jet_impulse_Nms > 0.0 && !l1_over_l2_) {
    // Momentum in the body frame when firing starts (state at the start of this tick).
    const Eigen::Vector3d p = last_.H_B;
    l1_over_l2_ = p.norm() > 0.0 ? p.lpNorm<1>() / p.norm() : 1.0;
    l1_at_firing_Nms_ = p.lpNorm<1>();
  }
  jet_impulse_ += s.jet_impulse_Nms;
  max_rate_ = std::max(max_rate_, s.omega_BN_B.norm());
  const bool settled = (!target_ || attitude_error_deg(s.q_BN) < settle_.attitude_deg) &&
                       s.omega_BN_B.norm() * kRadToDeg < settle_.rate_deg_s;
  if (!settled) {
    settled_since_.reset();
  } else if (!settled_since_) {
    settled_since_ = s.t_s;
  }
  last_ = s;
}

void RunMetrics::write(node::MetricsFile& m, double wall_s) const {
  const double rate0 = first_.omega_BN_B.norm(), rate1 = last_.omega_BN_B.norm();
  m.metric("initial_rate_rad_s", rate0);
  m.metric("final_rate_rad_s", rate1);
  m.metric("final_rate_deg_s", rate1 * kRadToDeg);
  m.metric("max_rate_deg_s", max_rate_ * kRadToDeg);
  m.metric("rate_reduction", rate1 > 0.0 ? rate0 / rate1 : std::numeric_limits<double>::max());
  m.metric("momentum_drift_rel", max_drift_);
  m.metric("total_momentum_Nms", first_.H_N.norm());
  m.metric("residual_momentum_Nms", last_.H_N.norm());
  const double removed = first_.H_N.norm() - last_.H_N.norm();
  m.metric("momentum_removed_Nms", removed);
  m.metric("jet_impulse_Nms", jet_impulse_);
  if (jet_impulse_ > 0.0) m.metric("jet_efficiency", removed / jet_impulse_);
  if (l1_over_l2_) {
    // ||p||_1 / ||p||_2 of the body-frame momentum when firing starts: the fuel ratio a set of
    // pure +-x, +-y, +-z jets needs against one jet aligned with p. The impulse such a set
    // delivers is bounded below by ||p||_1.
    m.metric("l1_over_l2", *l1_over_l2_);
    m.metric("l1_bound_Nms", l1_at_firing_Nms_);
    if (l1_at_firing_Nms_ > 0.0) m.metric("jet_impulse_over_l1_bound", jet_impulse_ / l1_at_firing_Nms_);
  }
  // Body and rotors exchange momentum; with no external impulse what one loses the other takes.
  const Eigen::Vector3d d_body = last_.body_H_N - first_.body_H_N;
  const Eigen::Vector3d d_wheels = (last_.H_N - last_.body_H_N) - (first_.H_N - first_.body_H_N);
  m.metric("body_momentum_lost_Nms", first_.body_H_N.norm() - last_.body_H_N.norm());
  m.metric("wheel_momentum_gained_Nms",
           (last_.H_N - last_.body_H_N).norm() - (first_.H_N - first_.body_H_N).norm());
  m.metric("momentum_transfer_error_rel",
           d_body.norm() > 0.0 ? (d_body + d_wheels - ext_impulse_N_).norm() / d_body.norm() : 0.0);
  if (target_) {
    m.metric("final_attitude_error_deg", attitude_error_deg(last_.q_BN));
    m.metric("settle_time_s", settled_since_ ? *settled_since_ : std::numeric_limits<double>::max());
  }
  m.metric("sim_time_s", last_.t_s);
  m.metric("realtime_factor", wall_s > 0.0 ? last_.t_s / wall_s : 0.0);
}

}  // namespace hil::dynamics
