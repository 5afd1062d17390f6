#include "nodes/adcs/wheel_fdir.hpp"

#include <cmath>
#include <stdexcept>

namespace hil::adcs {

WheelFdir::WheelFdir(const WheelFdirParams& p) : p_(p) {
  if (p_.wheels > msg::kMaxWheels) throw std::invalid_argument("wheel FDIR: more wheels than kMaxWheels");
  if (!(p_.period_s > 0.0)) throw std::invalid_argument("wheel FDIR: period_s must be > 0");
  if (!(p_.residual_threshold_Nm > 0.0)) throw std::invalid_argument("wheel FDIR: residual_threshold_Nm must be > 0");
  if (p_.residual_persistence < 1 || p_.residual_persistence > kMaxWindow) {
    throw std::invalid_argument("wheel FDIR: residual_persistence must be in [1, 16]");
  }
  if (!(p_.drive_time_constant_s >= 0.0)) throw std::invalid_argument("wheel FDIR: drive_time_constant_s must be >= 0");
  const double a = p_.drive_time_constant_s / p_.period_s;
  lag_fraction_ = a > 0.0 ? a * (1.0 - std::exp(-1.0 / a)) : 0.0;
  for (std::size_t w = 0; w < p_.wheels; ++w) {
    if (!(p_.rotor_inertia_kg_m2[w] > 0.0)) throw std::invalid_argument("wheel FDIR: rotor inertia must be > 0");
  }
  up_.fill(true);
  last_tick_.fill(-1);
}

bool WheelFdir::isolating_emcy(uint16_t code) noexcept {
  return (code >= 0x2000 && code <= 0x5FFF) || (code >= 0x7000 && code <= 0x7FFF);
}

WheelVerdict WheelFdir::report(std::size_t w, int64_t tick, double h_abs_Nms, double applied_Nm,
                               double commanded_Nm) noexcept {
  if (w >= p_.wheels || isolated_[w]) return WheelVerdict::none;
  auto& H = hist_[w];
  if (tick == last_tick_[w]) return WheelVerdict::none;  // the same report again
  if (last_tick_[w] < 0 || tick != last_tick_[w] + 1) {
    H.count = 0;  // a gap (the wheel was silent): the window starts again
    H.bearing_run = H.drive_run = 0;
  }
  last_tick_[w] = tick;
  constexpr int kRing = kMaxWindow + 1;
  const int slot = H.count % kRing;
  H.h[static_cast<std::size_t>(slot)] = h_abs_Nms;
  H.applied[static_cast<std::size_t>(slot)] = applied_Nm;
  H.cmd[static_cast<std::size_t>(slot)] = commanded_Nm;
  ++H.count;
  const int n = p_.residual_persistence;
  if (H.count <= n) return WheelVerdict::none;  // not a full window yet
  // Window: reports j-n .. j (n + 1 samples, n periods).
  const auto at = [&](int back) { return static_cast<std::size_t>((H.count - 1 - back + kRing) % kRing); };
  double applied_sum = 0.0, drive_sum = 0.0, step_sum = 0.0;
  for (int b = 1; b <= n; ++b) applied_sum += H.applied[at(b)];
  for (int b = 0; b < n; ++b) {
    drive_sum += std::fabs(H.cmd[at(b)] - H.applied[at(b)]);
    step_sum += std::fabs(H.cmd[at(b)] - H.cmd[at(b + 1)]);
  }
  const double nd = static_cast<double>(n);
  const double r = (H.h[at(0)] - H.h[at(n)]) / (nd * p_.period_s) - applied_sum / nd;
  last_r_[w] = r;
  WheelVerdict v = WheelVerdict::none;
  if (std::fabs(r) > p_.residual_threshold_Nm) {
    ++symptoms_;
    if (++H.bearing_run >= n) v = WheelVerdict::isolated_bearing;
  } else {
    H.bearing_run = 0;
  }
  if (v == WheelVerdict::none) {
    if (drive_sum / nd > p_.residual_threshold_Nm + 2.0 * lag_fraction_ * step_sum / nd) {
      ++symptoms_;
      last_r_[w] = drive_sum / nd;
      if (++H.drive_run >= n) v = WheelVerdict::isolated_drive;
    } else {
      H.drive_run = 0;
    }
  }
  if (v != WheelVerdict::none) isolated_[w] = true;
  return v;
}

WheelVerdict WheelFdir::health(std::size_t w, bool up, uint32_t emcy_count, uint16_t last_emcy_code) noexcept {
  if (w >= p_.wheels) return WheelVerdict::none;
  up_[w] = up;
  if (!up) last_tick_[w] = -1;  // its next report starts a new difference
  const bool new_emcy = emcy_count > emcy_seen_[w];
  emcy_seen_[w] = emcy_count;
  if (new_emcy && p_.isolate_on_emcy && !isolated_[w] && isolating_emcy(last_emcy_code)) {
    isolated_[w] = true;
    return WheelVerdict::isolated_emcy;
  }
  return WheelVerdict::none;
}

}  // namespace hil::adcs
