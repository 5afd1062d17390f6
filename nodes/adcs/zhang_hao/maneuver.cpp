#include "nodes/adcs/zhang_hao/maneuver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace hil::adcs::zhang_hao {

namespace {

constexpr double kPi = std::numbers::pi;

void require_positive(double v, const char* field) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("zhang_hao::ManeuverParams: ") + field +
                                ": must be finite and > 0");
  }
}

Eigen::Vector3d in_plane(const Eigen::Vector3d& v, const Eigen::Vector3d& n) {
  return (v - v.dot(n) * n).normalized();
}

// The aligned body direction a and its in-plane companion c for a first axis choice.
void body_pair(BodyAxis axis, const Eigen::Vector3d& n, Eigen::Vector3d& a, Eigen::Vector3d& c) {
  if (axis == BodyAxis::x) {
    a = in_plane(Eigen::Vector3d::UnitX(), n);
    c = n.cross(a);
  } else {
    a = in_plane(Eigen::Vector3d::UnitY(), n);
    c = a.cross(n);
  }
}

Eigen::Quaterniond error_quaternion(const Eigen::Quaterniond& q_BN, const Eigen::Quaterniond& q_t) {
  Eigen::Quaterniond e = (q_BN.conjugate() * q_t).normalized();
  if (e.w() < 0.0) e.coeffs() = -e.coeffs();
  return e;
}

}  // namespace

double attitude_error_rad(const Eigen::Quaterniond& q_BN,
                          const Eigen::Quaterniond& q_target_BN) noexcept {
  const Eigen::Quaterniond e = error_quaternion(q_BN, q_target_BN);
  return 2.0 * std::atan2(e.vec().norm(), e.w());
}

TwoRotationPlan plan_two_rotations(const Eigen::Quaterniond& q_BN,
                                   const Eigen::Quaterniond& q_target_BN,
                                   const Eigen::Vector3d& n) noexcept {
  TwoRotationPlan plan;
  const Eigen::Quaterniond e = error_quaternion(q_BN, q_target_BN);
  plan.C_x_B = Eigen::Vector3d::UnitX().cross(e * Eigen::Vector3d::UnitX());
  plan.C_y_B = Eigen::Vector3d::UnitY().cross(e * Eigen::Vector3d::UnitY());

  Eigen::Vector3d ax, cx, ay, cy;
  body_pair(BodyAxis::x, n, ax, cx);
  body_pair(BodyAxis::y, n, ay, cy);
  plan.x_rotation = in_plane_rotation(ax, e * ax, n);
  plan.y_rotation = in_plane_rotation(ay, e * ay, n);
  // The paper: first align the body vector whose turn is smaller (x on a tie).
  const bool x_first = plan.x_rotation.angle_rad <= plan.y_rotation.angle_rad + 1e-9;
  plan.first_axis = x_first ? BodyAxis::x : BodyAxis::y;
  plan.first = x_first ? plan.x_rotation : plan.y_rotation;
  const Eigen::Vector3d& a = x_first ? ax : ay;
  const Eigen::Vector3d& c = x_first ? cx : cy;
  plan.first_body_axis_B = a;
  // After the first turn R1 the companion's target reads R1^T (e c) in body axes.
  const Eigen::AngleAxisd R1(plan.first.angle_rad, plan.first.axis_B);
  const Eigen::Vector3d c_target_after = R1.inverse() * (e * c);
  plan.second_angle_rad = signed_angle_about(a, c, c_target_after);
  plan.total_angle_rad = plan.first.angle_rad + std::abs(plan.second_angle_rad);
  return plan;
}

TwoAxisManeuver::TwoAxisManeuver(const BodyModel& model, const ManeuverParams& params)
    : model_(validate(model)), params_(params) {
  require_positive(params.max_rate_rad_s, "max_rate_rad_s");
  require_positive(params.max_accel_rad_s2, "max_accel_rad_s2");
  require_positive(params.angle_gain_per_s, "angle_gain_per_s");
  require_positive(params.cross_track_gain_per_s, "cross_track_gain_per_s");
  require_positive(params.hold_gain_per_s, "hold_gain_per_s");
  require_positive(params.rate_gain_Nms_per_rad, "rate_gain_Nms_per_rad");
  require_positive(params.stage_angle_rad, "stage_angle_rad");
  require_positive(params.stage_rate_rad_s, "stage_rate_rad_s");
  require_positive(params.done_angle_rad, "done_angle_rad");
  require_positive(params.done_rate_rad_s, "done_rate_rad_s");
  require_positive(params.replan_angle_rad, "replan_angle_rad");
  require_positive(params.wrap_hysteresis_rad, "wrap_hysteresis_rad");
  if (!(params.replan_angle_rad > params.done_angle_rad)) {
    throw std::invalid_argument(
        "zhang_hao::ManeuverParams: replan_angle_rad: must exceed done_angle_rad (hysteresis)");
  }
  if (params.max_replans < 0) {
    throw std::invalid_argument("zhang_hao::ManeuverParams: max_replans: must be >= 0");
  }
  n_B_ = params.use_wheel_rate_plane ? wheel_rate_plane_normal_B(model_) : Eigen::Vector3d::UnitZ();
}

void TwoAxisManeuver::start(const Eigen::Quaterniond& q_BN,
                            const Eigen::Quaterniond& q_target_BN) noexcept {
  q_target_BN_ = q_target_BN.normalized();
  replans_ = 0;
  replan(q_BN);
}

void TwoAxisManeuver::replan(const Eigen::Quaterniond& q_BN) noexcept {
  plan_ = plan_two_rotations(q_BN, q_target_BN_, n_B_);
  stage_ = ManeuverStage::first_rotation;
  direction_ = 0;
}

double TwoAxisManeuver::slew_rate(double angle) const noexcept {
  const double x = std::abs(angle);
  const double r = std::min({params_.max_rate_rad_s, std::sqrt(2.0 * params_.max_accel_rad_s2 * x),
                             params_.angle_gain_per_s * x});
  return std::copysign(r, angle);
}

double TwoAxisManeuver::latched(double angle) noexcept {
  if (std::abs(angle) > kPi - params_.wrap_hysteresis_rad && direction_ != 0 &&
      (angle > 0.0 ? 1 : -1) != direction_) {
    angle += 2.0 * kPi * direction_;  // the same turn, expressed in the direction being flown
  }
  if (direction_ == 0 || std::abs(angle) <= kPi - params_.wrap_hysteresis_rad) {
    direction_ = angle >= 0.0 ? 1 : -1;
  }
  return angle;
}

ManeuverOutput TwoAxisManeuver::step(const Eigen::Vector3d& omega,
                                     const Eigen::Quaterniond& q_BN) noexcept {
  const ManeuverParams& p = params_;
  ManeuverOutput out;
  const Eigen::Quaterniond e = error_quaternion(q_BN, q_target_BN_);
  out.attitude_error_rad = 2.0 * std::atan2(e.vec().norm(), e.w());
  const double rate = omega.norm();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();

  Eigen::Vector3d a, c;
  body_pair(plan_.first_axis, n_B_, a, c);
  const Eigen::Vector3d b = e * a;  // where a must point, in present body axes

  if (stage_ == ManeuverStage::first_rotation) {
    const Eigen::Vector3d& q = plan_.first.axis_B;
    const double theta = latched(signed_angle_about(q, a, b));
    const double cross = b.dot(q) - a.dot(q);
    const Eigen::Vector3d q_perp = n_B_.cross(q);
    w = slew_rate(theta) * q + std::clamp(p.cross_track_gain_per_s * cross * b.dot(n_B_),
                                          -p.max_rate_rad_s, p.max_rate_rad_s) *
                                   q_perp;
    out.stage_remaining_rad = theta;
    if (rate <= p.stage_rate_rad_s) {
      if (angle_between(a, b) <= p.stage_angle_rad) {
        stage_ = ManeuverStage::second_rotation;
        direction_ = 0;
      } else if (std::abs(theta) <= p.stage_angle_rad && replans_ < p.max_replans) {
        ++replans_;  // spent the turn but off the circle: plan again from here
        replan(q_BN);
      }
    }
  }
  if (stage_ == ManeuverStage::second_rotation) {
    const Eigen::Vector3d c_target = e * c;
    const double phi = latched(signed_angle_about(a, c, c_target));
    const Eigen::Vector3d p_axis = n_B_.cross(a);
    w = slew_rate(phi) * a +
        std::clamp(-p.hold_gain_per_s * b.dot(n_B_), -p.max_rate_rad_s, p.max_rate_rad_s) * p_axis;
    out.stage_remaining_rad = phi;
    if (std::abs(phi) <= p.stage_angle_rad && rate <= p.stage_rate_rad_s) {
      stage_ = ManeuverStage::hold;
    }
  }
  if (stage_ == ManeuverStage::hold) {
    const double vn = e.vec().norm();
    const Eigen::Vector3d delta =
        vn > 0.0 ? Eigen::Vector3d(out.attitude_error_rad * e.vec() / vn) : Eigen::Vector3d::Zero();
    w = p.hold_gain_per_s * (delta - delta.dot(n_B_) * n_B_);
    out.stage_remaining_rad = out.attitude_error_rad;
    if (out.attitude_error_rad > p.replan_angle_rad && replans_ < p.max_replans) {
      ++replans_;
      replan(q_BN);
      // Fly the new plan from the next tick; this tick holds the rate.
      w.setZero();
    }
    out.done = stage_ == ManeuverStage::hold && out.attitude_error_rad <= p.done_angle_rad &&
               rate <= p.done_rate_rad_s;
  }

  const double wn = w.norm();
  if (wn > p.max_rate_rad_s) w *= p.max_rate_rad_s / wn;
  out.omega_cmd_B = w;
  out.stage = stage_;
  out.first_axis = plan_.first_axis;
  out.wheel_torque_Nm = rate_tracking_torque(model_, p.rate_gain_Nms_per_rad, omega, w);
  return out;
}

}  // namespace hil::adcs::zhang_hao
