#pragma once
/// @file effect_inputs.hpp
/// The plant's inputs from the devices: one effect stream per kind (wheel torque, thruster
/// firing), keyed by actuator index. In lockstep the plant integrates tick k only with effects
/// stamped tick k from every driven actuator; in realtime it uses the latest of each.

#include <array>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

namespace hil::dynamics {

template <class Effect, std::size_t N>
class EffectInputs {
 public:
  /// driven: indices that have a device (the others stay at the default value).
  explicit EffectInputs(std::set<std::size_t> driven) : driven_(std::move(driven)) {}

  /// Offers one received sample. Returns false (and counts it) when it is for an index without
  /// a device, or, in lockstep, for another tick than `tick`.
  bool offer(std::size_t index, uint64_t effect_tick, const Effect& e, bool lockstep,
             uint64_t tick) noexcept {
    if (index >= N || !driven_.count(index)) {
      ++unknown_;
      return false;
    }
    if (lockstep && effect_tick != tick) {
      ++stale_;
      return false;
    }
    value_[index] = e;
    tick_[index] = effect_tick;
    have_[index] = true;
    return true;
  }

  [[nodiscard]] bool complete(uint64_t tick) const noexcept {
    for (std::size_t i : driven_) {
      if (!have_[i] || tick_[i] != tick) return false;
    }
    return true;
  }

  /// Comma-separated indices still missing for `tick` (for error messages).
  template <class NameOf>
  [[nodiscard]] std::string missing(uint64_t tick, NameOf name_of) const {
    std::string out;
    for (std::size_t i : driven_) {
      if (!have_[i] || tick_[i] != tick) out += (out.empty() ? "" : ", ") + name_of(i);
    }
    return out;
  }

  [[nodiscard]] const Effect& value(std::size_t i) const noexcept { return value_[i]; }
  [[nodiscard]] bool has(std::size_t i) const noexcept { return have_[i]; }
  [[nodiscard]] bool empty() const noexcept { return driven_.empty(); }
  [[nodiscard]] uint64_t stale() const noexcept { return stale_; }
  [[nodiscard]] uint64_t unknown() const noexcept { return unknown_; }

 private:
  std::set<std::size_t> driven_;
  std::array<Effect, N> value_{};
  std::array<uint64_t, N> tick_{};
  std::array<bool, N> have_{};
  uint64_t stale_ = 0;
  uint64_t unknown_ = 0;
};

}  // namespace hil::dynamics
