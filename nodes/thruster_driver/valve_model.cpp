#include "nodes/thruster_driver/valve_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace hil::thruster_driver {

namespace {

namespace co = canopen;

constexpr uint16_t kCommand = 0x2000;
constexpr uint16_t kMinOnTime = 0x2001;
constexpr uint16_t kDelivered = 0x2100;
constexpr uint16_t kCycles = 0x2101;
constexpr uint16_t kLatchState = 0x2200;
constexpr uint16_t kLatchCommand = 0x2201;
constexpr uint16_t kFaultMask = 0x2202;
constexpr uint16_t kFaultInjection = 0x2203;
constexpr uint16_t kPropellant = 0x2300;
constexpr uint16_t kPressure = 0x2301;

// Limits shared by the YAML loader and the constructor (the runtime may edit the params).
constexpr double kMaxDelay_s = 0.05;
constexpr double kMaxTau_s = 0.05;
constexpr double kMaxThrust_N = 100.0;
constexpr double kMaxIsp_s = 500.0;
constexpr double kMaxMinOnTime_s = 0.1;       // 0x2001 HighLimit 100000 us
constexpr double kMaxPropellant_kg = 4294.0;  // 0x2300 [mg] in UNSIGNED32
constexpr double kMaxPressure_Pa = 4.29e9;    // 0x2301 [Pa] in UNSIGNED32

uint32_t to_u32(double v) noexcept {
  if (!(v > 0.0)) return 0;
  if (v >= 4294967295.0) return std::numeric_limits<uint32_t>::max();
  return static_cast<uint32_t>(std::lround(v));
}

uint32_t us_of(double s) noexcept { return to_u32(s * 1e6); }

/// Advances the first-order level l towards target u over L seconds; adds int l dt to `area`.
void advance(double& l, double u, double L, double tau_rise, double tau_decay,
             double& area) noexcept {
  if (L <= 0.0) return;
  const double tau = u >= l ? tau_rise : tau_decay;
  if (tau <= 0.0) {
    area += u * L;
    l = u;
    return;
  }
  const double e = std::exp(-L / tau);
  area += u * L + (l - u) * tau * (1.0 - e);
  l = u + (l - u) * e;
}

struct Interval {
  double begin = 0.0;
  double end = 0.0;
};

/// Integrates l over [0, dt) with the poppet open over the (sorted, disjoint) intervals.
double integrate(double& l, const Interval* open, int n, double u_open, double dt, double tau_rise,
                 double tau_decay, double u_closed = 0.0) noexcept {
  double area = 0.0;
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    advance(l, u_closed, open[i].begin - t, tau_rise, tau_decay, area);
    advance(l, u_open, open[i].end - open[i].begin, tau_rise, tau_decay, area);
    t = open[i].end;
  }
  advance(l, u_closed, dt - t, tau_rise, tau_decay, area);
  return area;
}

void check_range(const ValveParams& p) {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("thruster valve model: ") + what);
  };
  need(p.opening_delay_s >= 0.0 && p.opening_delay_s <= kMaxDelay_s,
       "opening_delay_s outside 0..0.05 s");
  need(p.closing_delay_s >= 0.0 && p.closing_delay_s <= kMaxDelay_s,
       "closing_delay_s outside 0..0.05 s");
  need(p.rise_time_constant_s >= 0.0 && p.rise_time_constant_s <= kMaxTau_s,
       "rise_time_constant_s outside 0..0.05 s");
  need(p.decay_time_constant_s >= 0.0 && p.decay_time_constant_s <= kMaxTau_s,
       "decay_time_constant_s outside 0..0.05 s");
  need(p.nominal_thrust_N > 0.0 && p.nominal_thrust_N <= kMaxThrust_N,
       "nominal_thrust_N outside (0, 100] N");
  need(p.isp_s > 0.0 && p.isp_s <= kMaxIsp_s, "isp_s outside (0, 500] s");
  need(p.min_on_time_s >= 0.0 && p.min_on_time_s <= kMaxMinOnTime_s,
       "min_on_time_s outside 0..0.1 s");
  need(p.propellant_mass_kg > 0.0 && p.propellant_mass_kg <= kMaxPropellant_kg,
       "propellant_mass_kg outside (0, 4294] kg");
  need(p.tank_pressure_Pa > 0.0 && p.tank_pressure_Pa <= kMaxPressure_Pa,
       "tank_pressure_Pa outside (0, 4.29e9] Pa");
  need(p.pressurant_volume_m3 > 0.0, "pressurant_volume_m3 must be > 0");
  need(p.propellant_density_kg_m3 > 0.0, "propellant_density_kg_m3 must be > 0");
  need(p.fault_detect_fraction > 0.0 && p.fault_detect_fraction < 1.0,
       "fault_detect_fraction outside (0, 1)");
  need(p.fault_detect_min_s >= 0.0, "fault_detect_min_s must be >= 0");
}

}  // namespace

// --- parameters ---------------------------------------------------------------------------------

ValveParams load_valve_params(const config::YamlReader& model) {
  model.check_keys({"opening_delay_s", "closing_delay_s", "rise_time_constant_s",
                    "decay_time_constant_s", "nominal_thrust_N", "isp_s", "min_on_time_s",
                    "propellant_mass_kg", "tank_pressure_Pa", "pressurant_volume_m3",
                    "propellant_density_kg_m3", "fault_detect_fraction", "fault_detect_min_s",
                    "latch_open_at_power_on"});
  // Every value is a required key in [lo, hi] (lo_open / hi_open exclude the bound).
  auto num = [&](const char* key, double lo, bool lo_open, double hi, bool hi_open) {
    const config::YamlReader n = model.at(key);
    const double v = n.as_double();
    const bool ok =
        std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (!ok) {
      char range[96];
      std::snprintf(range, sizeof range, "%c%g, %g%c", lo_open ? '(' : '[', lo, hi,
                    hi_open ? ')' : ']');
      throw n.error("value " + n.node().Scalar() + " outside " + range);
    }
    return v;
  };
  constexpr double kInf = std::numeric_limits<double>::max();
  ValveParams p;
  p.opening_delay_s = num("opening_delay_s", 0.0, false, kMaxDelay_s, false);
  p.closing_delay_s = num("closing_delay_s", 0.0, false, kMaxDelay_s, false);
  p.rise_time_constant_s = num("rise_time_constant_s", 0.0, false, kMaxTau_s, false);
  p.decay_time_constant_s = num("decay_time_constant_s", 0.0, false, kMaxTau_s, false);
  p.nominal_thrust_N = num("nominal_thrust_N", 0.0, true, kMaxThrust_N, false);
  p.isp_s = num("isp_s", 0.0, true, kMaxIsp_s, false);
  p.min_on_time_s = num("min_on_time_s", 0.0, false, kMaxMinOnTime_s, false);
  p.propellant_mass_kg = num("propellant_mass_kg", 0.0, true, kMaxPropellant_kg, false);
  p.tank_pressure_Pa = num("tank_pressure_Pa", 0.0, true, kMaxPressure_Pa, false);
  p.pressurant_volume_m3 = num("pressurant_volume_m3", 0.0, true, kInf, false);
  p.propellant_density_kg_m3 = num("propellant_density_kg_m3", 0.0, true, kInf, false);
  p.fault_detect_fraction = num("fault_detect_fraction", 0.0, true, 1.0, true);
  p.fault_detect_min_s = num("fault_detect_min_s", 0.0, false, kInf, false);
  p.latch_open_at_power_on = model.at("latch_open_at_power_on").as_bool();
  p.valve_count = kMaxValves;
  for (ValveSpec& v : p.valves) v = ValveSpec{p.nominal_thrust_N, 1, 0.0, 0.0};
  return p;
}

// --- model --------------------------------------------------------------------------------------

ThrusterValveModel::ThrusterValveModel(const ValveParams& params, double control_period_s)
    : p_(params),
      dt_(control_period_s),
      propellant_kg_(params.propellant_mass_kg),
      latch_open_(params.latch_open_at_power_on) {
  if (!(dt_ > 0.0 && dt_ <= 1.0)) {
    throw std::invalid_argument("thruster valve model: control period outside (0, 1] s");
  }
  check_range(p_);
  if (p_.opening_delay_s >= dt_ || p_.closing_delay_s >= dt_) {
    throw std::invalid_argument(
        "thruster valve model: opening/closing delay not shorter than the control period");
  }
  if (p_.valve_count < 1 || p_.valve_count > kMaxValves) {
    throw std::invalid_argument("thruster valve model: valve_count outside 1..8");
  }
  for (std::size_t i = 0; i < p_.valve_count; ++i) {
    const ValveSpec& v = p_.valves[i];
    if (!(v.thrust_N > 0.0) || v.nozzles < 1 || !(v.isp_s >= 0.0) || !(v.min_on_time_s >= 0.0)) {
      throw std::invalid_argument("thruster valve model: valve " + std::to_string(i + 1) +
                                  ": needs thrust_N > 0, nozzles >= 1, isp_s >= 0, "
                                  "min_on_time_s >= 0");
    }
  }
}

void ThrusterValveModel::configure() {
  if (!attached()) throw std::logic_error("thruster valve model: configure() before attach()");
  const co::ObjectDictionary& od = node().od();
  auto need = [&](uint16_t index, uint8_t sub, co::DataType type) {
    const co::SubObject* s = od.find(index, sub);
    if (s == nullptr || s->type() != type) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "thruster valve model: object 0x%04Xsub%u %s", index,
                    static_cast<unsigned>(sub), s == nullptr ? "missing" : "has the wrong type");
      throw std::invalid_argument(buf);
    }
  };
  for (uint8_t sub = 1; sub <= kMaxValves; ++sub) {
    need(kCommand, sub, co::DataType::unsigned32);
    need(kDelivered, sub, co::DataType::unsigned32);
    need(kCycles, sub, co::DataType::unsigned32);
  }
  need(kMinOnTime, 0, co::DataType::unsigned32);
  need(kLatchState, 0, co::DataType::unsigned8);
  need(kLatchCommand, 0, co::DataType::unsigned8);
  need(kFaultMask, 0, co::DataType::unsigned8);
  need(kFaultInjection, 1, co::DataType::unsigned8);
  need(kFaultInjection, 2, co::DataType::unsigned8);
  need(kFaultInjection, 3, co::DataType::unsigned8);
  need(kFaultInjection, 4, co::DataType::unsigned16);
  need(kFaultInjection, 5, co::DataType::unsigned8);
  need(kFaultInjection, 6, co::DataType::unsigned16);
  need(kPropellant, 0, co::DataType::unsigned32);
  need(kPressure, 0, co::DataType::unsigned32);
  if (node().od().set<uint32_t>(kMinOnTime, 0, us_of(p_.min_on_time_s)) != co::AbortCode::none) {
    throw std::invalid_argument("thruster valve model: min_on_time_s refused by 0x2001's limits");
  }
  configured_ = true;
  write_configuration();
  write_state();
}

void ThrusterValveModel::write_configuration() noexcept {
  co::ObjectDictionary& od = node().od();
  (void)od.set<uint32_t>(kMinOnTime, 0, us_of(p_.min_on_time_s));
  (void)od.set<uint8_t>(kLatchCommand, 0, latch_open_ ? 1 : 0);
  (void)od.set<uint8_t>(kFaultInjection, 1, stuck_closed_);
  (void)od.set<uint8_t>(kFaultInjection, 2, stuck_open_);
  (void)od.set<uint8_t>(kFaultInjection, 3, degraded_);
  (void)od.set<uint16_t>(kFaultInjection, 4, degradation_permille_);
  (void)od.set<uint8_t>(kFaultInjection, 5, leaking_);
  (void)od.set<uint16_t>(kFaultInjection, 6, leak_permille_);
}

void ThrusterValveModel::write_state() noexcept {
  co::ObjectDictionary& od = node().od();
  for (std::size_t i = 0; i < kMaxValves; ++i) {
    const auto sub = static_cast<uint8_t>(i + 1);
    (void)od.set<uint32_t>(kDelivered, sub, us_of(delivered_[i]));
    (void)od.set<uint32_t>(kCycles, sub, counters_.cycles[i]);
  }
  (void)od.set<uint8_t>(kLatchState, 0, latch_open_ ? 1 : 0);
  (void)od.set<uint8_t>(kFaultMask, 0, fault_mask_);
  (void)od.set<uint32_t>(kPropellant, 0, to_u32(propellant_kg_ * 1e6));
  (void)od.set<uint32_t>(kPressure, 0, to_u32(tank_pressure_Pa()));
}

void ThrusterValveModel::read_inputs() noexcept {
  const co::ObjectDictionary& od = node().od();
  latch_open_ = od.get<uint8_t>(kLatchCommand, 0).value_or(0) != 0;
  stuck_closed_ = od.get<uint8_t>(kFaultInjection, 1).value_or(0);
  stuck_open_ = od.get<uint8_t>(kFaultInjection, 2).value_or(0);
  degraded_ = od.get<uint8_t>(kFaultInjection, 3).value_or(0);
  degradation_permille_ =
      std::min<uint16_t>(od.get<uint16_t>(kFaultInjection, 4).value_or(0), 1000);
  leaking_ = od.get<uint8_t>(kFaultInjection, 5).value_or(0);
  leak_permille_ = std::min<uint16_t>(od.get<uint16_t>(kFaultInjection, 6).value_or(0), 1000);
}

double ThrusterValveModel::tank_pressure_Pa() const noexcept {
  const double used_m3 = (p_.propellant_mass_kg - propellant_kg_) / p_.propellant_density_kg_m3;
  return p_.tank_pressure_Pa * p_.pressurant_volume_m3 / (p_.pressurant_volume_m3 + used_m3);
}

double ThrusterValveModel::delivered_on_time_s(std::size_t v) const noexcept {
  return v < kMaxValves ? delivered_[v] : 0.0;
}

double ThrusterValveModel::thrust_N(std::size_t v) const noexcept {
  return v < p_.valve_count ? p_.valves[v].thrust_N : 0.0;
}

void ThrusterValveModel::on_reset(canopen::NmtCommand which, int64_t /*now_ns*/) noexcept {
  if (which != canopen::NmtCommand::reset_node || !configured_) return;
  // The stack restored every default and forgot its active EMCYs: put back what the device
  // keeps, and raise an active condition again at the next SYNC.
  write_configuration();
  write_state();
  emcy_fault_bytes_ = {};
  emcy_depleted_ = false;
}

void ThrusterValveModel::step(uint64_t /*tick*/, bool enabled, int64_t now_ns) noexcept {
  if (!attached()) return;
  ++counters_.windows;
  if (!enabled) ++counters_.stopped_windows;
  read_inputs();
  co::ObjectDictionary& od = node().od();

  const double min_od_s = od.get<uint32_t>(kMinOnTime, 0).value_or(0) * 1e-6;
  const bool fed = latch_open_ && propellant_kg_ > 0.0;
  const double scale = fed ? tank_pressure_Pa() / p_.tank_pressure_Pa : 0.0;
  const double tr = p_.rise_time_constant_s;
  const double td = p_.decay_time_constant_s;

  std::array<double, kMaxValves> act{};   // window integral of l, real valve [s]
  std::array<double, kMaxValves> expd{};  // same, healthy valve
  std::array<bool, kMaxValves> fired{};
  uint8_t fired_mask = 0;
  double dm_kg = 0.0;

  for (std::size_t i = 0; i < kMaxValves; ++i) {
    const auto sub = static_cast<uint8_t>(i + 1);
    const uint32_t cmd_us = od.get<uint32_t>(kCommand, sub).value_or(0);
    if (cmd_us != 0) (void)od.set<uint32_t>(kCommand, sub, 0u);  // one command, one firing
    if (i >= p_.valve_count) {
      if (cmd_us != 0) ++counters_.ignored;
      continue;
    }
    const ValveSpec& spec = p_.valves[i];
    ValveState& s = v_[i];

    // Drive: the command of this window.
    double on_s = 0.0;
    if (cmd_us != 0) {
      if (!enabled) {
        ++counters_.ignored;
      } else {
        ++counters_.commands;
        on_s = cmd_us * 1e-6;
        const double t_min = std::max(min_od_s, spec.min_on_time_s);
        if (on_s + 1e-12 < t_min) {
          ++counters_.below_min;
          on_s = 0.0;
        } else if (on_s > dt_) {
          ++counters_.clipped;
          on_s = dt_;
        }
      }
    }

    // Poppet of the healthy valve: [0, carry) carried, [t_o, t_c) of this firing.
    Interval open[2];
    int n = 0;
    double carry_next = 0.0;
    const double carry = std::min(s.carry_s, dt_);
    if (on_s > 0.0) {
      fired[i] = true;
      fired_mask = static_cast<uint8_t>(fired_mask | (1u << i));
      if (!fed) ++counters_.unfed;
      const double t_o = p_.opening_delay_s;
      const double t_c = on_s + p_.closing_delay_s;
      if (carry > 0.0 && t_o <= carry) {
        const double end = std::max(carry, t_c);
        open[n++] = {0.0, std::min(end, dt_)};
        carry_next = std::max(0.0, end - dt_);
      } else {
        if (carry > 0.0) open[n++] = {0.0, carry};
        open[n++] = {t_o, std::min(t_c, dt_)};
        carry_next = std::max(0.0, t_c - dt_);
        ++counters_.cycles[i];
      }
    } else if (carry > 0.0) {
      open[n++] = {0.0, carry};
    }
    s.carry_s = carry_next;

    // Thrust: the healthy valve, and the real one with its injected faults.
    const uint8_t bit = static_cast<uint8_t>(1u << i);
    expd[i] = integrate(s.level_exp, open, n, scale, dt_, tr, td);
    const double g = (degraded_ & bit) ? 1.0 - degradation_permille_ / 1000.0 : 1.0;
    // A leak lets the fraction lambda of the nominal flow through a closed poppet.
    const double leak = (leaking_ & bit) ? scale * leak_permille_ / 1000.0 : 0.0;
    if (stuck_closed_ & bit) {
      act[i] = integrate(s.level, nullptr, 0, 0.0, dt_, tr, td, leak);
    } else if (stuck_open_ & bit) {
      const Interval whole{0.0, dt_};
      act[i] = integrate(s.level, &whole, 1, scale * g, dt_, tr, td, leak);
    } else {
      act[i] = integrate(s.level, open, n, scale * g, dt_, tr, td, leak);
    }
    const double isp = spec.isp_s > 0.0 ? spec.isp_s : p_.isp_s;
    dm_kg += spec.nozzles * spec.thrust_N * act[i] / (isp * kG0);
  }

  // Propellant: a tank that runs dry cuts every valve's window in the same proportion.
  bool ran_dry = false;
  if (dm_kg > propellant_kg_) {
    const double k = dm_kg > 0.0 ? propellant_kg_ / dm_kg : 0.0;
    for (std::size_t i = 0; i < p_.valve_count; ++i) {
      act[i] *= k;
      expd[i] *= k;
      v_[i].level = 0.0;
      v_[i].level_exp = 0.0;
    }
    dm_kg = propellant_kg_;
    ran_dry = true;
  }
  propellant_kg_ = ran_dry ? 0.0 : propellant_kg_ - dm_kg;
  counters_.propellant_used_kg += dm_kg;

  // Effect, accounting and fault detection.
  for (std::size_t i = 0; i < kMaxValves; ++i) {
    if (i >= p_.valve_count) {
      delivered_[i] = 0.0;
      continue;
    }
    const ValveSpec& spec = p_.valves[i];
    delivered_[i] = act[i];
    counters_.impulse_Ns += spec.nozzles * spec.thrust_N * act[i];
    if (!fed) continue;  // nothing flows: the monitor learns nothing
    const auto bit = static_cast<uint8_t>(1u << i);
    const double threshold = std::max(p_.fault_detect_fraction * expd[i], p_.fault_detect_min_s);
    // Too much thrust shows whenever the valve is fed; too little only when thrust is expected.
    more_mask_ = act[i] - expd[i] > threshold ? (more_mask_ | bit) : (more_mask_ & ~bit);
    if (fired[i] || expd[i] > p_.fault_detect_min_s) {
      less_mask_ = expd[i] - act[i] > threshold ? (less_mask_ | bit) : (less_mask_ & ~bit);
    }
  }
  const auto mask = static_cast<uint8_t>(less_mask_ | more_mask_);
  for (std::size_t i = 0; i < kMaxValves; ++i) {
    const auto bit = static_cast<uint8_t>(1u << i);
    if ((mask & bit) && !(fault_mask_ & bit)) ++counters_.faults_detected;
  }
  fault_mask_ = mask;

  write_state();

  // EMCY: valve fault (re-sent when the masks change), propellant depleted.
  const std::array<uint8_t, 5> fault_bytes{fault_mask_, less_mask_, more_mask_, 0, 0};
  if (fault_bytes != emcy_fault_bytes_) {
    if (fault_mask_ != 0) {
      (void)node().raise_emcy(kEmcyValveFault, co::emcy::kRegGeneric, fault_bytes, now_ns);
    } else if (emcy_fault_bytes_[0] != 0) {
      (void)node().clear_emcy(kEmcyValveFault, now_ns);
    }
    emcy_fault_bytes_ = fault_bytes;
  }
  const uint32_t used_mg = to_u32(counters_.propellant_used_kg * 1e6);
  const std::array<uint8_t, 5> dry_bytes{
      fired_mask, static_cast<uint8_t>(used_mg), static_cast<uint8_t>(used_mg >> 8),
      static_cast<uint8_t>(used_mg >> 16), static_cast<uint8_t>(used_mg >> 24)};
  (void)emcy_condition(depleted(), emcy_depleted_, kEmcyPropellantDepleted,
                       co::emcy::kRegGeneric | co::emcy::kRegManufacturer, dry_bytes, now_ns);
}

}  // namespace hil::thruster_driver
