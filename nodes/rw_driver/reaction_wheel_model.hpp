#pragma once
/// @file reaction_wheel_model.hpp
/// The emulated reaction wheel behind a canopen::Node built from config/devices/
/// reaction_wheel.eds: the wheel drive electronics (torque or speed mode, torque / current /
/// speed limits, motor torque lag, current and temperature measurement, protections) and the
/// rotor's bearing losses. The plant integrates the rotor; this model says what internal torque
/// acts on it over each SYNC period and what the drive reports.
///
/// Life cycle (see nodes/common/device_model.hpp):
///   ReactionWheelModel m(params, control_period_s);   // throws std::invalid_argument
///   canopen::Node node(load_object_dictionary(eds, id), cfg, &m);
///   m.attach(node); m.configure(); node.boot(now);     // configure throws, see below
///   per SYNC k: m.set_rotor_speed(w_k); m.begin_sync(k); node.on_frame(SYNC, now)
///               [-> step(k, true, now)]; if (!m.synced()) m.step(k, false, now);
///               then read m.rotor_torque_Nm() and hold it for the period.
///   power cut (0x2203 sub5): a node::DevicePower around node and model, as the runtime has
///               (see nodes/common/device_model.hpp): while off, per SYNC k
///               power.sync_while_off(k, now) instead of node.on_frame.
///
/// Time: one SYNC = one control period dt = control_period_s (simulation time). Step k advances
/// the drive from t_k to t_k + dt with the commands present at SYNC k and the true rotor speed
/// w_k the plant had at SYNC k (set_rotor_speed). now_ns is only used for EMCY / TPDO timing.
///
/// ---- Physics of one step (all equations the implementation uses) ----------------------------
/// Symbols: kt torque constant, i_max current limit, tau_max = 0x2200, w_max = 0x2201,
/// tau_m motor time constant, c / b / w_s Coulomb / viscous friction / smoothing speed,
/// R winding resistance, C thermal capacity, R_th thermal resistance to the mount, T_amb mount
/// temperature, f_h friction heat fraction, J rotor inertia, tau_s seizure time constant.
/// q(x, r) = r * round(x / r) (round half away from 0). Injected faults (object 0x2203, see
/// "Fault injection" below): k_f = sub2 / 1000 friction factor, k_a = sub3 / 1000 torque
/// available, seized = sub1, stuck = sub4 (all nominal: k_f = k_a = 1, not seized, not stuck).
///
///  1. Tachometer:  w_meas = q(w_k, tach_resolution), or while stuck the frozen value w_frz (the
///                  w_meas of the period before sub4 became 1, i.e. what 0x2100 held when it was
///                  set). 0x2100 = round(1000 w_meas) [1e-3 rad/s]. The drive uses w_meas
///                  everywhere below (speed loop, speed limit, over-speed, stall detection).
///  2. Requested torque r:
///       torque mode (0x2000 = 0): r = 1e-6 * 0x2001.
///       speed mode  (0x2000 = 1): e = clamp(1e-3 * 0x2002, -w_max, w_max) - w_meas,
///                                 r = kp e + I  (PI speed loop at the SYNC rate).
///  3. Limits, in this order (each cut is counted, see ReactionWheelCounters):
///       d1 = clamp(r, -tau_max, tau_max)                                  (torque limit)
///       d2 = 0 if |w_meas| >= w_max and d1 w_meas > 0, else d1            (speed limit)
///       d3 = 0 while derating (over-temperature, step 8), else d2
///       i_dem = d3 / kt;  d = clamp(d3, -kt i_max, kt i_max)              (current limit)
///     Disabled (node stopped): d = 0, the PI loop is reset (I = 0), no limit is counted.
///     Powered off (supply cut, powered() false): d = 0 and the motor torque is 0 at once
///     (x = xbar = x2bar = 0: no current), the PI loop is reset; friction (with the mechanical
///     faults) and the temperature go on; nothing is measured, written or raised (no EMCY
///     condition is evaluated, the stall timer restarts).
///  4. PI integrator (speed mode, conditional integration as anti-windup):
///       I <- clamp(I + ki e dt, -kt i_max, kt i_max) unless d != r and e r > 0 (a limit holds
///       the output and the error pushes further into it). On entering speed mode (from torque
///       mode or from disabled) I starts at the motor torque x_k: no bump.
///  5. Motor torque x: first-order lag to the demand d held over the period, solved exactly:
///       x(t_k + s) = d + (x_k - d) exp(-s / tau_m),   a = exp(-dt / tau_m)
///       x_{k+1} = d + (x_k - d) a                                  (motor_torque_state_Nm)
///       xbar = (1/dt) int_0^dt x ds = d + (x_k - d) (tau_m / dt)(1 - a)     (motor_torque_Nm)
///       x2bar = (1/dt) int_0^dt x^2 ds
///             = d^2 + 2 d (x_k - d)(tau_m/dt)(1 - a) + (x_k - d)^2 (tau_m / (2 dt))(1 - a^2)
///     xbar is what the plant must hold over the period for the exact angular impulse.
///     Torque loss: the rotor gets only y = k_a xbar                    (delivered_torque_Nm);
///     the electrical side (current, 0x2101, copper loss, steps 7-8) follows xbar as if healthy,
///     so the loss shows only in the rotor's response.
///  6. Bearing friction at the true speed (held over the period):
///       f = k_f (c tanh(w_k / w_s') + b w_k),  w_s' = w_s max(1, k_f)   (friction_torque_Nm)
///     tanh replaces sign(w): below ~w_s' the Coulomb part fades linearly, so a wheel at rest
///     gets no torque and a coasting wheel comes to rest without chattering. Widening w_s' with
///     k_f keeps the slope at rest, k_f c / w_s' = c / w_s, that of the nominal wheel (stable at
///     the SYNC period, see the yaml); above a few w_s' the friction is exactly k_f times
///     nominal.
///     Net internal torque on the rotor, the plant's input (its reaction acts on the body):
///       rotor_torque_Nm = y - f
///     Seized bearing (sub1 = 1): the bearing locks the rotor to the housing. It is modelled as
///     the friction torque that, held over the period like every torque here, takes the rotor
///     from w_k to w_k a_s whatever the motor does (the lock takes the motor torque too):
///       a_s = exp(-dt / tau_s),  L = J w_k (1 - a_s) / dt,  f = y + L,  rotor_torque_Nm = -L
///     i.e. an exponential stop with time constant tau_s sampled at the SYNC rate: from full
///     speed the rotor is at e^-5 = 0.7 % after 5 tau_s (0.1 s with tau_s = 0.02 s) at any
///     SYNC period (no overshoot, unconditionally stable: the torque is bounded by what stops
///     the rotor in one period, J |w_k| / dt, and the plant's 1 kHz integration of a constant
///     torque over the period is exact for the rotor). J is the spacecraft's rotor inertia; the
///     plant's speed is relative to the body, which turns the other way by J/J_body of it, so
///     the decay per period is 1 - (1 - a_s)(1 + J/J_body): faster by J/J_body (a percent for
///     a 0.05 kg m^2 rotor in a 5 kg m^2 body), stable for any J < J_body.
///  7. Current and reported torque (the drive measures the current, averaged over the period):
///       i_meas = q(xbar / kt, current_resolution);  0x2102 = round(1000 i_meas) [mA]
///       0x2101 = round(1e6 kt i_meas) [1e-6 N m]  (the torque the drive reports)
///  8. Temperature (one lumped winding/housing node), power held over the period:
///       C dT/dt = P - (T - T_amb) / R_th,   P = R x2bar / kt^2 + f_h max(0, f wbar)
///       wbar = w_k, seized: wbar = w_k (1 + a_s) / 2 (the mean speed under the held lock
///       torque: f wbar is then exactly the rotor's kinetic energy lost plus the motor's work,
///       per period)
///       T_{k+1} = T_ss + (T_k - T_ss) exp(-dt / (R_th C)),  T_ss = T_amb + R_th P   (exact)
///     0x2103 = round(10 T) [0.1 degC]. Derating starts when T_{k+1} > T_limit and ends when
///     T_{k+1} < T_limit - hysteresis; it applies from the next step on.
///  9. Status word 0x2104: bit0 ready (enabled and not derating), bit1 torque saturated (torque
///     or current limit cut the demand), bit2 speed limit (|w_meas| >= w_max), bit3
///     over-temperature (derating). Saturation count 0x2105: periods in which the torque, speed
///     or current limit cut the demand (since the last NMT reset node). TPDO2 (event-driven) is
///     requested whenever the status word or the error register 0x1001 changes.
///
/// ---- EMCY (CiA 301 codes; the stack adds register bit0 while any error is active) ----------
///   0x8400 over-speed:  |w_meas| > overspeed_factor * w_max. Register bit7 (manufacturer).
///                       mfr bytes 0-3: w_meas INTEGER32 LE [1e-3 rad/s], byte 4: 0.
///   0x2310 over-current: |i_dem| > i_max in more than overcurrent_time_s of consecutive
///                       periods, i.e. from the (floor(overcurrent_time_s/dt) + 1)-th one.
///                       Register bit1 (current). mfr bytes 0-1: i_dem INTEGER16 LE [mA]
///                       (saturated), bytes 2-3: i_max UNSIGNED16 LE [mA], byte 4: 0.
///   0x4210 over-temperature: while derating (step 8). Register bit3 (temperature).
///                       mfr bytes 0-1: T INTEGER16 LE [0.1 degC], bytes 2-3: T_limit INTEGER16
///                       LE [0.1 degC], byte 4: 0.
///   0x7121 motor blocked (CiA 402 code; a stall): a stall period is one that started and ended
///                       with |w_meas| < stall_speed_rad_s and had |d| > stall_torque_Nm; raised
///                       at the end of n = max(1, ceil(stall_time_s / dt)) consecutive stall
///                       periods (100 ms of stall with the yaml's stall_time_s = 0.1). Register
///                       bit1 (current: a blocked motor draws stall current). mfr bytes 0-1:
///                       i_dem INTEGER16 LE [mA] of this period (saturated), bytes 2-3:
///                       w_meas INTEGER16 LE [1e-3 rad/s] (saturated), byte 4: 0. A seized rotor
///                       under torque is detected so; a healthy one is not (stall_torque_Nm /
///                       stall_speed_rad_s are chosen so that no rotor of the spacecraft files
///                       can stay inside the speed band for n periods under that torque, see the
///                       yaml), a stuck tachometer reading ~0 under torque is (what the drive
///                       sees).
///   Each is cleared (EMCY 0x0000 with the remaining register) in the step its condition ends.
///   Conditions are evaluated in every step (also disabled); the node sends no EMCY frame while
///   stopped (0x1001 / 0x1003 are still kept).
///
/// ---- Objects read each step (SDO / RPDO changes take effect at the next SYNC) --------------
///   0x2000 mode, 0x2001 torque command, 0x2002 speed command, 0x2200 tau_max, 0x2201 w_max,
///   0x2203 sub1..4 (fault injection). Written each step: 0x2100..0x2105.
///
/// ---- Fault injection, object 0x2203 (record, SDO only, not PDO-mapped) ---------------------
///   sub0 highest sub-index = 5 (const)
///   sub1 seized           UNSIGNED8 0..1, default 0: bearing seizure (step 6, EMCY 0x7121).
///   sub2 friction factor  UNSIGNED16 0..60000 per mille, default 1000: k_f (step 6).
///   sub3 torque available UNSIGNED16 0..1000 per mille, default 1000: k_a (step 5).
///   sub4 tachometer stuck UNSIGNED8 0..1, default 0: w_meas frozen (step 1); no EMCY.
///   sub5 power off [ms]   UNSIGNED32, default 0: a write N > 0 cuts the device's supply at once
///                         for N ms of wall time (DeviceModel::request_power_off; the runtime's
///                         DevicePower switch does the rest): no frame at all leaves the device
///                         (not even the answer to that write), the motor torque drops to 0 at
///                         once (no current) and the rotor coasts under friction (an injected
///                         seizure or friction factor still acts: they are mechanical), the
///                         temperature goes on; then the node boots as at power-on (dictionary
///                         defaults, boot-up, pre-operational). A write of 0 does nothing.
///   Out of range writes are refused by the stack's EDS limit check (SDO abort 0x06090030,
///   nothing changes). Sub1-4 take effect at the next SYNC, sub5 at the write. They are
///   physical: an NMT reset node keeps them (on_reset writes them back, the stuck value stays
///   frozen); a power cycle clears them all (0x2203 back to its defaults: what should persist
///   is written again). Counted in ReactionWheelCounters (fault_* for SDO/PDO writes setting a
///   non-nominal value different from the one held).
///
/// Errors: the constructor throws std::invalid_argument for a parameter out of its range (the
/// message names the field); configure() throws std::logic_error when not attached and
/// std::invalid_argument when the dictionary lacks an object (or sizes it otherwise, 0x2203's
/// five sub-indices included) or the spacecraft limits do not fit 0x2200 / 0x2201 (0..1 N m,
/// 0..1000 rad/s in the EDS).
/// Run time: nothing throws; a non-finite rotor speed is ignored (the last one is kept) and
/// counted.
///
/// Real-time note: step(), set_rotor_speed(), on_reset() and the getters do not allocate,
/// throw or block. Not thread-safe (the node's thread only).

#include <cstdint>

#include "bus/canopen/node.hpp"
#include "nodes/common/device_model.hpp"

namespace hil::config {
class YamlReader;
}

namespace hil::rw_driver {

/// Object indices of reaction_wheel.eds used by the model (all sub-index 0).
namespace rw_od {
inline constexpr uint16_t kControlMode = 0x2000;      ///< UNSIGNED8: 0 torque, 1 speed
inline constexpr uint16_t kTorqueCommand = 0x2001;    ///< INTEGER32 [1e-6 N m]
inline constexpr uint16_t kSpeedCommand = 0x2002;     ///< INTEGER32 [1e-3 rad/s]
inline constexpr uint16_t kMeasuredSpeed = 0x2100;    ///< INTEGER32 [1e-3 rad/s]
inline constexpr uint16_t kAppliedTorque = 0x2101;    ///< INTEGER32 [1e-6 N m]
inline constexpr uint16_t kCurrent = 0x2102;          ///< INTEGER16 [mA]
inline constexpr uint16_t kTemperature = 0x2103;      ///< INTEGER16 [0.1 degC]
inline constexpr uint16_t kStatusWord = 0x2104;       ///< UNSIGNED16, bits below
inline constexpr uint16_t kSaturationCount = 0x2105;  ///< UNSIGNED32
inline constexpr uint16_t kMaxTorque = 0x2200;        ///< INTEGER32 [1e-6 N m]
inline constexpr uint16_t kMaxSpeed = 0x2201;         ///< INTEGER32 [1e-3 rad/s]
inline constexpr uint16_t kFaultInjection = 0x2203;   ///< RECORD, sub-indices below
inline constexpr uint8_t kFaultSeized = 1;            ///< UNSIGNED8 0/1
inline constexpr uint8_t kFaultFriction = 2;          ///< UNSIGNED16 [per mille], 1000 nominal
inline constexpr uint8_t kFaultTorque = 3;            ///< UNSIGNED16 [per mille], 1000 nominal
inline constexpr uint8_t kFaultTachStuck = 4;         ///< UNSIGNED8 0/1
inline constexpr uint8_t kFaultPowerOff = 5;          ///< UNSIGNED32 [ms]
}  // namespace rw_od

/// Status word 0x2104 bits.
inline constexpr uint16_t kStatusReady = 1u << 0;
inline constexpr uint16_t kStatusTorqueSaturated = 1u << 1;
inline constexpr uint16_t kStatusSpeedLimit = 1u << 2;
inline constexpr uint16_t kStatusOverTemperature = 1u << 3;

/// EMCY error codes the model raises (CiA 301 Table 21).
inline constexpr uint16_t kEmcyOverCurrent = 0x2310;      ///< continuous over-current
inline constexpr uint16_t kEmcyOverTemperature = 0x4210;  ///< excess device temperature
inline constexpr uint16_t kEmcyOverSpeed = 0x8400;        ///< velocity / speed controller
inline constexpr uint16_t kEmcyMotorBlocked = 0x7121;     ///< stall (CiA 402 "motor blocked")

/// Parameters of the drive and rotor. Three come from the spacecraft model's wheel entry (the
/// runtime fills them, they are not in the device yaml); the rest from the `model:` mapping of
/// config/devices/reaction_wheel.yaml (load_reaction_wheel_params). Defaults = that file.
struct ReactionWheelParams {
  // --- from the spacecraft file (wheels[i]) --------------------------------------------------
  double max_torque_Nm = 0.1;      ///< [N m] wheels[i].max_torque_Nm -> 0x2200, (0, 1]
  double max_speed_rad_s = 628.0;  ///< [rad/s] wheels[i].max_speed_rad_s -> 0x2201, (0, 1000]
  double rotor_inertia_kg_m2 = 0.01;  ///< [kg m^2] wheels[i].inertia_kg_m2: J of the seizure
                                      ///< torque, (0, 100]

  // --- from config/devices/reaction_wheel.yaml `model:` ---------------------------------------
  double torque_constant_Nm_A = 0.05;          ///< [N m/A] kt, (0, 1]
  double max_current_A = 5.0;                  ///< [A] i_max, drive current limit, (0, 30]
  double winding_resistance_ohm = 0.6;         ///< [ohm] R (copper loss i^2 R), (0, 100]
  double motor_time_constant_s = 0.015;        ///< [s] tau_m, torque lag, (0, 1]
  double coulomb_friction_Nm = 3e-4;           ///< [N m] c, bearing Coulomb drag, [0, 0.01]
  double viscous_friction_Nm_s_rad = 1e-6;     ///< [N m s/rad] b, viscous drag, [0, 1e-3]
  double friction_smoothing_rad_s = 0.05;      ///< [rad/s] w_s of tanh(w / w_s), (0, 10]
  double tach_resolution_rad_s = 0.01;         ///< [rad/s] speed measurement LSB, [0.001, 1]
  double current_resolution_A = 0.001;         ///< [A] current measurement LSB, [0.001, 1]
  double speed_kp_Nm_s_rad = 0.02;             ///< [N m s/rad] kp of the speed loop, [0, 10]
  double speed_ki_Nm_rad = 0.01;               ///< [N m/rad] ki of the speed loop, [0, 100]
  double thermal_capacity_J_K = 150.0;         ///< [J/K] C, (0, 1e5]
  double thermal_resistance_K_W = 4.0;         ///< [K/W] R_th to the mount, (0, 1000]
  double ambient_temperature_C = 20.0;         ///< [degC] T_amb = initial T, [-100, 150]
  double friction_heat_fraction = 0.5;         ///< [-] f_h, bearing loss heating the node, [0, 1]
  double overtemperature_C = 80.0;             ///< [degC] T_limit, > T_amb, <= 200
  double overtemperature_hysteresis_K = 10.0;  ///< [K] derating ends below T_limit - this,
                                               ///< [0, T_limit - T_amb)
  double overspeed_factor = 1.05;              ///< [-] over-speed EMCY above this x w_max, [1, 2]
  double overcurrent_time_s = 0.2;             ///< [s] over-current tolerated this long, [0, 10]
  double seizure_time_constant_s = 0.02;       ///< [s] tau_s, seized rotor stop, [0.001, 1]
  double stall_torque_Nm = 0.01;               ///< [N m] |d| above this can stall, (0, 1]
  double stall_speed_rad_s = 0.01;             ///< [rad/s] |w_meas| below this is stalled, (0, 10]
  double stall_time_s = 0.1;                   ///< [s] stall lasting this long: EMCY 0x7121, [0, 10]
};

/// Reads the `model:` mapping of config/devices/reaction_wheel.yaml. Every key of
/// ReactionWheelParams except max_torque_Nm / max_speed_rad_s / rotor_inertia_kg_m2 is required
/// (same names); those three keep their defaults for the runtime to fill. Throws config::ConfigError
/// "FILE:LINE: key 'model.x': ..." for an unknown key (check_keys), a missing key, a value that
/// is not a number or out of the range given above.
[[nodiscard]] ReactionWheelParams load_reaction_wheel_params(const config::YamlReader& model);

/// Throws std::invalid_argument naming the first field out of its range (also checks the three
/// spacecraft fields).
void validate_reaction_wheel_params(const ReactionWheelParams& p);

struct ReactionWheelCounters {
  uint64_t syncs = 0;                  ///< step() calls (SYNC periods)
  uint64_t disabled_syncs = 0;         ///< of which with the drive disabled (node stopped)
  uint64_t speed_mode_syncs = 0;       ///< enabled periods in speed mode
  uint64_t saturations = 0;            ///< periods a torque, speed or current limit cut the demand
  uint64_t torque_limited = 0;         ///< periods the torque limit (0x2200) cut it
  uint64_t speed_limited = 0;          ///< periods the speed limit (0x2201) cut it
  uint64_t current_limited = 0;        ///< periods the current limit (kt i_max) cut it
  uint64_t derated = 0;                ///< enabled periods with the torque cut by over-temperature
  uint64_t overspeed_emcys = 0;        ///< 0x8400 raised
  uint64_t overcurrent_emcys = 0;      ///< 0x2310 raised
  uint64_t overtemperature_emcys = 0;  ///< 0x4210 raised
  uint64_t tpdo2_requests = 0;         ///< TPDO2 events requested (status / error register changed)
  uint64_t invalid_rotor_speed = 0;    ///< non-finite set_rotor_speed() values ignored
  uint64_t stall_emcys = 0;            ///< 0x7121 raised
  uint64_t seized_syncs = 0;           ///< periods with the bearing seized
  uint64_t powered_off_syncs = 0;      ///< periods with the supply cut
  // Faults injected through 0x2203 (SDO / PDO writes of a non-nominal value other than the one
  // held; local writes by the device itself are not counted).
  uint64_t faults_injected = 0;        ///< all of the five below
  uint64_t fault_seized = 0;           ///< sub1 set to 1
  uint64_t fault_friction = 0;         ///< sub2 set to a factor != 1000
  uint64_t fault_torque = 0;           ///< sub3 set to an availability != 1000
  uint64_t fault_tach_stuck = 0;       ///< sub4 set to 1
  uint64_t fault_power_off = 0;        ///< sub5 set to N > 0 (a power cut requested)
  uint64_t power_ups = 0;              ///< power-ups after a cut (DevicePower)
};

class ReactionWheelModel final : public node::DeviceModel {
 public:
  /// `control_period_s` [s]: the SYNC period dt, in (0, 10]. Throws std::invalid_argument for it
  /// or a parameter out of range (validate_reaction_wheel_params).
  ReactionWheelModel(const ReactionWheelParams& p, double control_period_s);
  ReactionWheelModel(const ReactionWheelModel&) = delete;
  ReactionWheelModel& operator=(const ReactionWheelModel&) = delete;

  /// After attach(node), before node.boot(): checks the model's objects exist with their EDS
  /// sizes, installs the write hook of 0x2203 (fault counting, power cut) and writes 0x2200 =
  /// max_torque_Nm, 0x2201 = max_speed_rad_s, 0x2203 = no fault and the measured objects
  /// (T = T_amb). The limits and the faults are written again after every NMT reset node.
  /// Throws (see file).
  void configure();

  /// The plant's true rotor speed [rad/s] relative to the body at the coming SYNC. A non-finite
  /// value is ignored (counted).
  void set_rotor_speed(double w_rad_s) noexcept;

  void step(uint64_t tick, bool enabled, int64_t now_ns) noexcept override;
  /// Reset node: rewrites the configured limits, the injected faults and the measured objects,
  /// forgets the EMCY latches (the producer forgot the errors; a persisting condition is raised
  /// again) and resets the drive (PI loop, over-current and stall timers). Temperature, motor
  /// torque and the injected faults are physical and go on.
  void on_reset(canopen::NmtCommand which, int64_t now_ns) noexcept override;

  /// [N m] net internal torque on the rotor over the last stepped period (xbar - f), to hold
  /// over that period; the body gets its reaction.
  [[nodiscard]] double rotor_torque_Nm() const noexcept { return rotor_torque_Nm_; }
  /// [N m] mean motor torque xbar over the last stepped period (electrical: what the current
  /// makes on a healthy motor).
  [[nodiscard]] double motor_torque_Nm() const noexcept { return motor_mean_Nm_; }
  /// [N m] y = k_a xbar, the motor torque that reached the rotor in the last period.
  [[nodiscard]] double delivered_torque_Nm() const noexcept { return delivered_Nm_; }
  /// [N m] motor torque x at the end of the last stepped period (the lag's state).
  [[nodiscard]] double motor_torque_state_Nm() const noexcept { return motor_state_Nm_; }
  /// [N m] bearing friction f of the last stepped period (same sign as the speed).
  [[nodiscard]] double friction_torque_Nm() const noexcept { return friction_Nm_; }
  /// [N m] demand d after all limits in the last period.
  [[nodiscard]] double demand_torque_Nm() const noexcept { return demand_Nm_; }
  /// [rad/s] tachometer reading w_meas of the last period.
  [[nodiscard]] double measured_speed_rad_s() const noexcept { return speed_meas_rad_s_; }
  /// [A] measured current i_meas of the last period.
  [[nodiscard]] double current_A() const noexcept { return current_A_; }
  /// [degC] temperature at the end of the last period.
  [[nodiscard]] double temperature_C() const noexcept { return temperature_C_; }
  /// Status word as written to 0x2104.
  [[nodiscard]] uint16_t status_word() const noexcept { return status_; }
  [[nodiscard]] bool derating() const noexcept { return derating_; }
  /// Stall EMCY 0x7121 active.
  [[nodiscard]] bool stalled() const noexcept { return stall_latched_; }
  /// Faults in effect in the last step (0x2203 as the model applied it).
  [[nodiscard]] bool seized() const noexcept { return seized_; }
  [[nodiscard]] bool tach_stuck() const noexcept { return tach_stuck_; }
  [[nodiscard]] double friction_factor() const noexcept { return friction_permille_ / 1000.0; }
  [[nodiscard]] double torque_available() const noexcept { return torque_permille_ / 1000.0; }
  [[nodiscard]] const ReactionWheelCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const ReactionWheelParams& params() const noexcept { return p_; }
  [[nodiscard]] double control_period_s() const noexcept { return dt_; }

 private:
  void write_measured() noexcept;
  void write_limits() noexcept;
  void write_faults() noexcept;
  void read_faults() noexcept;
  canopen::AbortCode on_fault_write(const canopen::WriteRequest& r) noexcept;
  void on_power(bool on, int64_t now_ns) noexcept override;

  ReactionWheelParams p_;
  double dt_;
  // Constants of the exact discretisation (see the file comment).
  double lag_a_;                  // exp(-dt / tau_m)
  double lag_mean_;               // (tau_m / dt)(1 - a)
  double lag_sq_;                 // (tau_m / (2 dt))(1 - a^2)
  double thermal_a_;              // exp(-dt / (R_th C))
  uint64_t overcurrent_periods_;  // floor(t_oc / dt) + 1
  double seize_a_;                // exp(-dt / tau_s)
  uint64_t stall_periods_;        // max(1, ceil(t_stall / dt))
  int32_t max_torque_raw_ = 0;    // configured 0x2200
  int32_t max_speed_raw_ = 0;     // configured 0x2201
  bool configured_ = false;

  // Plant input.
  double rotor_speed_rad_s_ = 0.0;
  // Drive state.
  double motor_state_Nm_ = 0.0;
  double integral_Nm_ = 0.0;
  bool speed_loop_active_ = false;
  bool derating_ = false;
  uint64_t overcurrent_run_ = 0;
  uint32_t saturation_count_ = 0;  // 0x2105
  double temperature_C_;
  // Injected faults (0x2203 sub1..4, as last written by SDO or read at a step).
  bool seized_ = false;
  uint16_t friction_permille_ = 1000;
  uint16_t torque_permille_ = 1000;
  bool tach_stuck_ = false;
  double tach_frozen_rad_s_ = 0.0;  // w_frz
  // Stall detection: the period that just ended may be a stall period (it started with a low
  // speed and a high demand); consecutive stall periods.
  bool stall_armed_ = false;
  uint64_t stall_run_ = 0;
  // Outputs of the last step.
  double motor_mean_Nm_ = 0.0;
  double delivered_Nm_ = 0.0;
  double friction_Nm_ = 0.0;
  double rotor_torque_Nm_ = 0.0;
  double demand_Nm_ = 0.0;
  double speed_meas_rad_s_ = 0.0;
  double current_A_ = 0.0;
  uint16_t status_ = 0;
  uint8_t last_error_register_ = 0;
  // EMCY latches.
  bool overspeed_latched_ = false;
  bool overcurrent_latched_ = false;
  bool overtemperature_latched_ = false;
  bool stall_latched_ = false;
  ReactionWheelCounters counters_;
};

}  // namespace hil::rw_driver
