#pragma once
/// @file loop_timing.hpp
/// Timing instruments for periodic loops, without allocation on the loop's path.
///
/// LatencyHistogram: durations [ns] in log-linear buckets (16 per power of two, so any value is
/// known to 1/16 = 6.25 % relative, HdrHistogram-style), plus the exact count, min, max and sum.
/// percentile(q) returns the upper edge of the bucket holding the q-quantile: never below the
/// true value, at most 6.25 % above it.
///
/// LoopTimer: per iteration of a loop on absolute deadlines, the wake-up latency (when the loop
/// woke minus the deadline it slept to), the execution time (from waking to the end of its
/// work), deadline misses (the work ended after the next deadline) and overruns (the loop was
/// already past its deadline before it went to sleep). write() puts p50 / p99 / p99.9 / max /
/// count of both into a node's metrics as <name>_wake_*_us and <name>_exec_*_us.

#include <array>
#include <bit>
#include <cstdint>
#include <limits>

#include "nodes/common/node_runtime.hpp"

namespace hil::node {

class LatencyHistogram {
 public:
  static constexpr int kSubBits = 4;                      // 16 sub-buckets per power of two
  static constexpr int kMaxExponent = 44;                 // up to ~4.9 h in ns
  static constexpr std::size_t kBuckets = (kMaxExponent - kSubBits + 2) << kSubBits;

  void add(int64_t value_ns) noexcept {
    const uint64_t v = value_ns < 0 ? 0 : static_cast<uint64_t>(value_ns);
    ++buckets_[index(v)];
    ++count_;
    sum_ += static_cast<double>(v);
    if (v > max_) max_ = v;
    if (v < min_) min_ = v;
    if (value_ns < 0) ++negative_;
  }
  [[nodiscard]] uint64_t count() const noexcept { return count_; }
  [[nodiscard]] uint64_t max() const noexcept { return count_ ? max_ : 0; }
  [[nodiscard]] uint64_t min() const noexcept { return count_ ? min_ : 0; }
  [[nodiscard]] double mean() const noexcept { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  /// Values below 0 (recorded as 0): a clock stepping backwards, or a wake before the deadline.
  [[nodiscard]] uint64_t negative() const noexcept { return negative_; }
  /// Upper bucket edge of the q-quantile (0 < q <= 1), capped at max(); 0 when empty.
  [[nodiscard]] uint64_t percentile(double q) const noexcept {
    if (count_ == 0) return 0;
    const auto rank = static_cast<uint64_t>(q * static_cast<double>(count_) + 0.999999);
    uint64_t seen = 0;
    for (std::size_t i = 0; i < kBuckets; ++i) {
      seen += buckets_[i];
      if (seen >= rank && buckets_[i] != 0) {
        const uint64_t edge = upper_edge(i);
        return edge < max_ ? edge : max_;
      }
    }
    return max_;
  }
  /// [[upper_edge_ns, count], ...] of the non-empty buckets, in order (for plots).
  [[nodiscard]] nlohmann::json buckets_json() const {
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t i = 0; i < kBuckets; ++i) {
      if (buckets_[i] != 0) out.push_back({upper_edge(i), buckets_[i]});
    }
    return out;
  }
  /// Bucket of `v` (exposed for tests).
  [[nodiscard]] static constexpr std::size_t index(uint64_t v) noexcept {
    if (v < (1u << kSubBits)) return static_cast<std::size_t>(v);
    const int msb = 63 - std::countl_zero(v);
    const int e = msb > kMaxExponent ? kMaxExponent : msb;
    if (msb > kMaxExponent) return kBuckets - 1;
    const uint64_t sub = (v >> (e - kSubBits)) & ((1u << kSubBits) - 1);
    return static_cast<std::size_t>((static_cast<uint64_t>(e - kSubBits + 1) << kSubBits) + sub);
  }
  /// Largest value in bucket i.
  [[nodiscard]] static constexpr uint64_t upper_edge(std::size_t i) noexcept {
    if (i < (1u << kSubBits)) return i;
    const int e = static_cast<int>(i >> kSubBits) + kSubBits - 1;
    const uint64_t sub = i & ((1u << kSubBits) - 1);
    const uint64_t base = (uint64_t{1} << e) | (sub << (e - kSubBits));
    return base + (uint64_t{1} << (e - kSubBits)) - 1;
  }

 private:
  std::array<uint64_t, kBuckets> buckets_{};
  uint64_t count_ = 0, max_ = 0, min_ = std::numeric_limits<uint64_t>::max(), negative_ = 0;
  double sum_ = 0.0;
};

/// <name>_{p50,p99,p999,max}_us and <name>_count as metrics, and the histogram for plots.
inline void write_latency(MetricsFile& m, const std::string& name, const LatencyHistogram& h) {
  m.metric(name + "_p50_us", static_cast<double>(h.percentile(0.50)) * 1e-3);
  m.metric(name + "_p99_us", static_cast<double>(h.percentile(0.99)) * 1e-3);
  m.metric(name + "_p999_us", static_cast<double>(h.percentile(0.999)) * 1e-3);
  m.metric(name + "_max_us", static_cast<double>(h.max()) * 1e-3);
  m.metric(name + "_count", static_cast<double>(h.count()));
  m.histogram(name, h.buckets_json(), h.count());
}

class LoopTimer {
 public:
  /// The loop woke at `woke_ns` from a sleep until `deadline_ns`; `late` = it was already past
  /// the deadline before sleeping (an overrun of the previous iteration).
  void woke(int64_t deadline_ns, int64_t woke_ns, bool late) noexcept {
    wake_.add(woke_ns - deadline_ns);
    woke_ns_ = woke_ns;
    if (late) ++overruns_;
  }
  /// The iteration's work ended at `now_ns`; `next_deadline_ns` is when the next one is due.
  void done(int64_t now_ns, int64_t next_deadline_ns) noexcept {
    exec_.add(now_ns - woke_ns_);
    if (now_ns > next_deadline_ns) ++misses_;
  }
  [[nodiscard]] const LatencyHistogram& wake() const noexcept { return wake_; }
  [[nodiscard]] const LatencyHistogram& exec() const noexcept { return exec_; }
  [[nodiscard]] uint64_t deadline_misses() const noexcept { return misses_; }
  [[nodiscard]] uint64_t overruns() const noexcept { return overruns_; }

  /// <name>_wake_{p50,p99,p999,max}_us, <name>_wake_count, the same for exec,
  /// <name>_deadline_misses, <name>_overruns, and both histograms.
  void write(MetricsFile& m, const std::string& name) const {
    write_latency(m, name + "_wake", wake_);
    write_latency(m, name + "_exec", exec_);
    m.metric(name + "_deadline_misses", static_cast<double>(misses_));
    m.metric(name + "_overruns", static_cast<double>(overruns_));
  }

 private:
  LatencyHistogram wake_, exec_;
  int64_t woke_ns_ = 0;
  uint64_t misses_ = 0, overruns_ = 0;
};

}  // namespace hil::node
