#pragma once
/// @file jet_fdir.hpp
/// Fault detection and isolation of the thrusters, in the flight software: the on-time
/// residual of each jet.
///
/// The valve electronics report, per SYNC, the on-time a jet really delivered over the period
/// (ThrusterTelemetry::on_time_s, impulse-equivalent, config/devices/thruster_valve.eds 0x2100).
/// Report k answers the command of tick k. Over the last N reports (N = persistence):
///     r = sum(delivered) - sum(commanded)                                        [s]
/// The window absorbs what a healthy valve moves between periods (its opening and closing
/// delays and the chamber's lag carry part of a pulse into the next period) and a blow-down
/// tank's falling feed pressure stays inside the relative allowance. A symptom is
///     |r| > max(min_residual_s, fraction x sum(commanded)),
/// and N consecutive symptoms are a verdict, once per episode, with the residual's sign:
/// - more: the jet delivers impulse it was not commanded (a valve stuck open, a leak); the
///   flight software then shuts the latch valve in front of the jet's valve bank, which stops
///   the flow, and every jet of that bank is lost with it;
/// - less: the jet does not deliver what it is commanded (stuck closed, degraded); no flow to
///   stop, the jet alone is isolated.
/// Only an `isolable` jet is isolated (latched) by its verdict: one whose torque another valve
/// bank can give. The last jet of its kind is reported and kept (a transient stick clears; a
/// spacecraft without its only jet could no longer remove momentum at all); its next verdict
/// needs the residual to have gone back below the threshold first.
/// A jet that is neither commanded nor flowing shows nothing; a stuck-open valve that is
/// commanded fully open shows nothing either until the command drops (nothing to tell apart).
///
/// Real-time note: fixed-size state; no allocation, no exceptions after construction.

#include <array>
#include <cstddef>
#include <cstdint>

#include "bus/dds/messages.hpp"

namespace hil::adcs {

struct JetFdirParams {
  std::size_t jets = 0;
  /// [s] the smallest |residual| over the window that is a symptom: ten times what one healthy
  /// pulse carries past its period (the standard valve's 5 ms closing delay and its chamber
  /// tail), so spill between periods never counts.
  double min_residual_s = 0.05;
  /// The share of the window's commanded on-time above which a residual is a symptom (the
  /// blow-down feed pressure falls by less than 10 % over a tank).
  double fraction = 0.3;
  /// The window N and the consecutive symptoms before a verdict, 1..kMaxWindow.
  int persistence = 3;
  /// Jets a verdict isolates (see above); the others are only reported.
  std::array<bool, msg::kMaxThrusters> isolable = [] {
    std::array<bool, msg::kMaxThrusters> a{};
    a.fill(true);
    return a;
  }();
};

enum class JetVerdict : uint8_t { none, more, less };

class JetFdir {
 public:
  static constexpr int kMaxWindow = 16;
  /// @throws std::invalid_argument on jets > kMaxThrusters or persistence outside 1..kMaxWindow.
  explicit JetFdir(const JetFdirParams& p);

  /// One report of jet `j` for tick `tick`: what it delivered and what it was commanded over
  /// that period. Reports must come in tick order per jet; a gap restarts the window. Returns
  /// the verdict at the start of an episode (and isolates an isolable jet), none otherwise.
  JetVerdict report(std::size_t j, int64_t tick, double delivered_s, double commanded_s) noexcept;
  /// Isolates `j` from outside (its bank's latch shut for another jet). No verdict.
  void isolate(std::size_t j) noexcept;
  [[nodiscard]] bool available(std::size_t j) const noexcept { return j < p_.jets && !isolated_[j]; }
  [[nodiscard]] double last_residual_s(std::size_t j) const noexcept { return j < p_.jets ? last_r_[j] : 0.0; }
  [[nodiscard]] uint64_t symptoms() const noexcept { return symptoms_; }
  [[nodiscard]] const JetFdirParams& params() const noexcept { return p_; }

 private:
  JetFdirParams p_;
  std::array<std::array<double, kMaxWindow>, msg::kMaxThrusters> delivered_{}, commanded_{};
  std::array<int, msg::kMaxThrusters> filled_{};   // reports in the window
  std::array<int, msg::kMaxThrusters> run_{};      // consecutive symptoms
  std::array<int64_t, msg::kMaxThrusters> last_tick_{};
  std::array<bool, msg::kMaxThrusters> isolated_{};
  std::array<bool, msg::kMaxThrusters> in_episode_{};
  std::array<double, msg::kMaxThrusters> last_r_{};
  uint64_t symptoms_ = 0;
};

}  // namespace hil::adcs
