#include "nodes/adcs/zhang_hao/jet_firing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::adcs::zhang_hao {

namespace {

[[noreturn]] void fail(const char* type, const std::string& field, const char* what) {
  throw std::invalid_argument(std::string("zhang_hao::") + type + ": " + field + ": " + what);
}

bool finite_positive(double v) { return v > 0.0 && std::isfinite(v); }

const PulseParams& checked(const PulseParams& p) {
  if (!finite_positive(p.period_s)) fail("PulseParams", "period_s", "must be finite and > 0");
  if (!finite_positive(p.min_on_time_s)) {
    fail("PulseParams", "min_on_time_s", "must be finite and > 0");
  }
  if (!(p.resolution_s >= 0.0) || !std::isfinite(p.resolution_s)) {
    fail("PulseParams", "resolution_s", "must be finite and >= 0");
  }
  if (!(p.max_on_time_s >= p.min_on_time_s) || !(p.max_on_time_s <= p.period_s)) {
    fail("PulseParams", "max_on_time_s", "must lie in [min_on_time_s, period_s]");
  }
  return p;
}

std::array<PulseModulator, kSixJets> make_modulators(const PulseParams& p) {
  return {PulseModulator(p), PulseModulator(p), PulseModulator(p),
          PulseModulator(p), PulseModulator(p), PulseModulator(p)};
}

}  // namespace

PulseModulator::PulseModulator(const PulseParams& params) : params_(checked(params)) {}

double PulseModulator::quantise(double d) const noexcept {
  const PulseParams& p = params_;
  const double t_min = p.min_on_time_s, r = p.resolution_s;
  if (!(d > 0.0)) return 0.0;
  if (d < t_min) return d <= t_min - d ? 0.0 : t_min;  // nearest of {0, t_min}, tie: 0
  if (r == 0.0) return std::min(d, p.max_on_time_s);
  // Grid t_min + k r; the slack keeps an exact grid value from rounding down one step.
  const double top = t_min + std::floor((p.max_on_time_s - t_min) / r + 1e-9) * r;
  if (d >= top) return top;
  const double lo = t_min + std::floor((d - t_min) / r + 1e-9) * r;
  const double up = lo + r;
  return (d - lo) <= (up - d) ? lo : up;  // tie: the shorter pulse
}

double PulseModulator::modulate(double request_s, double cap_s) noexcept {
  double demand = request_s + carry_s_;
  if (demand > cap_s) demand = cap_s;
  const double t = quantise(demand);
  carry_s_ = demand - t;
  return t;
}

JetFiring::JetFiring(const JetFiringParams& params)
    : params_(params), modulator_(checked(params.pulse)) {
  torque_Nm_ = params.jet_torque_B.norm();
  if (!finite_positive(torque_Nm_)) fail("JetFiringParams", "jet_torque_B", "zero or not finite");
  if (!finite_positive(params.gain_per_s)) {
    fail("JetFiringParams", "gain_per_s", "must be finite and > 0");
  }
  if (params.gain_per_s * params.pulse.period_s >= 1.0) {
    fail("JetFiringParams", "gain_per_s", "gain x period must be < 1");
  }
  if (!finite_positive(params.stop_momentum_Nms)) {
    fail("JetFiringParams", "stop_momentum_Nms", "must be finite and > 0");
  }
  m_B_ = -params.jet_torque_B / torque_Nm_;
}

double JetFiring::minimum_impulse_bit_Nms() const noexcept {
  return torque_Nm_ * params_.pulse.min_on_time_s;
}

JetFiringOutput JetFiring::step(const Eigen::Vector3d& H_B) noexcept {
  JetFiringOutput out;
  out.along_jet_Nms = H_B.dot(m_B_);
  out.done = H_B.norm() <= params_.stop_momentum_Nms;
  if (out.done || !(out.along_jet_Nms > 0.0)) {
    // Nothing the jet can remove (or nothing left): drop any carried residual, which belongs
    // to a momentum that is no longer there.
    modulator_.reset();
    return out;
  }
  const double cap = out.along_jet_Nms / torque_Nm_;  // on-time that removes h_m exactly
  double request = params_.gain_per_s * out.along_jet_Nms * params_.pulse.period_s / torque_Nm_;
  if (params_.terminal_floor && cap >= 0.5 * params_.pulse.min_on_time_s) {
    request = std::max(request, std::min(params_.pulse.min_on_time_s, cap));
  }
  out.request_s = request;
  out.on_time_s = modulator_.modulate(request, cap);
  return out;
}

SixJetDamping::SixJetDamping(const SixJetParams& params)
    : params_(params), modulators_(make_modulators(checked(params.pulse))) {
  for (std::size_t i = 0; i < kSixJets; ++i) {
    const double n = params.jet_torque_B[i].norm();
    if (!finite_positive(n)) {
      fail("SixJetParams", "jet_torque_B[" + std::to_string(i) + "]", "zero or not finite");
    }
  }
  if (!finite_positive(params.stop_momentum_Nms)) {
    fail("SixJetParams", "stop_momentum_Nms", "must be finite and > 0");
  }
}

void SixJetDamping::reset() noexcept {
  for (auto& m : modulators_) m.reset();
}

SixJetOutput SixJetDamping::step(const Eigen::Vector3d& H_B, const std::array<bool, kSixJets>& available) noexcept {
  SixJetOutput out;
  out.done = H_B.norm() <= params_.stop_momentum_Nms;
  if (out.done) {
    reset();
    return out;
  }
  // The LP over the available jets only; their on-times mapped back to the six slots.
  std::array<Eigen::Vector3d, kSixJets> torque{};
  std::array<std::size_t, kSixJets> slot{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < kSixJets; ++i) {
    if (!available[i]) continue;
    torque[n] = params_.jet_torque_B[i];
    slot[n++] = i;
  }
  JetSelection plan;
  if (n > 0) {
    const JetSelection sub = select_jets_to_remove(std::span<const Eigen::Vector3d>(torque.data(), n), H_B);
    plan.status = sub.status;
    plan.total_on_time_s = sub.total_on_time_s;
    for (std::size_t k = 0; k < n; ++k) plan.on_time_s[slot[k]] = sub.on_time_s[k];
  } else {
    plan.status = JetSelectionStatus::infeasible;
  }
  out.status = plan.status;
  if (plan.status != JetSelectionStatus::ok) {
    reset();
    return out;
  }
  out.planned_total_s = plan.total_on_time_s;
  double longest = 0.0;
  for (std::size_t i = 0; i < kSixJets; ++i) longest = std::max(longest, plan.on_time_s[i]);
  const double t_max = params_.pulse.max_on_time_s;
  const double scale = longest > t_max ? t_max / longest : 1.0;
  for (std::size_t i = 0; i < kSixJets; ++i) {
    out.on_time_s[i] = modulators_[i].modulate(scale * plan.on_time_s[i], plan.on_time_s[i]);
  }
  return out;
}

}  // namespace hil::adcs::zhang_hao
