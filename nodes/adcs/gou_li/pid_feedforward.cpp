#include "nodes/adcs/gou_li/pid_feedforward.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::adcs::gou_li {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument("controller parameter '" + field + "': " + why);
}

void check_gain(const std::string& field, double g) {
  if (!std::isfinite(g) || g < 0.0) fail(field, "must be zero or positive and finite");
}

void check_limit(const std::string& field, double l) {
  if (std::isnan(l) || l <= 0.0) fail(field, "must be positive (+inf allowed)");
}

void check_positive(const std::string& field, double v) {
  if (!std::isfinite(v) || v <= 0.0) fail(field, "must be positive and finite");
}

}  // namespace

std::array<PidAxisGains, kDof> design_gains(const Vector7d& axis_inertia_kg_m2,
                                            const GainDesign& d) {
  check_positive("body_bandwidth_rad_s", d.body_bandwidth_rad_s);
  check_positive("antenna_bandwidth_rad_s", d.antenna_bandwidth_rad_s);
  check_positive("damping_ratio", d.damping_ratio);
  check_gain("integral_pole_ratio", d.integral_pole_ratio);
  check_limit("body_torque_limit_Nm", d.body_torque_limit_Nm);
  check_limit("gimbal_torque_limit_Nm", d.gimbal_torque_limit_Nm);
  if (!(d.integral_limit_fraction > 0.0 && d.integral_limit_fraction <= 1.0)) {
    fail("integral_limit_fraction", "must be in (0, 1]");
  }
  std::array<PidAxisGains, kDof> g{};
  for (int i = 0; i < kDof; ++i) {
    const double J = axis_inertia_kg_m2(i);
    check_positive("axis_inertia_kg_m2[" + std::to_string(i) + "]", J);
    const bool body = i < kAlphaX;
    const double w = body ? d.body_bandwidth_rad_s : d.antenna_bandwidth_rad_s;
    const double z = d.damping_ratio;
    const double c = d.integral_pole_ratio;
    PidAxisGains& a = g[static_cast<std::size_t>(i)];
    a.kd_Nm_s_per_rad = J * (2.0 * z + c) * w;
    a.kp_Nm_per_rad = J * (1.0 + 2.0 * z * c) * w * w;
    a.ki_Nm_per_rad_s = J * c * w * w * w;
    a.output_limit_Nm = body ? d.body_torque_limit_Nm : d.gimbal_torque_limit_Nm;
    a.integral_limit_Nm = d.integral_limit_fraction * a.output_limit_Nm;
  }
  return g;
}

Vector7d nominal_axis_inertia(const ThreeBodyModel& model, const Vector7d& q_nominal,
                              InertiaModel kind) {
  return model.inertia(q_nominal, kind).diagonal();
}

PidFeedforwardLaw::PidFeedforwardLaw(const ThreeBodyModel& model,
                                     const PidFeedforwardConfig& config)
    : model_(model), config_(config) {
  for (std::size_t i = 0; i < config_.axes.size(); ++i) {
    const std::string p = "axes[" + std::to_string(i) + "].";
    const PidAxisGains& a = config_.axes[i];
    check_gain(p + "kp_Nm_per_rad", a.kp_Nm_per_rad);
    check_gain(p + "ki_Nm_per_rad_s", a.ki_Nm_per_rad_s);
    check_gain(p + "kd_Nm_s_per_rad", a.kd_Nm_s_per_rad);
    check_limit(p + "integral_limit_Nm", a.integral_limit_Nm);
    check_limit(p + "output_limit_Nm", a.output_limit_Nm);
  }
}

Vector7d PidFeedforwardLaw::feedforward(const GeneralizedSetpoint& cmd) const noexcept {
  if (config_.feedforward == Feedforward::kOff) return Vector7d::Zero();
  const Matrix7d M = model_.inertia(cmd.q_rad, config_.feedforward_model);
  if (config_.feedforward == Feedforward::kDiagonal) {
    return M.diagonal().cwiseProduct(cmd.qdd_rad_s2);  // D sigma_c''
  }
  return M * cmd.qdd_rad_s2;  // (D + U) sigma_c''
}

ControlOutput PidFeedforwardLaw::update(PidFeedforwardState& state, const GeneralizedSetpoint& cmd,
                                        const GeneralizedMeasurement& meas,
                                        double dt_s) const noexcept {
  ControlOutput out;
  if (!cmd.q_rad.allFinite() || !cmd.qd_rad_s.allFinite() || !cmd.qdd_rad_s2.allFinite() ||
      !meas.q_rad.allFinite() || !meas.qd_rad_s.allFinite() || !state.integral_Nm.allFinite()) {
    out.status = ControlStatus::kNonFiniteInput;
    return out;  // zero torque: the safe output of a torque-commanded axis
  }
  const bool integrate = std::isfinite(dt_s) && dt_s > 0.0;
  if (!integrate) out.status = ControlStatus::kBadTimeStep;

  out.error_rad = cmd.q_rad - meas.q_rad;
  out.error_rate_rad_s = cmd.qd_rad_s - meas.qd_rad_s;
  out.feedforward_Nm = feedforward(cmd);

  for (int i = 0; i < kDof; ++i) {
    const PidAxisGains& g = config_.axes[static_cast<std::size_t>(i)];
    const double e = out.error_rad(i);
    double& integral = state.integral_Nm(i);
    out.pid_Nm(i) = g.kp_Nm_per_rad * e + g.kd_Nm_s_per_rad * out.error_rate_rad_s(i) + integral;
    const double u = out.pid_Nm(i) + out.feedforward_Nm(i);
    const double lim = g.output_limit_Nm;
    out.tau_Nm(i) = std::clamp(u, -lim, lim);
    out.saturated[static_cast<std::size_t>(i)] = u > lim || u < -lim;
    if (!integrate) continue;
    const double increment = g.ki_Nm_per_rad_s * e * dt_s;
    // Conditional integration: never integrate further into a saturated output.
    const bool winds_up = (u > lim && increment > 0.0) || (u < -lim && increment < 0.0);
    if (!winds_up) {
      integral = std::clamp(integral + increment, -g.integral_limit_Nm, g.integral_limit_Nm);
    }
  }
  return out;
}

}  // namespace hil::adcs::gou_li
