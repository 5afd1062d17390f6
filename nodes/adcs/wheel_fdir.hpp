#pragma once
/// @file wheel_fdir.hpp
/// Fault detection and isolation of the reaction wheels, in the flight software.
///
/// Detection, per wheel, from what the flight software itself sees:
/// - silence: the gateway reports the wheel's device not heartbeating or not operational
///   (DeviceHealth) — the wheel is unavailable while that lasts;
/// - an EMCY of the device's hardware or drive classes (CiA 301 error codes 0x2000-0x5FFF and
///   0x7000-0x7FFF: current, voltage, temperature, device hardware, additional modules such as
///   0x7121 "motor blocked") — the wheel is isolated;
/// - the bearing residual: the rotor's absolute momentum must change by the motor torque the
///   wheel reported applying, up to the bearing friction. Over the last N consecutive reports
///   (N = `residual_persistence`; report j gives h(j) and the torque over [j, j+1)):
///       r = (h(j) - h(j-N)) / (N T) - mean(tau_applied(j-N .. j-1)),   h = I (Omega + a . omega)
///   |r| is the bearing's mean torque. A seizing bearing (it takes the rotor's momentum within
///   a tick), a stuck tachometer or a rotor that does not answer its motor shows |r| far above
///   the wheel's friction; the window averages the tachometer's quantisation (one step of
///   0.01 rad/s in 0.01 kg m^2 over 20 ms is already 0.005 N m) and cancels a one-report glitch.
/// - the drive residual: the mean over the same window of |tau_cmd - tau_applied|, against
///   the threshold plus what the drive's lag explains: a drive follows a command step with its
///   time constant tau_m, so over one period T its mean torque misses the fraction
///   (tau_m / T)(1 - exp(-T / tau_m)) of the step (0.15 at 10 Hz, 0.55 at 50 Hz for 15 ms);
///   twice that fraction of the mean step is allowed. A wheel that loses its torque exceeds it.
/// A residual above the threshold for N consecutive reports isolates the wheel.
///
/// Isolation is latched: an isolated wheel is never used again in the run (a wheel that was
/// only silent is available again when its device is back). The law is told which wheels it
/// may use (available()), and reconfigures on that.
///
/// Real-time note: fixed-size state; no allocation, no exceptions after construction.

#include <array>
#include <cstddef>
#include <cstdint>

#include "bus/dds/messages.hpp"

namespace hil::adcs {

struct WheelFdirParams {
  std::size_t wheels = 0;
  std::array<double, msg::kMaxWheels> rotor_inertia_kg_m2{};
  double period_s = 0.1;
  /// [N m] |bearing residual| or |drive residual| above this is a symptom. Default: ten times
  /// the largest friction torque the standard wheel profile has at any speed it reaches
  /// (Coulomb 3e-4 + viscous 1e-6 x 628 = 9e-4 N m), and ten times the torque resolution
  /// of the speed telemetry over one period (1e-3 rad/s x 0.01 kg m^2 / 0.1 s = 1e-4 N m).
  double residual_threshold_Nm = 0.01;
  /// The window N and the consecutive symptoms before isolating, 1..kMaxWindow.
  int residual_persistence = 3;
  /// [s] the drives' torque time constant (the standard wheel profile's motor_time_constant_s).
  double drive_time_constant_s = 0.015;
  bool isolate_on_emcy = true;
};

enum class WheelVerdict : uint8_t { none, isolated_bearing, isolated_drive, isolated_emcy };

class WheelFdir {
 public:
  static constexpr int kMaxWindow = 16;
  explicit WheelFdir(const WheelFdirParams& p);

  /// A speed report of wheel w for tick j: absolute rotor momentum h(j) [N m s], the torque the
  /// wheel reports applying over [j, j+1), and the torque commanded for tick j. Returns
  /// a verdict the first time the wheel is isolated by a residual, none otherwise.
  WheelVerdict report(std::size_t w, int64_t tick, double h_abs_Nms, double applied_Nm, double commanded_Nm) noexcept;
  /// The device's health: up = heartbeating and operational; emcy_count grows with each EMCY,
  /// last_emcy_code is the newest one. Returns isolated_emcy the first time an EMCY of a
  /// hardware class isolates the wheel.
  WheelVerdict health(std::size_t w, bool up, uint32_t emcy_count, uint16_t last_emcy_code) noexcept;

  [[nodiscard]] bool available(std::size_t w) const noexcept { return w < p_.wheels && up_[w] && !isolated_[w]; }
  [[nodiscard]] bool isolated(std::size_t w) const noexcept { return w < p_.wheels && isolated_[w]; }
  [[nodiscard]] double last_residual_Nm(std::size_t w) const noexcept { return w < p_.wheels ? last_r_[w] : 0.0; }
  [[nodiscard]] uint64_t symptoms() const noexcept { return symptoms_; }
  /// The EMCY code classes that isolate a wheel (see the file comment).
  [[nodiscard]] static bool isolating_emcy(uint16_t code) noexcept;

 private:
  WheelFdirParams p_;
  std::array<bool, msg::kMaxWheels> up_{};
  std::array<bool, msg::kMaxWheels> isolated_{};
  std::array<int64_t, msg::kMaxWheels> last_tick_{};
  // Per wheel, the last kMaxWindow + 1 reports (ring by report count): h, applied, command.
  struct History {
    std::array<double, kMaxWindow + 1> h{}, applied{}, cmd{};
    int count = 0;  ///< consecutive reports held (a gap restarts it)
    int bearing_run = 0, drive_run = 0;
  };
  std::array<History, msg::kMaxWheels> hist_{};
  std::array<double, msg::kMaxWheels> last_r_{};
  double lag_fraction_ = 0.0;
  std::array<uint32_t, msg::kMaxWheels> emcy_seen_{};
  uint64_t symptoms_ = 0;
};

}  // namespace hil::adcs
