#include "nodes/adcs/zhang_hao/controller.hpp"

#include <cmath>
#include <span>
#include <stdexcept>
#include <string>

#include "nodes/adcs/damping_law.hpp"

namespace hil::adcs::zhang_hao {

namespace {

[[noreturn]] void fail(const std::string& field, const char* what) {
  throw std::invalid_argument("zhang_hao::ZhangHaoParams: " + field + ": " + what);
}

// The alignment law always steers the jet the controller fires.
ZhangHaoParams normalised(const ZhangHaoParams& p) {
  ZhangHaoParams q = p;
  q.body = validate(p.body);
  q.alignment.jet_torque_B = p.firing.jet_torque_B;
  return q;
}

}  // namespace

const char* to_string(Mode mode) noexcept {
  switch (mode) {
    case Mode::idle:
      return "idle";
    case Mode::damping:
      return "damping";
    case Mode::alignment:
      return "alignment";
    case Mode::jet_firing:
      return "jet_firing";
    case Mode::maneuver:
      return "maneuver";
    case Mode::hold:
      return "hold";
    case Mode::six_jet:
      return "six_jet";
  }
  return "unknown";
}

ZhangHaoController::ZhangHaoController(const ZhangHaoParams& params)
    : params_(normalised(params)),
      alignment_(params_.body, params_.alignment),
      firing_(params_.firing),
      six_jet_(params_.six_jet),
      maneuver_(params_.body, params_.maneuver) {
  const ZhangHaoParams& p = params_;
  if (!(p.period_s > 0.0) || !std::isfinite(p.period_s)) fail("period_s", "must be finite and > 0");
  if (std::abs(p.firing.pulse.period_s - p.period_s) > 1e-12 * p.period_s) {
    fail("firing.pulse.period_s", "must equal period_s");
  }
  if (std::abs(p.six_jet.pulse.period_s - p.period_s) > 1e-12 * p.period_s) {
    fail("six_jet.pulse.period_s", "must equal period_s");
  }
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    if (!(p.damping_gain_Nms_per_rad[i] > 0.0) || !std::isfinite(p.damping_gain_Nms_per_rad[i])) {
      fail("damping_gain_Nms_per_rad[" + std::to_string(i) + "]", "must be finite and > 0");
    }
  }
  if (!(p.damping_exit_rate_rad_s > 0.0)) fail("damping_exit_rate_rad_s", "must be > 0");
  if (!(p.damping_min_time_s >= 0.0)) fail("damping_min_time_s", "must be >= 0");
  if (!(p.complete_rate_rad_s > 0.0)) fail("complete_rate_rad_s", "must be > 0");
  if (!(p.realign_angle_rad > p.alignment.aligned_angle_rad)) {
    fail("realign_angle_rad", "must exceed alignment.aligned_angle_rad (hysteresis)");
  }
  if (!(p.firing.stop_momentum_Nms > 0.5 * firing_.minimum_impulse_bit_Nms())) {
    fail("firing.stop_momentum_Nms", "must exceed half the jet's minimum impulse bit");
  }
}

void ZhangHaoController::enter(Mode mode, double t_s) noexcept {
  if (mode != mode_) ++transitions_;
  mode_ = mode;
  mode_t0_s_ = t_s;
  switch (mode) {
    case Mode::alignment:
      alignment_.reset();
      break;
    case Mode::jet_firing:
      firing_.reset();
      break;
    case Mode::six_jet:
      six_jet_.reset();
      break;
    case Mode::maneuver:
      maneuver_pending_ = true;
      break;
    default:
      break;
  }
}

Mode ZhangHaoController::after_momentum() const noexcept {
  return has_target_ ? Mode::maneuver : Mode::hold;
}

void ZhangHaoController::start_underactuated(double t_s) noexcept { enter(Mode::damping, t_s); }

void ZhangHaoController::start_six_jet(double t_s) noexcept { enter(Mode::six_jet, t_s); }

void ZhangHaoController::start_maneuver(double t_s,
                                        const Eigen::Quaterniond& q_target_BN) noexcept {
  set_maneuver_target(q_target_BN);
  enter(Mode::maneuver, t_s);
}

void ZhangHaoController::set_maneuver_target(const Eigen::Quaterniond& q_target_BN) noexcept {
  q_target_BN_ = q_target_BN.normalized();
  has_target_ = true;
  if (mode_ == Mode::hold) maneuver_pending_ = true;  // replan from hold at the next step
}

std::array<double, kWheelCount> ZhangHaoController::damping_torque(
    const Eigen::Vector3d& omega) const noexcept {
  std::array<DampingWheel, kWheelCount> wheels{};
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    wheels[i] = {params_.body.wheel_axis_B[i], params_.damping_gain_Nms_per_rad[i],
                 params_.body.wheel_max_torque_Nm[i]};
  }
  std::array<double, kWheelCount> tau{};
  two_wheel_damping(omega, wheels, tau);
  return tau;
}

ZhangHaoOutputs ZhangHaoController::step(const ZhangHaoInputs& in) noexcept {
  const ZhangHaoParams& p = params_;
  ZhangHaoOutputs out;
  const Eigen::Vector3d H = total_momentum_B(p.body, in.omega_BN_B, in.wheel_h_Nms);
  const double H_norm = H.norm();
  const double rate = in.omega_BN_B.norm();
  out.H_B = H;

  // Transitions, from this tick's inputs.
  switch (mode_) {
    case Mode::damping:
      if (in.t_s - mode_t0_s_ >= p.damping_min_time_s && rate <= p.damping_exit_rate_rad_s) {
        enter(H_norm <= p.firing.stop_momentum_Nms ? after_momentum() : Mode::alignment, in.t_s);
      }
      break;
    case Mode::alignment:
      if (H_norm <= p.firing.stop_momentum_Nms) {
        enter(after_momentum(), in.t_s);
      } else if (is_aligned(p.alignment, in.omega_BN_B, H)) {
        enter(Mode::jet_firing, in.t_s);
      }
      break;
    case Mode::jet_firing:
      if (H_norm <= p.firing.stop_momentum_Nms) {
        enter(after_momentum(), in.t_s);
      } else if (angle_between(alignment_.m_B(), H) > p.realign_angle_rad) {
        enter(Mode::alignment, in.t_s);
      }
      break;
    case Mode::six_jet:
      if (H_norm <= p.six_jet.stop_momentum_Nms) enter(Mode::hold, in.t_s);
      break;
    case Mode::hold:
      if (has_target_ && (maneuver_pending_ || maneuver_.stage() != ManeuverStage::hold)) {
        enter(Mode::maneuver, in.t_s);
      }
      break;
    case Mode::idle:
    case Mode::maneuver:
      break;  // the maneuver's own end is checked after its step below
  }

  out.mode = mode_;
  switch (mode_) {
    case Mode::idle:
      break;
    case Mode::damping:
      out.wheel_torque_Nm = damping_torque(in.omega_BN_B);
      break;
    case Mode::alignment:
    case Mode::jet_firing: {
      const AlignmentOutput a = alignment_.step(in.omega_BN_B, H);
      out.wheel_torque_Nm = a.wheel_torque_Nm;
      out.misalignment_rad = a.misalignment_rad;
      if (mode_ == Mode::jet_firing) out.jet_on_time_s = firing_.step(H).on_time_s;
      break;
    }
    case Mode::six_jet:
      out.six_jet_on_time_s = six_jet_.step(H, in.six_jet_available).on_time_s;
      break;
    case Mode::maneuver:
    case Mode::hold:
      if (!has_target_) {
        out.wheel_torque_Nm = damping_torque(in.omega_BN_B);
        out.complete = mode_ == Mode::hold && rate <= p.complete_rate_rad_s;
        break;
      }
      if (maneuver_pending_) {
        maneuver_.start(in.q_BN, q_target_BN_);
        maneuver_pending_ = false;
      }
      {
        const ManeuverOutput m = maneuver_.step(in.omega_BN_B, in.q_BN);
        out.wheel_torque_Nm = m.wheel_torque_Nm;
        out.attitude_error_rad = m.attitude_error_rad;
        if (mode_ == Mode::maneuver && m.stage == ManeuverStage::hold) {
          enter(Mode::hold, in.t_s);  // the hold law already ran this tick
        }
        out.complete = mode_ == Mode::hold && m.done;
      }
      break;
  }
  return out;
}

}  // namespace hil::adcs::zhang_hao
