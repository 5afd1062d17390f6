#pragma once
/// @file run_scenario.hpp
/// `hil run`: validates a scenario, starts every node as a child process on one DDS domain (and
/// the userspace CAN bus when the kernel has no SocketCAN), supervises them, shows progress,
/// stops them all on completion, failure or Ctrl-C, evaluates the pass criteria and writes
/// OUT/summary.json.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "nodes/common/scenario.hpp"

namespace hil::launcher {

struct RunOptions {
  std::filesystem::path scenario;
  std::filesystem::path out;          ///< empty: out/<scenario>-<UTC timestamp>
  std::string can = "auto";           ///< bus A: auto | socketcan:IFACE | sim:NAME
  std::string can_b = "auto";         ///< bus B (scenario can.redundant): auto = vcan1 / NAME-b
  uint32_t domain = 0;                ///< DDS domain id
  std::string log_level;              ///< passed to every node
  double timeout_s = 0.0;             ///< wall-clock limit; 0 = derived from the scenario
  bool progress = true;               ///< progress lines on stderr
  bool plots = true;                  ///< PNG plots into OUT/plots after the run
  /// Record every DDS topic and CAN frame into OUT/recording.mcap (CSV export in OUT/csv), with
  /// the criterion no_lost_samples.
  bool record = true;
  /// Serve the live dashboard (`hil monitor web`) at this ADDR:PORT while the run goes; empty:
  /// none.
  std::string dashboard;
  /// Another run's summary.json (or its out dir): the summary then carries, for every error
  /// metric (*error_deg*) and jet_impulse_Nms both runs have, the ratio baseline / this run.
  std::filesystem::path baseline;
  std::filesystem::path bin_dir;      ///< where the node executables are; empty = beside hil
  /// Secure mode: the directory scripts/dds-security made; every process joins with its own
  /// identity from it (docs/dds-security.md). Empty: the plain domain.
  std::filesystem::path secure;
  /// Multi-host (nodes/common/deployment.hpp): the hosts file (empty: the scenario's own
  /// `hosts:`, if any) and the host whose nodes this launcher starts (empty: every node here).
  std::filesystem::path hosts;
  std::string host;
};

/// Exit codes of `hil run`.
inline constexpr int kExitPassed = 0;
inline constexpr int kExitFailed = 1;       ///< the run completed but a criterion failed, or a node failed
inline constexpr int kExitBadInput = 2;     ///< bad scenario or command line: nothing was started
inline constexpr int kExitInterrupted = 130;

/// Runs the scenario; returns one of the exit codes above. Prints a one-line reason on stderr
/// for bad input before any node starts.
int run_scenario(const RunOptions& opts);

/// Evaluates criteria against merged metrics: the "criteria" array of summary.json.
nlohmann::json evaluate_criteria(const config::Scenario& s, const nlohmann::json& metrics,
                                 bool& all_passed);

/// Directory of the running executable (/proc/self/exe).
std::filesystem::path self_dir();

}  // namespace hil::launcher
