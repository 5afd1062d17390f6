#pragma once
/// @file fault_report.hpp
/// `hil fault report RUN_DIR`: the fault table of a finished run (its summary.json): each fault
/// with when it was injected, when and by what it was detected, the latency, the flight
/// software's reaction and the outcome; as aligned text, or as a Markdown table.

#include <filesystem>

namespace hil::launcher {

struct FaultReportOptions {
  std::filesystem::path run_dir;  ///< a `hil run` out dir (or its summary.json)
  bool markdown = false;
};

/// Exit code: 0 printed (also when the run had no faults: it says so), 2 no or bad summary.
int run_fault_report(const FaultReportOptions& o);

}  // namespace hil::launcher
