#include "nodes/sensors/sensor_faults.hpp"

#include <cmath>
#include <numbers>

namespace hil::sensors {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::size_t kLiveFaults = 64;  // live fault commands a run takes without the heap
}  // namespace

SensorFaults::SensorFaults(std::vector<config::FaultSpec> faults, uint64_t seed)
    : faults_(std::move(faults)), state_(faults_.size(), State::pending),
      rng_(seed ^ 0x5e5f'a017'0000'0000ull) {
  faults_.reserve(faults_.size() + kLiveFaults);
  state_.reserve(faults_.capacity());
}

void SensorFaults::add(config::FaultSpec spec) {
  faults_.push_back(std::move(spec));
  state_.push_back(State::pending);
}

bool SensorFaults::has(const std::string& name) const noexcept {
  for (const auto& f : faults_) {
    if (f.name == name) return true;
  }
  return false;
}

void SensorFaults::recompute() noexcept {
  bias_rad_s_ = {};
  double var = 0.0;
  gyro_invalid_ = blind_ = false;
  auto num = [](const config::FaultSpec& f, const char* key) {
    const auto it = f.num.find(key);
    return it == f.num.end() ? 0.0 : it->second;
  };
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (state_[i] != State::active) continue;
    const auto& f = faults_[i];
    if (f.kind == "gyro_bias_step") {
      const auto axis = static_cast<std::size_t>(num(f, "axis"));
      if (axis < 3) bias_rad_s_[axis] += num(f, "bias_deg_s") * kDeg;
    } else if (f.kind == "gyro_noise_rise") {
      const double s = num(f, "sigma_deg_s") * kDeg;
      var += s * s;
    } else if (f.kind == "gyro_dropout") {
      gyro_invalid_ = true;
    } else if (f.kind == "star_tracker_blinding") {
      blind_ = true;
    }
  }
  sigma_rad_s_ = std::sqrt(var);
}

void SensorFaults::apply(msg::GyroSample& g, msg::AttitudeSample& a) noexcept {
  if (gyro_invalid_) {
    // A gyro whose electronics flag their output bad: the sample still comes every tick (the
    // flight software's tick is clocked by it), its rate means nothing.
    g.omega_BN_B = {};
    g.valid = false;
  } else {
    for (std::size_t i = 0; i < 3; ++i) {
      g.omega_BN_B[i] += bias_rad_s_[i];
      if (sigma_rad_s_ > 0.0) g.omega_BN_B[i] += sigma_rad_s_ * noise_(rng_);
    }
  }
  if (blind_) {
    // A blinded tracker finds no stars: it flags the solution invalid and repeats the last one.
    a.q_BN = last_q_;
    a.valid = false;
  } else {
    last_q_ = a.q_BN;
  }
}

}  // namespace hil::sensors
