#pragma once
/// @file timing_report.hpp
/// A node's timing, live and at the end: every measured path (a periodic loop's wake-up latency
/// and execution time, the DDS hops it receives, its CAN hops, the end-to-end command path) is
/// registered once at set-up; poll() in the loop publishes them all on the TimingStats topic
/// about once a second (fixed-size samples, no heap in this layer), and write() puts them in
/// the node's metrics file ("timing": {path: {kind, p50_us, p99_us, p999_us, max_us, count}})
/// with their histograms, from where `hil run` gathers them into summary.json.

#include <string>
#include <vector>

#include "nodes/common/loop_timing.hpp"

namespace hil::node {

class TimingReport {
 public:
  /// Publishes as node `node` every `period_ns` of wall time (monotonic).
  TimingReport(dds::Participant& participant, std::string node, int64_t period_ns = 1'000'000'000);

  /// Registers a path (set-up only: it allocates). `h` must outlive the report.
  void add(const std::string& path, msg::TimingKind kind, const LatencyHistogram& h);
  /// Registers a loop as <name>_wake and <name>_exec, with its misses and overruns.
  void add_loop(const std::string& name, const LoopTimer& loop);

  /// Publishes every path if the period has passed since the last time. Loop-safe.
  void poll(int64_t sim_t_ns) noexcept;
  /// Publishes every path now. Loop-safe.
  void publish(int64_t sim_t_ns) noexcept;
  /// Samples published so far.
  [[nodiscard]] uint64_t published() const noexcept { return published_; }
  /// Every path into the metrics file: the "timing" section and the histograms.
  void write(MetricsFile& m) const;

 private:
  struct Path {
    std::string name;
    msg::TimingKind kind;
    const LatencyHistogram* h;
    const LoopTimer* loop;  ///< for misses and overruns; may be null
  };
  void fill(const Path& p, int64_t sim_t_ns, msg::TimingStats& s) const noexcept;

  dds::Writer<msg::TimingStats> writer_;
  std::string node_;
  int64_t period_ns_;
  int64_t next_ns_ = 0;
  uint64_t published_ = 0;
  std::vector<Path> paths_;
};

}  // namespace hil::node
