#include "nodes/adcs/zhang_hao/jet_alignment.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace hil::adcs::zhang_hao {

namespace {

double sat(double x) { return std::clamp(x, -1.0, 1.0); }

void require_positive(double v, const char* field) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("zhang_hao::AlignmentParams: ") + field +
                                ": must be finite and > 0");
  }
}

}  // namespace

bool is_aligned(const AlignmentParams& p, const Eigen::Vector3d& omega_BN_B,
                const Eigen::Vector3d& H_B) noexcept {
  if (H_B.norm() <= p.min_momentum_Nms) return true;
  const Eigen::Vector3d m = -p.jet_torque_B.normalized();
  return angle_between(m, H_B) <= p.aligned_angle_rad && omega_BN_B.norm() <= p.aligned_rate_rad_s;
}

JetAlignment::JetAlignment(const BodyModel& model, const AlignmentParams& params)
    : model_(validate(model)), params_(params) {
  const double n = params.jet_torque_B.norm();
  if (!(n > 0.0) || !std::isfinite(n)) {
    throw std::invalid_argument("zhang_hao::AlignmentParams: jet_torque_B: zero or not finite");
  }
  if (std::abs(params.jet_torque_B.z()) > 1e-6 * n) {
    throw std::invalid_argument(
        "zhang_hao::AlignmentParams: jet_torque_B: must lie in the body x-y plane (the wheel "
        "plane)");
  }
  require_positive(params.max_tilt_rad, "max_tilt_rad");
  if (params.max_tilt_rad > 1.2) {
    throw std::invalid_argument("zhang_hao::AlignmentParams: max_tilt_rad: must be <= 1.2 rad");
  }
  require_positive(params.azimuth_rate_per_s, "azimuth_rate_per_s");
  require_positive(params.tilt_gain_per_s, "tilt_gain_per_s");
  require_positive(params.roll_rate_rad_s, "roll_rate_rad_s");
  require_positive(params.roll_band_rad, "roll_band_rad");
  require_positive(params.roll_gain_band, "roll_gain_band");
  require_positive(params.max_rate_rad_s, "max_rate_rad_s");
  require_positive(params.rate_gain_Nms_per_rad, "rate_gain_Nms_per_rad");
  require_positive(params.wrap_hysteresis_rad, "wrap_hysteresis_rad");
  require_positive(params.aligned_angle_rad, "aligned_angle_rad");
  require_positive(params.aligned_rate_rad_s, "aligned_rate_rad_s");
  if (!(params.min_momentum_Nms >= 0.0)) {
    throw std::invalid_argument("zhang_hao::AlignmentParams: min_momentum_Nms: must be >= 0");
  }
  m_B_ = -params.jet_torque_B / n;
  m_B_.z() = 0.0;
  m_B_.normalize();
}

AlignmentOutput JetAlignment::step(const Eigen::Vector3d& omega,
                                   const Eigen::Vector3d& H) noexcept {
  constexpr double pi = std::numbers::pi;
  const AlignmentParams& p = params_;
  AlignmentOutput out;
  out.aligned = is_aligned(p, omega, H);
  const double H_norm = H.norm();
  if (!(H_norm > p.min_momentum_Nms)) {
    // No direction to align with: hold the rate at zero (eq. 16).
    out.wheel_torque_Nm =
        rate_tracking_torque(model_, p.rate_gain_Nms_per_rad, omega, Eigen::Vector3d::Zero());
    return out;
  }
  const Eigen::Vector3d u = H / H_norm;
  out.rotation = in_plane_rotation(m_B_, u);
  out.misalignment_rad = angle_between(m_B_, u);

  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d xp = m_B_, yp = ez.cross(m_B_);
  const double e = std::asin(std::clamp(u.z(), -1.0, 1.0));
  const double a = std::atan2(u.dot(yp), u.dot(xp));
  const Eigen::Vector3d n_par = std::cos(a) * xp + std::sin(a) * yp;
  const Eigen::Vector3d n_perp = ez.cross(n_par);

  const Eigen::Matrix3d& J = model_.J_B_kg_m2;
  const Eigen::Vector3d j(J(2, 0), J(2, 1), 0.0);
  const double Jzz = J(2, 2);
  const double gamma = j.dot(n_par) / Jzz, beta = j.dot(n_perp) / Jzz;
  const double a_t = std::remainder(a - beta * e, 2.0 * pi);

  if (std::abs(a_t) < pi - p.wrap_hysteresis_rad || latch_ == 0) latch_ = a_t >= 0.0 ? 1 : -1;
  const double c = H_norm / Jzz;
  const double K = p.azimuth_rate_per_s / (c + p.roll_rate_rad_s);
  const double e_des = latch_ * std::min(p.max_tilt_rad, K * std::abs(a_t));

  const double w_perp =
      std::clamp(p.tilt_gain_per_s * (e_des - e), -p.max_rate_rad_s, p.max_rate_rad_s);
  const double g = std::tan(std::clamp(e, -1.4, 1.4)) + gamma;
  const double w_par = -p.roll_rate_rad_s * sat(a_t / p.roll_band_rad) * sat(g / p.roll_gain_band);

  Eigen::Vector3d w = w_par * n_par + w_perp * n_perp;
  const double wn = w.norm();
  if (wn > p.max_rate_rad_s) w *= p.max_rate_rad_s / wn;
  out.omega_cmd_B = w;
  out.azimuth_rad = a_t;
  out.elevation_rad = e;
  out.wheel_torque_Nm = rate_tracking_torque(model_, p.rate_gain_Nms_per_rad, omega, w);
  return out;
}

}  // namespace hil::adcs::zhang_hao
