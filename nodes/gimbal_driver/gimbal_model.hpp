#pragma once
/// @file gimbal_model.hpp
/// The physics behind the emulated two-axis gimbal drive (config/devices/gimbal_motor.eds): a
/// small antenna pointing mechanism (hybrid stepper motor, harmonic drive, absolute encoder on
/// the output), one or two axes used. It is the canopen::NodeApplication of the node built from
/// that EDS (see nodes/common/device_model.hpp for the SYNC contract).
///
/// Physical effect: the torque the drive puts on each joint, joint_torque_Nm(axis) [N m]. The
/// plant integrates the antenna dynamics itself; the runtime gives the model the joint state
/// (set_joint_state) before each SYNC and publishes joint_torque_Nm after it.
///
/// Objects (sub-index = axis 1..2; units of the EDS):
///   in : 0x2000 control mode (0 position, 1 rate, 2 torque), 0x2001 position command
///        [1e-6 rad], 0x2002 rate command [1e-6 rad/s], 0x2003 torque command [1e-6 N m],
///        0x2200 position (soft) limit [1e-6 rad], 0x2201 rate limit [1e-6 rad/s],
///        0x2202 maximum torque [1e-6 N m], 0x2203 fault injection (bit0 jammed, bit1 encoder
///        glitch), 0x2204 backlash growth [1e-6 rad];
///   out: 0x2100 encoder angle [1e-6 rad], 0x2101 measured rate [1e-6 rad/s], 0x2102 status
///        word, 0x2103 motor current [mA], 0x2104 applied (motor) torque [1e-6 N m].
/// All inputs are read from the dictionary at every SYNC, so SDO writes take effect at the next
/// SYNC and RPDOs at the SYNC that applies them.
///
/// ---- Per SYNC period dt = control_period_s, per used axis (theta, omega: set_joint_state) ---
///
/// Encoder (absolute, single turn, on the output, `encoder_bits` N):
///   lsb = 2 pi / 2^N;  n_k = round(wrap_pi(theta) / lsb) wrapped into [-2^(N-1), 2^(N-1));
///   theta_enc = n_k lsb -> 0x2100;  omega_meas = wrap(n_k - n_{k-1}) lsb / dt -> 0x2101
///   (0 on the first reading). Encoder glitch (0x2203 bit1): n_k = n_{k-1} (reading frozen; the
///   drive cannot tell, so no EMCY: a scenario sees what its servo/estimator does with it).
///
/// Torque mode (2): the torque path is clip only.
///   tau_max = min(0x2202, max_torque_Nm of the axis) (the motor cannot exceed its rating);
///   tau_m = clamp(tau_cmd, -tau_max, tau_max);
///   tau_m = 0 when |omega_meas| > omega_lim (0x2201) and tau_m omega_meas > 0 (no torque
///   driving the axis further past the rate limit; braking torque passes).
///
/// Position mode (0): reference generator (trapezoidal profile: accelerate at a, cruise at
/// omega_lim, brake at a; a triangle for short moves), per SYNC:
///   target x = command clipped to [max(-L, min_rad + m), min(L, max_rad - m)]
///     (L = 0x2200, m = soft_limit_margin_rad; clipping sets status bit2);
///   e = x - r;  v_brake(d): the largest speed v from which moving r += v dt this step and
///     then braking by a dt per step stops within d. With G = d / (a dt^2) and m = v / (a dt),
///     that covers g(m) = (n + 1) m - n (n + 1) / 2 for n < m <= n + 1 (n integer), so
///     m = G / (n + 1) + n / 2 with n(n + 1)/2 < G <= (n + 1)(n + 2)/2 (for G <= 1: v = d/dt,
///     the landing step); on the continuous limit this is the familiar sqrt(2 a d);
///   v_des = sign(e) min(omega_lim, v_brake(|e|));
///   v <- v + clamp(v_des - v, -a dt, a dt);  r <- r + v dt;  (a = accel_limit_rad_s2)
///   so |v| <= omega_lim and |dv| <= a dt hold by construction, and r lands on x without
///   overshoot (from rest or cruise; a command changed mid-move may overshoot and come back).
/// Rate mode (1): v_des = clamp(rate command, -omega_lim, omega_lim), further limited to
///   v_brake(distance to the soft limit ahead) (bit2 while that cuts it); same accel-limited
///   update of v and r.
/// Drive side to output (both servo modes):
///   stepper: r_q = step round(r / step)  (step_rad = 0: servo motor, r_q = r);
///   backlash, a play (hysteresis) operator of width b = backlash_rad + 0x2204:
///     y <- clamp(y, r_q - b/2, r_q + b/2)
///   y is what the output follows: after a reversal the reference travels b before y moves
///   (lost motion), and the output settles b/2 behind the direction of approach. This puts the
///   play between the drive-side reference and the servo's target rather than inside the loop
///   (a loop closed through real play on the output encoder limit-cycles; the emulation models
///   the lost motion an observer sees, not the limit cycle). y_dot = v while the reference is
///   pressing the edge of the band in its direction of motion (or b = 0), 0 in the dead band.
///   PD servo on the output encoder (bandwidth w = servo_bandwidth_rad_s, damping zeta):
///     tau_m = clamp(J_est (w^2 (y - theta_enc) + 2 zeta w (y_dot - omega_meas)), +-tau_max)
///   which gives e'' + 2 zeta w e' + w^2 e = r'' on the true joint when J_est is right.
/// Mode change or start after stopped: r = y = theta_enc, v = clamp(omega_meas, +-omega_lim)
///   (bumpless).
///
/// Hard stops (the device emulates the mechanical stop, since the plant has none): with
///   p = theta - max_rad (> 0) or theta - min_rad (< 0),
///   tau_stop = -J_est (w_s^2 p + 2 zeta_s w_s omega), kept only where it pushes back into the
///   travel (a stop cannot pull), not limited by the motor rating; w_s, zeta_s =
///   hard_stop_bandwidth_rad_s, hard_stop_damping. It uses the true theta, omega (it is the
///   mechanism, not the drive). The stiffness is bounded by the SYNC rate (a spring sampled at
///   dt is stable for w_s dt well below 1; the constructor asks w_s dt <= 0.5): the stop gives
///   way by tau / (J_est w_s^2) under a steady torque. EMCY 0xFF10 while any axis is beyond a
///   stop, status bit2.
/// Jammed (0x2203 bit0, fault injection): the gear is seized at theta_jam (theta when the fault
///   came): the output gets tau_jam = -J_est (w_s^2 (theta - theta_jam) + 2 zeta_s w_s omega)
///   (a large holding torque opposing motion) instead of the motor torque; the motor still
///   produces (and draws current for) what its servo asks. EMCY 0x5000, status bit3, not ready.
///   With bit2 as well (a drive without stall monitoring, or a jam past its output sensing) the
///   drive does not notice: no EMCY, no fault bit, still ready; only the angles tell.
///
/// joint torque = (jammed ? tau_jam : tau_m) + tau_stop;  0x2104 = tau_m;
/// current = tau_m / kt -> 0x2103 [mA] (kt = torque_constant x gear ratio x efficiency,
///   output-referred);
/// status 0x2102: bit0 ready (enabled, not jammed), bit1 in position (position mode, command
///   not clipped, reference at it, |command - theta_enc| <= in_position_window_rad), bit2 at limit
///   (command clipped at the soft limit, rate reference braking at it, or beyond a hard stop), bit3
///   fault (jammed), bit4 homed (absolute encoder: always).
/// step(tick, false, now) (NMT stopped): tau_m = 0, current 0, not ready, the reference is
///   re-initialised at the next enabled step; hard-stop and jam reactions still act (mechanics).
/// Axis 2 unused (axis_count 1): its objects stay 0 and its torque is 0.
///
/// EMCY (manufacturer bytes: [0] axis 1..2 that raised it, [1] mask of axes in the condition
///   (bit0 axis 1, bit1 axis 2), [2] hard stop: 1 upper / 2 lower, [3..4] encoder angle int16 LE
///   [1e-3 rad]); one code for both axes: raised when an axis enters the condition (re-sent
///   when the second one does), cleared (EMCY 0x0000) when no axis is in it any more:
///   0xFF10 at hard stop, register bit7 (manufacturer); 0x5000 jammed, register bit0 only.
///
/// Errors: the constructor and configure() throw std::invalid_argument (inconsistent params,
/// unusable period, value the EDS limits refuse); load_gimbal_params throws config::ConfigError
/// naming file, line and key.
/// Real-time note: set_joint_state(), step() and the getters do not allocate, throw or block.

#include <array>
#include <cstddef>
#include <cstdint>

#include "bus/canopen/node.hpp"
#include "nodes/common/device_model.hpp"
#include "nodes/common/yaml_reader.hpp"

namespace hil::gimbal_driver {

inline constexpr std::size_t kMaxAxes = 2;

/// Control modes (0x2000).
enum class ControlMode : uint8_t { position = 0, rate = 1, torque = 2 };

/// Status word bits (0x2102).
namespace status {
inline constexpr uint16_t kReady = 0x0001;
inline constexpr uint16_t kInPosition = 0x0002;
inline constexpr uint16_t kAtLimit = 0x0004;
inline constexpr uint16_t kFault = 0x0008;
inline constexpr uint16_t kHomed = 0x0010;
}  // namespace status

/// Fault injection bits (0x2203).
namespace fault {
inline constexpr uint8_t kJammed = 0x01;
inline constexpr uint8_t kEncoderGlitch = 0x02;
inline constexpr uint8_t kJamUnflagged = 0x04;  ///< with kJammed: the drive does not notice the jam
}  // namespace fault

inline constexpr uint16_t kEmcyHardStop = 0xFF10;  ///< manufacturer: axis at a hard stop
inline constexpr uint16_t kEmcyJammed = 0x5000;    ///< device hardware: axis jammed

/// What differs per axis. The loader fills both axes from the yaml; the runtime then overwrites
/// max_torque_Nm, min_rad, max_rad from the spacecraft joint (JointSpec, when finite) and may
/// overwrite inertia_kg_m2 with the joint-axis inertia of the plant's mass matrix.
struct AxisParams {
  double max_torque_Nm = 0.1;            ///< [N m] motor rating (-> 0x2202), > 0
  double min_rad = -1.5707963267948966;  ///< [rad] lower hard stop
  double max_rad = 1.5707963267948966;   ///< [rad] upper hard stop
  double inertia_kg_m2 = 1.0;            ///< [kg m^2] joint inertia estimate (servo, stop gains)
};

/// Device parameters (config/devices/gimbal_motor.yaml `model:`, see load_gimbal_params).
struct GimbalParams {
  std::size_t axis_count = 2;  ///< 1 or 2 (the runtime sets it from the joints it serves)
  std::array<AxisParams, kMaxAxes> axes{};
  double step_rad = 0.0;                     ///< [rad] output step of a stepper drive; 0 = servo
  double backlash_rad = 0.0;                 ///< [rad] play width b
  unsigned encoder_bits = 19;                ///< absolute encoder resolution (8..24)
  double torque_constant_Nm_per_A = 0.1;     ///< [N m/A] motor side
  double gear_ratio = 100.0;                 ///< [-] motor turns per output turn
  double gear_efficiency = 0.6;              ///< [-] 0..1
  double rate_limit_rad_s = 0.0523598776;    ///< [rad/s] (-> 0x2201)
  double accel_limit_rad_s2 = 0.0174532925;  ///< [rad/s^2] reference profile
  double servo_bandwidth_rad_s = 3.0;        ///< [rad/s] w
  double servo_damping = 1.0;                ///< [-] zeta
  double in_position_window_rad = 3.49e-4;   ///< [rad]
  double soft_limit_margin_rad = 0.0349;     ///< [rad] soft limit inside the hard stops
  double hard_stop_bandwidth_rad_s = 10.0;   ///< [rad/s] w_s (also the jam holding)
  double hard_stop_damping = 0.7;            ///< [-] zeta_s

  /// [N m/A] output-referred torque constant kt.
  [[nodiscard]] double output_torque_constant() const noexcept {
    return torque_constant_Nm_per_A * gear_ratio * gear_efficiency;
  }
  /// [rad] encoder resolution 2 pi / 2^bits.
  [[nodiscard]] double encoder_lsb_rad() const noexcept;
};

/// Reads the `model:` mapping of config/devices/gimbal_motor.yaml (angles in degrees there).
/// Keys (all required): step_deg, backlash_deg, encoder_bits, torque_constant_Nm_per_A,
/// gear_ratio, gear_efficiency, max_torque_Nm, rate_limit_deg_s, accel_limit_deg_s2,
/// servo_bandwidth_rad_s, servo_damping, joint_inertia_kg_m2, in_position_window_deg,
/// hard_stop_deg, soft_limit_margin_deg, hard_stop_bandwidth_rad_s, hard_stop_damping.
/// Throws config::ConfigError ("FILE:LINE: key 'model.x': reason") for an unknown or missing
/// key, a non-number, or a value out of its range (each range is in the yaml's comments).
/// axis_count is left at 2 (the runtime sets it).
[[nodiscard]] GimbalParams load_gimbal_params(const config::YamlReader& model);

// ---- Building blocks (pure, exposed for tests) ---------------------------------------------

/// Reference angle and rate of the profile generator.
struct Reference {
  double angle_rad = 0.0;
  double rate_rad_s = 0.0;
};

/// Largest speed [rad/s] from which braking at `accel` per step stops within `distance` [rad]
/// (see the file comment); 0 for distance <= 0.
[[nodiscard]] double braking_speed(double distance, double accel, double dt) noexcept;
/// One position-mode profile step toward `target`.
[[nodiscard]] Reference position_reference_step(Reference s, double target, double rate_limit,
                                                double accel_limit, double dt) noexcept;
/// One rate-mode profile step toward `rate_cmd`, staying within [lo, hi]; `*braking` is set
/// when the limit ahead cut the rate.
[[nodiscard]] Reference rate_reference_step(Reference s, double rate_cmd, double lo, double hi,
                                            double rate_limit, double accel_limit, double dt,
                                            bool* braking) noexcept;
/// Play operator: new output for input `x`, previous output `y`, width `b`.
[[nodiscard]] double play(double y, double x, double b) noexcept;
/// x rounded to a multiple of `step` (step <= 0: x).
[[nodiscard]] double quantise(double x, double step) noexcept;
/// Encoder counts of `angle_rad` (wrapped to one turn) for a `bits`-bit absolute encoder.
[[nodiscard]] int32_t encoder_counts(double angle_rad, unsigned bits) noexcept;

/// What the runtime writes into its metrics file. Axis-periods count once per axis per SYNC.
struct GimbalCounters {
  uint64_t steps = 0;             ///< step() calls (enabled or not)
  uint64_t stopped_steps = 0;     ///< step() calls with enabled = false
  uint64_t torque_limited = 0;    ///< axis-periods the motor torque was clipped at tau_max
  uint64_t rate_cut = 0;          ///< axis-periods torque mode cut the torque at the rate limit
  uint64_t position_limited = 0;  ///< axis-periods a command was clipped / braked at the soft limit
  uint64_t at_hard_stop = 0;      ///< axis-periods beyond a hard stop
  uint64_t jammed = 0;            ///< axis-periods jammed
  uint64_t encoder_glitched = 0;  ///< axis-periods with the encoder frozen
  uint64_t mode_changes = 0;      ///< control mode changes seen at a SYNC
  uint64_t bad_inputs = 0;        ///< non-finite set_joint_state inputs (ignored)
  uint64_t emcy_raised = 0;
  uint64_t emcy_cleared = 0;
};

class GimbalMotorModel : public node::DeviceModel {
 public:
  /// Throws std::invalid_argument for axis_count not 1..2, control_period_s not > 0, a
  /// non-positive or non-finite max torque / inertia, hard stops not min + margin < 0 <
  /// max - margin, servo_bandwidth or hard_stop_bandwidth times the period above 0.5.
  GimbalMotorModel(const GimbalParams& params, double control_period_s);

  /// Writes the configured 0x2200 (soft limit = min(-min_rad, max_rad) - margin, at most pi),
  /// 0x2201 (rate limit) and 0x2202 (max torque) of every axis into the dictionary; they are
  /// written again at every NMT reset node (which restores the EDS defaults, boot() included).
  /// Call after attach(), before boot(). Throws std::logic_error when not attached,
  /// std::invalid_argument naming the object when the dictionary refuses a value.
  void configure();

  /// The joint state the plant reports for this tick (call before the SYNC). Non-finite values
  /// are ignored (the previous state is kept) and counted. axis >= axis_count: ignored.
  void set_joint_state(std::size_t axis, double angle_rad, double rate_rad_s) noexcept;

  void step(uint64_t tick, bool enabled, int64_t now_ns) noexcept override;
  void on_reset(canopen::NmtCommand which, int64_t now_ns) noexcept override;

  /// [N m] torque on the joint for the plant (motor or jam holding torque, plus stop reaction).
  [[nodiscard]] double joint_torque_Nm(std::size_t axis) const noexcept;
  /// [N m] torque the motor produces (0x2104).
  [[nodiscard]] double motor_torque_Nm(std::size_t axis) const noexcept;
  [[nodiscard]] double encoder_angle_rad(std::size_t axis) const noexcept;
  [[nodiscard]] double measured_rate_rad_s(std::size_t axis) const noexcept;
  [[nodiscard]] double current_A(std::size_t axis) const noexcept;
  [[nodiscard]] uint16_t status_word(std::size_t axis) const noexcept;
  /// Profile reference r, v and the output target y (diagnostics, tests).
  [[nodiscard]] Reference reference(std::size_t axis) const noexcept;
  [[nodiscard]] double output_target_rad(std::size_t axis) const noexcept;
  /// [rad] soft limit configure() writes to 0x2200.
  [[nodiscard]] double configured_soft_limit_rad(std::size_t axis) const noexcept;

  [[nodiscard]] const GimbalParams& params() const noexcept { return p_; }
  [[nodiscard]] double control_period_s() const noexcept { return dt_; }
  [[nodiscard]] const GimbalCounters& counters() const noexcept { return counters_; }

 private:
  struct Axis {
    double angle = 0.0, rate = 0.0;  // plant inputs [rad], [rad/s]
    uint8_t mode = 0xFF;             // mode at the previous enabled step (0xFF: none)
    bool ref_valid = false;
    Reference ref{};
    double y = 0.0, y_rate = 0.0;  // output target and its rate
    bool enc_valid = false;
    int32_t counts = 0;
    double enc = 0.0, meas_rate = 0.0;
    bool jammed = false;
    bool jam_flagged = false;  // the drive noticed its jam (EMCY, status)
    double jam_angle = 0.0;
    int stop_side = 0;  // +1 upper, -1 lower, 0 inside
    double tau_m = 0.0, tau_joint = 0.0, current = 0.0;
    uint16_t status = 0;
  };

  void step_axis(std::size_t a, bool enabled) noexcept;
  void write_configured() noexcept;
  void update_emcy(uint16_t code, uint8_t reg_bits, uint8_t mask, uint8_t& prev_mask,
                   int64_t now_ns) noexcept;
  void reset_state() noexcept;

  GimbalParams p_;
  double dt_;
  double lsb_;
  std::array<int32_t, kMaxAxes> soft_limit_urad_{};
  std::array<int32_t, kMaxAxes> rate_limit_urad_s_{};
  std::array<int32_t, kMaxAxes> max_torque_uNm_{};
  std::array<Axis, kMaxAxes> ax_{};
  uint8_t stop_mask_ = 0, jam_mask_ = 0;
  bool configured_ = false;
  GimbalCounters counters_;
};

}  // namespace hil::gimbal_driver
