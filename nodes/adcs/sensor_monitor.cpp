#include "nodes/adcs/sensor_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

namespace hil::adcs {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
/// Median of the chi distribution with 3 degrees of freedom: the median norm of a 3-vector of
/// independent unit normals.
constexpr double kChi3Median = 1.5382;

/// The mean body rate that turns attitude q0 into q1 in dt (rotation vector of q0^-1 q1 over
/// dt; the measured q_BN rotates body vectors into N, so q0^-1 q1 is the turn in body axes).
Eigen::Vector3d mean_rate(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1, double dt) noexcept {
  Eigen::Quaterniond dq = q0.conjugate() * q1;
  dq.normalize();
  if (dq.w() < 0.0) dq.coeffs() = -dq.coeffs();
  const Eigen::Vector3d v = dq.vec();
  const double s = v.norm();
  const double angle = 2.0 * std::atan2(s, dq.w());
  const double k = s > 1e-15 ? angle / s : 2.0;  // small turns: angle / s -> 2
  return v * (k / dt);
}

}  // namespace

SensorMonitorConfig SensorMonitorConfig::defaults(double gyro_noise_rad_s, double period_s) noexcept {
  SensorMonitorConfig c;
  c.period_s = period_s;
  c.gyro_noise_rad_s = gyro_noise_rad_s;
  const double w = period_s > 0.0 ? std::round(2.0 / period_s) : static_cast<double>(SensorMonitor::kMaxWindow);
  c.window = static_cast<std::size_t>(std::clamp(w, static_cast<double>(SensorMonitor::kMinWindow),
                                                 static_cast<double>(SensorMonitor::kMaxWindow)));
  return c;
}

double SensorMonitorConfig::bias_threshold(double sigma_rad_s) const noexcept {
  // The window's mean residual has sigma / sqrt(window) per axis from white gyro noise.
  const double sigma = std::max(gyro_noise_rad_s, sigma_rad_s);
  return std::max(bias_floor_rad_s, bias_sigmas * sigma / std::sqrt(static_cast<double>(window)));
}

double SensorMonitorConfig::noise_threshold() const noexcept {
  return std::max(noise_floor_rad_s, noise_factor * gyro_noise_rad_s);
}

SensorMonitor::SensorMonitor(const SensorMonitorConfig& cfg) : cfg_(cfg) {
  auto bad = [](const std::string& why) { throw std::invalid_argument("sensor monitor: " + why); };
  if (!(cfg.period_s > 0.0) || !std::isfinite(cfg.period_s)) bad("period_s must be > 0");
  if (cfg.window < kMinWindow || cfg.window > kMaxWindow) {
    bad("window must be in [" + std::to_string(kMinWindow) + ", " + std::to_string(kMaxWindow) + "] samples");
  }
  if (cfg.invalid_ticks < 1 || cfg.ok_ticks < 1) bad("invalid_ticks and ok_ticks must be >= 1");
  if (cfg.lost_ticks < 2) bad("lost_ticks must be >= 2 (the sensors of one tick arrive one after the other)");
  if (!(cfg.confirm_periods >= 0.0)) bad("confirm_periods must be >= 0");
  if (!(cfg.bias_floor_rad_s > 0.0) || !(cfg.noise_floor_rad_s > 0.0) || !(cfg.bias_sigmas > 0.0) ||
      !(cfg.noise_factor > 0.0)) {
    bad("thresholds must be > 0");
  }
  if (!(cfg.gyro_noise_rad_s >= 0.0)) bad("gyro_noise_rad_s must be >= 0");
}

void SensorMonitor::emit(int64_t t_ns, uint64_t tick, const char* target, const char* kind, bool recovery,
                         const char* fmt, ...) noexcept {
  ++(recovery ? recoveries_ : detections_);
  if (q_size_ == kQueue) {  // nobody popped: keep the oldest, count the loss
    ++dropped_;
    return;
  }
  SensorDetection& d = queue_[(q_head_ + q_size_) % kQueue];
  ++q_size_;
  d.t_ns = t_ns;
  d.tick = tick;
  d.target = target;
  d.kind = kind;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(d.message.data(), d.message.size(), fmt, ap);
  va_end(ap);
}

bool SensorMonitor::pop(SensorDetection& out) noexcept {
  if (q_size_ == 0) return false;
  out = queue_[q_head_];
  q_head_ = (q_head_ + 1) % kQueue;
  --q_size_;
  return true;
}

void SensorMonitor::validity(Health& h, bool valid, uint64_t tick, int64_t t_ns, const char* target,
                             const char* bad_kind, const char* ok_kind) noexcept {
  h.seen = true;
  h.last_tick = tick;
  h.suspect_since_ns = -1;
  if (!valid) {
    ++h.bad_run;
    h.good_run = 0;
    if (!h.episode && h.bad_run >= cfg_.invalid_ticks) {
      h.episode = true;
      emit(t_ns, tick, target, bad_kind, false, "%s: %u samples in a row flagged invalid (since tick %llu)", target,
           h.bad_run, static_cast<unsigned long long>(tick + 1 - h.bad_run));
    }
  } else {
    h.bad_run = 0;
    ++h.good_run;
    if (h.episode && h.good_run >= cfg_.ok_ticks) {
      h.episode = false;
      emit(t_ns, tick, target, ok_kind, true, "%s: valid again for %u samples", target, h.good_run);
    }
  }
}

void SensorMonitor::lost(Health& h, uint64_t tick, int64_t t_ns, int64_t now_ns, const char* target,
                         const char* kind) noexcept {
  if (!h.seen || h.episode) return;
  if (tick < h.last_tick + cfg_.lost_ticks) {
    h.suspect_since_ns = -1;
    return;
  }
  if (h.suspect_since_ns < 0) {
    h.suspect_since_ns = now_ns;
    return;
  }
  if (static_cast<double>(now_ns - h.suspect_since_ns) < cfg_.confirm_periods * cfg_.period_s * 1e9) return;
  h.episode = true;
  h.good_run = 0;
  emit(t_ns, tick, target, kind, false, "%s: no sample since tick %llu (%llu ticks)", target,
       static_cast<unsigned long long>(h.last_tick), static_cast<unsigned long long>(tick - h.last_tick));
}

void SensorMonitor::on_gyro(const msg::GyroSample& g, int64_t now_ns) noexcept {
  auto& s = g_[g.tick % kSlots];
  s.tick = static_cast<int64_t>(g.tick);
  s.valid = g.valid;
  s.omega = Eigen::Vector3d(g.omega_BN_B[0], g.omega_BN_B[1], g.omega_BN_B[2]);
  if (!std::isfinite(s.omega.squaredNorm())) s.valid = false;
  validity(gyro_, s.valid, g.tick, g.t_ns, "gyro", "gyro_invalid", "gyro_ok");
  lost(att_, g.tick, g.t_ns, now_ns, "star_tracker", "attitude_lost");
  if (a_[g.tick % kSlots].tick == s.tick) residual(g.tick, g.t_ns);
}

void SensorMonitor::on_attitude(const msg::AttitudeSample& a, int64_t now_ns) noexcept {
  auto& s = a_[a.tick % kSlots];
  s.tick = static_cast<int64_t>(a.tick);
  s.t_ns = a.t_ns;
  s.valid = a.valid;
  s.q = Eigen::Quaterniond(a.q_BN[0], a.q_BN[1], a.q_BN[2], a.q_BN[3]);
  const double n = s.q.norm();
  if (!std::isfinite(n) || std::abs(n - 1.0) > 1e-3) s.valid = false;  // not an attitude
  validity(att_, s.valid, a.tick, a.t_ns, "star_tracker", "attitude_invalid", "attitude_ok");
  lost(gyro_, a.tick, a.t_ns, now_ns, "gyro", "gyro_lost");
  if (g_[a.tick % kSlots].tick == s.tick) residual(a.tick, a.t_ns);
}

void SensorMonitor::restart_window() noexcept {
  fill_ = d_fill_ = head_ = 0;
  have_prev_ = false;
  mean_norm_ = sigma_ = 0.0;
}

void SensorMonitor::residual(uint64_t k, int64_t t_ns) noexcept {
  if (static_cast<int64_t>(k) <= last_residual_tick_) return;  // done (or older than the last)
  last_residual_tick_ = static_cast<int64_t>(k);
  const auto& g1 = g_[k % kSlots];
  const auto& a1 = a_[k % kSlots];
  if (k == 0) return restart_window();
  const auto& g0 = g_[(k - 1) % kSlots];
  const auto& a0 = a_[(k - 1) % kSlots];
  const auto prev = static_cast<int64_t>(k) - 1;
  const double dt = static_cast<double>(a1.t_ns - a0.t_ns) * 1e-9;
  if (!(g1.valid && a1.valid && g0.tick == prev && g0.valid && a0.tick == prev && a0.valid && dt > 0.0)) {
    return restart_window();
  }
  const Eigen::Vector3d r = 0.5 * (g0.omega + g1.omega) - mean_rate(a0.q, a1.q, dt);
  ++residuals_;
  const std::size_t w = cfg_.window;
  if (have_prev_) {
    d_[head_] = (r - r_prev_).norm();
    d_fill_ = std::min(d_fill_ + 1, w);
  }
  r_[head_] = r;
  fill_ = std::min(fill_ + 1, w);
  head_ = (head_ + 1) % w;
  r_prev_ = r;
  have_prev_ = true;
  if (fill_ < w || d_fill_ < w) return;

  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double d2 = 0.0;
  for (std::size_t i = 0; i < w; ++i) {
    mean += r_[i];
    d2 += d_[i] * d_[i];
  }
  mean /= static_cast<double>(w);
  // d = r(k) - r(k-1) = (n(k) - n(k-2)) / 2 for white gyro noise n: sigma / sqrt(2) per axis,
  // so |d|^2 averages 3 sigma^2 / 2 and |d| has the median kChi3Median sigma / sqrt(2).
  const double sigma_rms = std::sqrt(2.0 * d2 / (3.0 * static_cast<double>(w)));
  std::copy_n(d_.begin(), w, scratch_.begin());
  const auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(w / 2);
  std::nth_element(scratch_.begin(), mid, scratch_.begin() + static_cast<std::ptrdiff_t>(w));
  sigma_ = *mid / kChi3Median * std::sqrt(2.0);
  mean_norm_ = mean.norm();
  residual_max_ = std::max(residual_max_, mean_norm_);
  noise_max_ = std::max(noise_max_, sigma_);

  const double window_s = static_cast<double>(w) * cfg_.period_s;
  const double bias_thr = cfg_.bias_threshold(sigma_rms);
  if (!bias_episode_ && mean_norm_ > bias_thr) {
    bias_episode_ = true;
    emit(t_ns, k, "gyro", "gyro_residual", false,
         "gyro - star tracker rate (%+.4f, %+.4f, %+.4f) deg/s over %.1f s > %.4f", mean.x() * kRadToDeg,
         mean.y() * kRadToDeg, mean.z() * kRadToDeg, window_s, bias_thr * kRadToDeg);
  } else if (bias_episode_ && mean_norm_ < 0.5 * bias_thr) {
    bias_episode_ = false;
    emit(t_ns, k, "gyro", "gyro_residual_ok", true, "gyro agrees with the star tracker again: %.4f deg/s over %.1f s",
         mean_norm_ * kRadToDeg, window_s);
  }
  const double noise_thr = cfg_.noise_threshold();
  if (!noise_episode_ && sigma_ > noise_thr) {
    noise_episode_ = true;
    emit(t_ns, k, "gyro", "gyro_noise", false, "gyro noise %.4f deg/s (1 sigma, over %.1f s) > %.4f deg/s",
         sigma_ * kRadToDeg, window_s, noise_thr * kRadToDeg);
  } else if (noise_episode_ && sigma_ < 0.5 * noise_thr) {
    noise_episode_ = false;
    emit(t_ns, k, "gyro", "gyro_noise_ok", true, "gyro noise back to %.4f deg/s (1 sigma)", sigma_ * kRadToDeg);
  }
}

std::array<std::pair<const char*, double>, 6> SensorMonitor::counters() const noexcept {
  return {{{"sensor_detections", static_cast<double>(detections_)},
           {"sensor_recoveries", static_cast<double>(recoveries_)},
           {"sensor_detections_dropped", static_cast<double>(dropped_)},
           {"gyro_residuals", static_cast<double>(residuals_)},
           {"gyro_residual_max_rad_s", residual_max_},
           {"gyro_noise_max_rad_s", noise_max_}}};
}

}  // namespace hil::adcs
