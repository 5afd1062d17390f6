#pragma once
/// @file sensor_monitor.hpp
/// Sensor fault detection of the flight software: a passive monitor that sees every gyro and
/// star-tracker sample the node takes and reports what it finds as detections (FaultEvents on
/// the bus, target "gyro" or "star_tracker"). It changes nothing the law gets.
///
/// | detector | target | fires when | back to normal |
/// |---|---|---|---|
/// | `gyro_invalid` | gyro | `invalid_ticks` samples in a row flagged invalid | `gyro_ok`: `ok_ticks` valid |
/// | `gyro_lost` | gyro | the star tracker `lost_ticks` ahead of the last gyro sample (*) | `gyro_ok` |
/// | `attitude_invalid` | star_tracker | `invalid_ticks` samples in a row flagged invalid | `attitude_ok` |
/// | `attitude_lost` | star_tracker | the gyro `lost_ticks` ahead of the last attitude sample (*) | `attitude_ok` |
/// | `gyro_residual` | gyro | windowed mean rate residual above the bias threshold | `gyro_residual_ok`: half |
/// | `gyro_noise` | gyro | residual noise estimate above the noise threshold | `gyro_noise_ok`: half |
///
/// (*) and still so `confirm_periods` periods of wall time later.
///
/// The rate residual of tick k compares the gyro with the star tracker: the mean of the gyro's
/// rates at k-1 and k (trapezoid) minus the mean rate that turns the measured attitude of k-1
/// into that of k (rotation vector of q(k-1)^-1 q(k) over the period). Both are the mean rate
/// over the period to second order, so without a fault the residual is the gyro noise (one
/// half of it from each sample) plus a discretisation error that is zero for a rate linear in
/// time (what a torque held over the period gives). A bias adds itself to the residual's mean;
/// more noise widens its spread. The spread is seen in the residual's tick-to-tick differences
/// over the window, two ways. The noise detector takes their median norm: a bias step makes
/// only two outlying differences, which leave the median alone, so a bias is not taken for
/// noise. The bias threshold takes their rms, which rises at once with every noisier sample
/// (before the window's mean can wander), so noise is not taken for a bias; a bias step raises
/// that rms too, by about step / sqrt(3 window), which holds the bias detection back until 4
/// to 5 samples of the step are in the window, whatever its size.
/// Residuals need a valid gyro and a valid attitude at k-1 and k; otherwise the window starts
/// again (no verdict until it is full). The star tracker counts as exact (the testbed's is); a
/// real one's noise, divided by the period, adds to the residual's, and the floors would have to
/// cover it.
///
/// "Lost" waits for wall time as well as ticks: a node that stalled takes the queued samples of
/// one sensor before those of the other, and for that moment the second looks ticks behind.
/// (In lockstep a silent gyro stops the run's clock, so only the star tracker can be lost there;
/// the gyro_dropout fault sends invalid samples instead.)
///
/// Each detection fires once per episode; its "back to normal" event ends the episode.
/// Real-time: no allocation, no blocking, after construction.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "bus/dds/messages.hpp"

namespace hil::adcs {

struct SensorMonitorConfig {
  double period_s = 0.1;         ///< [s] control period (one gyro and one attitude sample each)
  uint32_t invalid_ticks = 3;    ///< invalid samples in a row that make a detection
  uint32_t lost_ticks = 5;       ///< ticks the other sensor runs ahead before "lost"
  uint32_t ok_ticks = 10;        ///< valid samples in a row that end an invalid/lost episode
  /// "Lost" holds this many periods of wall time (and one sample more) before it counts; 0
  /// where no backlog can form (lockstep: a sensor is at most one tick behind the other).
  double confirm_periods = 2.0;
  std::size_t window = 20;       ///< residuals in the window, [kMinWindow, kMaxWindow]
  double bias_floor_rad_s = 2e-4;   ///< [rad/s] bias threshold, at least
  double bias_sigmas = 6.0;         ///< bias threshold: this many sigma of the window's mean
  double noise_floor_rad_s = 1e-4;  ///< [rad/s] noise threshold, at least
  double noise_factor = 3.0;        ///< noise threshold: this times the declared gyro noise
  double gyro_noise_rad_s = 0.0;    ///< [rad/s] the gyro's declared 1-sigma noise per axis

  /// The defaults for a gyro of declared noise `gyro_noise_rad_s` (1 sigma per axis) sampled
  /// every `period_s`: a window of 2 s (clamped to [kMinWindow, kMaxWindow] samples), detections
  /// after 3 bad samples, lost after 5 ticks, back to normal after 10 good ones.
  [[nodiscard]] static SensorMonitorConfig defaults(double gyro_noise_rad_s, double period_s) noexcept;
  /// Bias threshold [rad/s] on |windowed mean residual|, for the gyro noise (1 sigma per axis)
  /// the window's differences show (rms), `sigma_rad_s`: bias_sigmas sigma / sqrt(window),
  /// sigma at least the declared noise, the threshold at least bias_floor_rad_s.
  [[nodiscard]] double bias_threshold(double sigma_rad_s) const noexcept;
  /// Noise threshold [rad/s] on the residual noise estimate (1 sigma per axis of the gyro).
  [[nodiscard]] double noise_threshold() const noexcept;
};

/// One detection (or return to normal), for a FaultEvent (what = detected).
struct SensorDetection {
  int64_t t_ns = 0;  ///< [ns] sim time of the sample that showed it
  uint64_t tick = 0;
  const char* target = "";  ///< "gyro" | "star_tracker"
  const char* kind = "";    ///< detector name (table above)
  std::array<char, msg::kTextLen> message{};
};

class SensorMonitor {
 public:
  static constexpr std::size_t kMinWindow = 8;
  static constexpr std::size_t kMaxWindow = 128;

  /// @throws std::invalid_argument for a period, window or threshold out of range.
  explicit SensorMonitor(const SensorMonitorConfig& cfg);

  /// Every gyro sample the node takes, in the order it takes them; `now_ns` the node's
  /// monotonic clock then (for "lost" only).
  void on_gyro(const msg::GyroSample& g, int64_t now_ns) noexcept;
  /// Every attitude sample the node takes.
  void on_attitude(const msg::AttitudeSample& a, int64_t now_ns) noexcept;
  /// The oldest detection not yet popped; false when there is none.
  bool pop(SensorDetection& out) noexcept;

  // What the monitor saw, for counters and tests.
  [[nodiscard]] uint64_t detections() const noexcept { return detections_; }
  [[nodiscard]] uint64_t recoveries() const noexcept { return recoveries_; }
  [[nodiscard]] uint64_t residuals() const noexcept { return residuals_; }
  /// [rad/s] largest |windowed mean residual| seen with a full window.
  [[nodiscard]] double residual_max() const noexcept { return residual_max_; }
  /// [rad/s] largest residual noise estimate (1 sigma per axis) seen with a full window.
  [[nodiscard]] double noise_max() const noexcept { return noise_max_; }
  /// [rad/s] the last window's mean residual norm and noise estimate (0 before a full window).
  [[nodiscard]] double residual_mean() const noexcept { return mean_norm_; }
  [[nodiscard]] double noise_estimate() const noexcept { return sigma_; }
  [[nodiscard]] const SensorMonitorConfig& config() const noexcept { return cfg_; }
  /// Counter names and values, for the node's metrics file.
  [[nodiscard]] std::array<std::pair<const char*, double>, 6> counters() const noexcept;

 private:
  /// One sensor's validity episode (invalid / lost -> ok).
  struct Health {
    bool seen = false;
    uint64_t last_tick = 0;
    uint32_t bad_run = 0;
    uint32_t good_run = 0;
    bool episode = false;
    int64_t suspect_since_ns = -1;  ///< wall time "lost" was first seen, -1: not suspected
  };
  /// Samples of recent ticks, by tick modulo kSlots: as many as the stream topics queue
  /// (keep-last 32), so a node that takes a backlog of one sensor before the other still pairs
  /// them.
  static constexpr std::size_t kSlots = 32;
  struct GyroSlot {
    int64_t tick = -1;
    bool valid = false;
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  };
  struct AttSlot {
    int64_t tick = -1;
    int64_t t_ns = 0;
    bool valid = false;
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  };

  void validity(Health& h, bool valid, uint64_t tick, int64_t t_ns, const char* target, const char* bad_kind,
                const char* ok_kind) noexcept;
  /// The other sensor is at `tick`: `h` is lost when it is lost_ticks behind, and still is
  /// confirm_periods of wall time after that was first seen.
  void lost(Health& h, uint64_t tick, int64_t t_ns, int64_t now_ns, const char* target, const char* kind) noexcept;
  /// Tick k has both samples: its residual, then the window's verdicts.
  void residual(uint64_t k, int64_t t_ns) noexcept;
  void restart_window() noexcept;
  /// Queues a detection (recovery: a "back to normal" event) with a printf-formatted message.
  void emit(int64_t t_ns, uint64_t tick, const char* target, const char* kind, bool recovery, const char* fmt,
            ...) noexcept __attribute__((format(printf, 7, 8)));

  SensorMonitorConfig cfg_;
  Health gyro_, att_;
  std::array<GyroSlot, kSlots> g_{};
  std::array<AttSlot, kSlots> a_{};
  int64_t last_residual_tick_ = -1;
  // Residual window (ring): residual vectors and the norms of their tick-to-tick differences.
  std::array<Eigen::Vector3d, kMaxWindow> r_{};
  std::array<double, kMaxWindow> d_{};
  std::array<double, kMaxWindow> scratch_{};
  std::size_t fill_ = 0, d_fill_ = 0, head_ = 0;
  Eigen::Vector3d r_prev_ = Eigen::Vector3d::Zero();
  bool have_prev_ = false;
  bool bias_episode_ = false, noise_episode_ = false;
  double mean_norm_ = 0.0, sigma_ = 0.0;
  double residual_max_ = 0.0, noise_max_ = 0.0;
  uint64_t detections_ = 0, recoveries_ = 0, residuals_ = 0;
  // Detections not yet popped.
  static constexpr std::size_t kQueue = 16;
  std::array<SensorDetection, kQueue> queue_{};
  std::size_t q_head_ = 0, q_size_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace hil::adcs
