#pragma once
/// @file node_runtime.hpp
/// What every node process shares: its command line, logging, stop signals, the health topic,
/// the life cycle (unconfigured -> inactive -> active -> finalized, or error) and the metrics
/// file it leaves in the run's out dir for the launcher.
///
/// Every node executable is started by `hil run` as
///   hil-<type> --scenario FILE --name NAME [--domain N] [--out DIR] [--can SPEC] [--log-level L]
/// and can be started by hand the same way.

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bus/dds/dds.hpp"
#include "bus/dds/messages.hpp"
#include "bus/dds/topics.hpp"
#include "nodes/common/scenario.hpp"

namespace hil::node {

struct NodeOptions {
  std::filesystem::path scenario;  ///< scenario file
  std::string name;                ///< node instance name (an entry of the scenario's nodes)
  uint32_t domain = 0;             ///< DDS domain id
  std::filesystem::path out;       ///< run directory; metrics go to OUT/nodes/NAME.json
  std::string can = "auto";        ///< CAN channel spec (nodes on the CAN bus): the nominal bus
  std::string can_redundant;       ///< the redundant bus (scenario can.redundant), empty = none
  std::string log_level;           ///< spdlog level; empty = SPDLOG_LEVEL or info
  /// Participants besides the scenario's nodes the clock master's start barrier waits for
  /// (NodeHealth active): the launcher's recorder, so that tick 0 is recorded too.
  std::vector<std::string> wait_for;
};

/// Publishes this node's NodeHealth and counts its errors and warnings.
class HealthReporter {
 public:
  HealthReporter(dds::Participant& participant, std::string name);
  /// Publishes the state with a short message. No allocation; safe in loops.
  void publish(msg::NodeState state, int64_t t_ns, std::string_view message) noexcept;
  void count_error() noexcept { ++errors_; }
  void count_warning() noexcept { ++warnings_; }
  [[nodiscard]] uint32_t errors() const noexcept { return errors_; }
  [[nodiscard]] msg::NodeState state() const noexcept { return state_; }

 private:
  std::string name_;
  dds::Writer<msg::NodeHealth> writer_;
  msg::NodeState state_ = msg::NodeState::unconfigured;
  uint32_t errors_ = 0;
  uint32_t warnings_ = 0;
};

/// Metrics (scenario-wide names, evaluated by the launcher's criteria) and counters (this
/// node's own bookkeeping), written as JSON when the node finishes.
class MetricsFile {
 public:
  void metric(const std::string& key, double value) { metrics_[key] = value; }
  void counter(const std::string& key, double value) { counters_[key] = value; }
  /// A latency histogram, for plots: "histograms": {key: {"unit": "ns", "count": N,
  /// "buckets": [[upper_edge_ns, count], ...]}}, non-empty buckets only.
  /// One timed path's summary: "timing": {key: {...}} (see timing_report.hpp).
  void timing(const std::string& key, nlohmann::json stats) { timing_[key] = std::move(stats); }
  void histogram(const std::string& key, nlohmann::json buckets, uint64_t count) {
    histograms_[key] = {{"unit", "ns"}, {"count", count}, {"buckets", std::move(buckets)}};
  }
  /// Writes {"node":..., "type":..., "metrics":{...}, "counters":{...}} to OUT/nodes/NAME.json.
  /// Logs (does not throw) when the file cannot be written.
  void write(const NodeOptions& opts, const char* type) const;

 private:
  nlohmann::json metrics_ = nlohmann::json::object();
  nlohmann::json counters_ = nlohmann::json::object();
  nlohmann::json histograms_ = nlohmann::json::object();
  nlohmann::json timing_ = nlohmann::json::object();
};

/// Everything a node body needs, built by run_node before it calls the body.
struct NodeContext {
  NodeOptions opts;
  config::Scenario scenario;
  const config::NodeEntry* entry = nullptr;
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<HealthReporter> health;
  MetricsFile metrics;
};

/// True once SIGTERM or SIGINT arrived. Async-signal-safe flag.
[[nodiscard]] bool stop_requested() noexcept;
/// The flag itself, for code that takes a `const std::atomic<bool>&`.
[[nodiscard]] const std::atomic<bool>& stop_flag() noexcept;

/// Parses the common options, sets up logging and signal handling, loads the scenario, checks
/// that NAME is a node of the expected type, creates the DDS participant and health reporter,
/// then runs `body`. Writes the metrics file after body returns. Exit codes: body's result,
/// 2 for bad configuration or command line, 1 for a set-up failure (DDS, CAN, I/O).
int run_node(int argc, char** argv, config::NodeType type,
             const std::function<int(NodeContext&)>& body);

/// Waits until every named node has published NodeHealth state 'active' (or a later state).
/// Returns the names still missing when the timeout expires (empty on success), or when a stop
/// is requested.
std::vector<std::string> wait_for_active(dds::Participant& participant,
                                         const std::vector<std::string>& names,
                                         std::chrono::milliseconds timeout);

/// Monotonic wall clock in nanoseconds.
[[nodiscard]] int64_t monotonic_ns() noexcept;

}  // namespace hil::node
