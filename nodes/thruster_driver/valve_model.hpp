#pragma once
/// @file valve_model.hpp
/// The physics of the emulated thruster-valve bank: the DeviceModel (NodeApplication) of the
/// canopen::Node built from config/devices/thruster_valve.eds. One device drives up to 8
/// solenoid valves (each feeding 1 nozzle, or 2 fired together for a balanced couple) behind one
/// latch valve, fed from a blow-down propellant tank.
///
/// Life cycle (the runtime's contract, see nodes/common/device_model.hpp):
///   ThrusterValveModel model(params, control_period_s);   // validates, throws invalid_argument
///   canopen::Node node(load_object_dictionary(eds, id), NodeConfig{...}, &model);
///   model.attach(node);
///   model.configure();        // checks the EDS has every object used, writes the configured
///                             // values and the initial state (throws std::invalid_argument)
///   node.boot(now);
///   per SYNC: node.on_frame(SYNC) -> on_sync -> step(tick, true, now); when stopped the runtime
///   calls step(tick, false, now); then it reads delivered_on_time_s(v) / thrust_N(v).
///
/// Objects (units in nodes/thruster_driver/README.md): read 0x2000 sub v (on-time command [us],
/// consumed: set back to 0 once read, a command is one firing), 0x2001 (minimum on-time [us]),
/// 0x2201 (latch command), 0x2203 (fault injection); written 0x2100 sub v (delivered on-time,
/// impulse-equivalent [us]), 0x2101 sub v (cycles), 0x2200 (latch state), 0x2202 (detected
/// fault mask), 0x2300 (propellant [mg]), 0x2301 (tank pressure [Pa]).
///
/// ---------------------------------------------------------------------------------------------
/// Physics of one SYNC window [0, dt), dt = control_period_s, times from the window start
/// ---------------------------------------------------------------------------------------------
/// Command (valve v, c = 0x2000 sub v+1 * 1e-6 s, read at this SYNC):
///   c == 0                         -> nothing;
///   c <  t_min                     -> not fired, counted below_min; t_min = max(0x2001 * 1e-6,
///                                     ValveSpec::min_on_time_s);
///   c >  dt                        -> cut to dt, counted clipped;
///   otherwise the coil is energised over [0, c): the poppet opens at t_o = opening_delay_s and
///   closes at t_c = c + closing_delay_s (both delays < dt, so t_c < 2 dt).
/// Carry: the part of an opening past the window end, t_c - dt, keeps the valve open over
///   [0, t_c - dt) of the next window. When a new firing opens before the carried closing
///   (t_o <= carry) the two merge into one opening (the poppet never closed: no new cycle), so
///   back-to-back full-window commands keep the valve open as long as opening_delay_s <=
///   closing_delay_s.
/// Cycle count (0x2101 sub v, counters().cycles[v]): firings that start a new opening, i.e.
///   drive pulses from a closed poppet (faults do not change it: the electronics counts what it
///   drives).
/// Feed: the valves get propellant while the latch valve is open (0x2201 != 0, read each SYNC)
///   and the tank is not empty. Blow-down tank, isothermal pressurant, at the window start:
///     V_used = m_used / rho,        p = p0 * V_gas0 / (V_gas0 + V_used),
///     s = p / p0 (feed scale: thrust proportional to feed pressure; Isp held constant).
/// Thrust of one nozzle, F(t) = F_nom * l(t), with l the dimensionless chamber level following
///   a first-order lag towards the target u (u = s * g while the poppet is open and the valve is
///   fed, u = 0 otherwise; g = 1 - degradation for a degraded valve, else 1):
///     dl/dt = (u - l) / tau,  tau = tau_rise when u >= l, tau_decay when u < l,
///   which over a segment of length L with constant u, starting from l0, is (closed form,
///   exact, no sub-steps):
///     l(L)     = u + (l0 - u) e^(-L/tau)
///     int l dt = u L + (l0 - u) tau (1 - e^(-L/tau))           (tau = 0: l = u, int = u L)
///   So an isolated pulse from rest with an open time T = t_c - t_o delivers
///     I / F_nom = s g [T - tau_rise (1 - e^(-T/tau_rise)) + (1 - e^(-T/tau_rise)) tau_decay],
///   its last term spread over the closing tail; with tau_rise == tau_decay this is exactly
///   s g T, and with opening_delay_s == closing_delay_s, T = c: the impulse bit of a command is
///   F_nom * c, only shifted by the delay. The level at the window end is carried: a tail that
///   falls past the window end is delivered (and accounted) in the next window.
/// Effect for the plant: delivered_on_time_s(v) = int_window l dt (the window's impulse of one
///   nozzle divided by F_nom: the equivalent full-thrust on-time from the window start, <= dt),
///   thrust_N(v) = F_nom = ValveSpec::thrust_N. 0x2100 sub v+1 = round(delivered_on_time_s * 1e6)
///   (impulse-equivalent, not the time the poppet was open).
/// Propellant: mdot = F / (Isp g0) per nozzle while thrusting, so per window
///     dm = sum_v nozzles_v F_nom,v I_v / (Isp_v g0),      g0 = 9.80665 m/s^2,
///   Isp_v = ValveSpec::isp_s when > 0, else ValveParams::isp_s. When dm exceeds what is left,
///   every valve's window impulse is scaled by k = m_left / dm, the tank is empty (m_left = 0)
///   and the levels drop to 0; afterwards no valve thrusts (u = 0). 0x2300 = round(m_left * 1e6)
///   [mg], 0x2301 = round(p) [Pa].
///
/// Valve faults (injected through 0x2203, physical: they persist across an NMT reset):
///   stuck closed (0x2203 sub1 bit v): the poppet never opens (the carried tail still decays);
///   stuck open   (0x2203 sub2 bit v): the poppet is open over the whole window, commanded or
///                not (the latch valve and an empty tank still stop the flow);
///   degraded     (0x2203 sub3 bit v): target scaled by g = 1 - 0x2203 sub4 / 1000;
///   leaking      (0x2203 sub5 bit v): while the poppet is closed the target is s * lambda
///                instead of 0, lambda = 0x2203 sub6 / 1000 (the latch valve and an empty tank
///                still stop the flow; s as above).
///   Stuck closed takes precedence over stuck open; degradation applies on top of either, a
///   leak to the closed parts of the window of any of them.
/// Fault detection (what a chamber-pressure or valve-current monitor sees): the device runs the
///   healthy valve alongside (same command, feed and carry, no fault) and compares its window
///   integral I_exp with the real one I_act, with the threshold
///     thr = max(fault_detect_fraction * I_exp, fault_detect_min_s).
///   Nothing is learnt while the valve is not fed (latch closed, tank empty): the bits keep
///   their values. Otherwise, per valve:
///     "more" bit  = I_act - I_exp > thr                   (every fed window: a closed valve
///                                                           that should be closed is evidence)
///     "less" bit  = I_exp - I_act > thr, updated only in windows where the valve was fired or
///                   I_exp > fault_detect_min_s (a valve that is not used shows nothing);
///   fault mask (0x2202) = less | more. So a stuck-closed or degraded valve is flagged at its
///   first firing and cleared at the first firing that agrees again; a stuck-open valve is
///   flagged at once and cleared once its flow has stopped. A degradation below
///   fault_detect_fraction goes undetected.
///
/// EMCY (CiA 301 codes; frame 0x080 + id, [code LE, 0x1001, 5 manufacturer bytes]):
///   0x5000 device hardware, register 0x01 (generic): the fault mask became non-zero, or
///          changed (re-sent with the new bytes). Manufacturer bytes: [0] fault mask (0x2202),
///          [1] valves delivering less than expected (stuck closed, degraded), [2] valves
///          delivering more (stuck open), [3..4] 0. Cleared (error reset, code 0x0000) when the
///          mask returns to 0.
///   0xFF01 propellant depleted (manufacturer), register 0x81 (generic + manufacturer): the tank
///          ran empty. Manufacturer bytes: [0] valves fired in that window, [1..4] propellant
///          used since power-on [mg] (u32 LE). Cleared when propellant is available again (never
///          in a run: there is no refill).
///   After an NMT reset node (the stack forgets active EMCYs) an active condition is raised
///   again at the next SYNC.
///
/// Stopped (step(tick, false, now)): no new firing; the commands in 0x2000 are discarded
/// (counted ignored), a carried opening and the tail go on and are delivered and accounted; a
/// stuck-open valve still thrusts.
///
/// NMT reset node restores the dictionary defaults; on_reset writes back what the device keeps:
/// the configured minimum on-time, the latch position (a bistable latch valve keeps its
/// position; 0x2201 reads it back), the propellant, pressure, cycle counts, fault mask and the
/// injected faults.
///
/// Real-time note: step(), on_reset() and the getters do not allocate, throw or block. The
/// constructor, configure() and load_valve_params() are configure-time (they may throw).
/// Not thread-safe: called from the node's thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "bus/canopen/node.hpp"
#include "nodes/common/device_model.hpp"
#include "nodes/common/yaml_reader.hpp"

namespace hil::thruster_driver {

/// Valves one device drives (0x2000 sub 1..8).
inline constexpr std::size_t kMaxValves = 8;

/// EMCY error codes of this device.
inline constexpr uint16_t kEmcyValveFault = 0x5000;          ///< device hardware
inline constexpr uint16_t kEmcyPropellantDepleted = 0xFF01;  ///< manufacturer-specific

/// Standard gravity for Isp [m/s^2].
inline constexpr double kG0 = 9.80665;

/// One valve as the spacecraft model describes its thruster (config/spacecraft/*.yaml,
/// ThrusterSpec). The runtime fills these; load_valve_params() sets thrust_N to the
/// datasheet nominal_thrust_N, nozzles 1, isp_s 0 and min_on_time_s 0.
struct ValveSpec {
  double thrust_N = 1.0;       ///< [N] F_nom of one nozzle at the tank's initial pressure, > 0
  int nozzles = 1;             ///< nozzles the valve opens together (ThrusterSpec::nozzle_count)
  double isp_s = 0.0;          ///< [s] specific impulse; 0 = use ValveParams::isp_s
  double min_on_time_s = 0.0;  ///< [s] thruster's minimum on-time, >= 0 (applied with 0x2001)
};

/// Device parameters: the `model:` mapping of config/devices/thruster_valve.yaml (datasheet
/// class of a 1 N hydrazine monopropellant thruster), plus the valves from the spacecraft.
struct ValveParams {
  double opening_delay_s = 0.005;         ///< [s] coil energised -> poppet open, 0 <= . < dt
  double closing_delay_s = 0.005;         ///< [s] coil de-energised -> poppet closed, 0 <= . < dt
  double rise_time_constant_s = 0.004;    ///< [s] tau_rise of the thrust build-up, >= 0
  double decay_time_constant_s = 0.004;   ///< [s] tau_decay of the thrust tail, >= 0
  double nominal_thrust_N = 1.0;          ///< [N] datasheet thrust, default of ValveSpec::thrust_N
  double isp_s = 220.0;                   ///< [s] steady-state Isp (valves without their own)
  double min_on_time_s = 0.002;           ///< [s] written into 0x2001 (0..0.1 s, whole us)
  double propellant_mass_kg = 4.0;        ///< [kg] initial load (0x2300, < 4294 kg)
  double tank_pressure_Pa = 2.2e6;        ///< [Pa] p0: initial pressure, F_nom holds at it
  double pressurant_volume_m3 = 1.33e-3;  ///< [m^3] V_gas0, initial pressurant volume, > 0
  double propellant_density_kg_m3 = 1004.0;  ///< [kg/m^3] rho, > 0
  double fault_detect_fraction = 0.1;        ///< relative mismatch flagged as a fault, (0, 1)
  double fault_detect_min_s = 0.0005;        ///< [s] smallest mismatch flagged (equivalent on-time)
  bool latch_open_at_power_on = true;        ///< latch valve position at power-on

  /// Valves in use, 1..kMaxValves (runtime: the node's thrusters). Commands to others are
  /// ignored (counted).
  std::size_t valve_count = kMaxValves;
  std::array<ValveSpec, kMaxValves> valves{};  ///< from the spacecraft model (runtime)
};

/// Reads and validates the `model:` mapping (keys: those of ValveParams but valve_count and
/// valves, see config/devices/thruster_valve.yaml; every key is required). Throws
/// config::ConfigError "FILE:LINE: key 'model.X': reason" for an unknown key, a missing key,
/// a non-number, or a value out of range (delays 0..0.05 s, time constants 0..0.05 s, thrust
/// (0, 100] N, Isp (0, 500] s, min on-time 0..0.1 s, propellant (0, 4294] kg, pressure
/// (0, 4.29e9] Pa, volume and density > 0, fault_detect_fraction (0, 1), fault_detect_min_s
/// >= 0).
[[nodiscard]] ValveParams load_valve_params(const config::YamlReader& model);

/// What the runtime writes into its metrics file.
struct ValveCounters {
  uint64_t windows = 0;          ///< step() calls (SYNC windows, enabled or not)
  uint64_t stopped_windows = 0;  ///< of those, with the node stopped
  uint64_t commands = 0;         ///< non-zero on-time commands read for configured valves
  uint64_t ignored = 0;          ///< non-zero commands not executed: valve index >= valve_count
                                 ///< or node stopped
  uint64_t below_min = 0;        ///< commands shorter than the minimum on-time (not fired)
  uint64_t clipped = 0;          ///< commands longer than the window (cut to it)
  uint64_t unfed = 0;            ///< firings with the latch closed or the tank empty
  uint64_t faults_detected = 0;  ///< fault-mask bits that went 0 -> 1
  std::array<uint32_t, kMaxValves> cycles{};  ///< openings per valve (as 0x2101)
  double impulse_Ns = 0.0;                    ///< [N s] delivered, all valves and nozzles
  double propellant_used_kg = 0.0;            ///< [kg] used since power-on
};

class ThrusterValveModel final : public node::DeviceModel {
 public:
  /// Throws std::invalid_argument for control_period_s <= 0 or > 1 s, a delay >= the period,
  /// valve_count outside 1..kMaxValves, a valve with thrust_N <= 0, nozzles < 1, isp_s < 0 or
  /// min_on_time_s < 0, or a parameter outside the ranges of load_valve_params().
  ThrusterValveModel(const ValveParams& params, double control_period_s);

  /// After attach(node), before node.boot(): checks that the dictionary has every object the
  /// model uses with its type (throws std::invalid_argument "thruster valve model: object
  /// 0x2203sub4 missing" otherwise; std::logic_error when not attached), then writes the
  /// configuration (0x2001 = min_on_time_s, 0x2201 = latch position, 0x2203 = no fault) and the
  /// measured objects (0x2100, 0x2101, 0x2200, 0x2202, 0x2300 = load, 0x2301 = p0).
  void configure();

  void step(uint64_t tick, bool enabled, int64_t now_ns) noexcept override;
  void on_reset(canopen::NmtCommand which, int64_t now_ns) noexcept override;

  // --- the physical effect of the last window, per valve v (0-based; 0 for v >= count) ---
  /// [s] equivalent full-thrust on-time from the window start (impulse of one nozzle / F_nom).
  [[nodiscard]] double delivered_on_time_s(std::size_t v) const noexcept;
  /// [N] F_nom of one nozzle (the plant applies it for delivered_on_time_s).
  [[nodiscard]] double thrust_N(std::size_t v) const noexcept;
  [[nodiscard]] std::span<const double, kMaxValves> delivered_on_times_s() const noexcept {
    return delivered_;
  }

  // --- state ---
  [[nodiscard]] std::size_t valve_count() const noexcept { return p_.valve_count; }
  [[nodiscard]] double propellant_kg() const noexcept { return propellant_kg_; }  ///< [kg] left
  [[nodiscard]] double tank_pressure_Pa() const noexcept;                         ///< [Pa]
  [[nodiscard]] bool latch_open() const noexcept { return latch_open_; }
  [[nodiscard]] bool depleted() const noexcept { return propellant_kg_ <= 0.0; }
  [[nodiscard]] uint8_t fault_mask() const noexcept { return fault_mask_; }  ///< as 0x2202
  [[nodiscard]] const ValveCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const ValveParams& params() const noexcept { return p_; }
  [[nodiscard]] double control_period_s() const noexcept { return dt_; }

 private:
  struct ValveState {
    double carry_s = 0.0;    // poppet (healthy schedule) open over [0, carry) of this window
    double level = 0.0;      // l of the real valve at the window start
    double level_exp = 0.0;  // l of the healthy valve run alongside
  };

  void write_configuration() noexcept;  // 0x2001, 0x2201, 0x2203 (configure, reset node)
  void write_state() noexcept;          // measured objects
  void read_inputs() noexcept;          // latch command, fault injection

  ValveParams p_;
  double dt_;
  std::array<ValveState, kMaxValves> v_{};
  std::array<double, kMaxValves> delivered_{};
  ValveCounters counters_;
  double propellant_kg_;
  bool latch_open_;
  uint8_t fault_mask_ = 0;  // less_mask_ | more_mask_
  uint8_t less_mask_ = 0;   // valves detected delivering less than the healthy valve
  uint8_t more_mask_ = 0;   // valves detected delivering more
  uint8_t stuck_closed_ = 0, stuck_open_ = 0, degraded_ = 0;
  uint16_t degradation_permille_ = 0;
  uint8_t leaking_ = 0;
  uint16_t leak_permille_ = 0;
  std::array<uint8_t, 5> emcy_fault_bytes_{};  // manufacturer bytes of the last 0x5000 sent
  bool emcy_depleted_ = false;                 // depletion EMCY active
  bool configured_ = false;
};

}  // namespace hil::thruster_driver
