#pragma once
/// @file sensor_faults.hpp
/// The sensor faults of a run (faults_sensor.cpp lists the kinds), as the sensors node applies
/// them to the samples it makes from truth: each starts at the first truth sample whose tick is
/// at or after its at_tick and stops at its until_tick. Faults on the same sensor add up (two
/// bias steps sum, noise sigmas add in quadrature).
///
/// Real-time: update() and apply() neither allocate nor block; add() (a live fault command)
/// may allocate beyond the capacity reserved at construction.

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "bus/dds/messages.hpp"
#include "nodes/common/faults.hpp"

namespace hil::sensors {

class SensorFaults {
 public:
  /// `faults`: the scenario's faults whose owner is the sensors node. `seed` seeds the noise of
  /// gyro_noise_rise, apart from the nominal gyro noise so that its sequence is the same with
  /// or without a fault.
  SensorFaults(std::vector<config::FaultSpec> faults, uint64_t seed);

  /// A live fault (already checked by config::parse_fault_command).
  void add(config::FaultSpec spec);
  /// A fault of that name is already known (pending, active or done).
  [[nodiscard]] bool has(const std::string& name) const noexcept;

  /// What happened to one fault at a tick.
  enum class Change : uint8_t { injected, cleared };

  /// Starts and stops faults for truth sample `tick`; calls on_change(spec, change) for each
  /// fault that starts or stops (in list order; a fault with until_tick <= tick at its start is
  /// injected and cleared on the same tick). Returns the number of changes.
  template <class F>
  int update(uint64_t tick, F&& on_change) {
    int changes = 0;
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      const auto& f = faults_[i];
      if (state_[i] == State::pending && tick >= f.at_tick) {
        state_[i] = State::active;
        ++changes;
        on_change(f, Change::injected);
      }
      if (state_[i] == State::active && f.until_tick && tick >= *f.until_tick) {
        state_[i] = State::done;
        ++changes;
        on_change(f, Change::cleared);
      }
    }
    if (changes > 0) recompute();
    return changes;
  }

  /// Applies the active faults to one tick's samples (made from truth, valid).
  void apply(msg::GyroSample& g, msg::AttitudeSample& a) noexcept;

  [[nodiscard]] bool gyro_invalid() const noexcept { return gyro_invalid_; }
  [[nodiscard]] bool star_tracker_blind() const noexcept { return blind_; }
  [[nodiscard]] std::size_t size() const noexcept { return faults_.size(); }

 private:
  enum class State : uint8_t { pending, active, done };
  void recompute() noexcept;

  std::vector<config::FaultSpec> faults_;
  std::vector<State> state_;
  // The sum of the active faults.
  std::array<double, 3> bias_rad_s_{};
  double sigma_rad_s_ = 0.0;
  bool gyro_invalid_ = false;
  bool blind_ = false;
  std::array<double, 4> last_q_{1.0, 0.0, 0.0, 0.0};  ///< last attitude sent valid
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

}  // namespace hil::sensors
