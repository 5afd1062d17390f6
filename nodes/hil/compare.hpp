#pragma once
/// @file compare.hpp
/// `hil compare A/summary.json B/summary.json [...]`: summaries side by side — pass/fail, every
/// criterion and metric — and, where the runs fired jets, the fuel ratio of each run to the
/// first (jet torque impulse B / A). With --plot FILE, one PNG of the runs' cumulative jet
/// impulse over time (from each run's truth.csv; needs gnuplot).

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace hil::launcher {

/// Accepts a summary.json or a run directory holding one. Returns the exit code: 0 when every
/// file was read, 2 for a missing or malformed file (named in the message on `err`).
int compare_summaries(const std::vector<std::filesystem::path>& files, std::ostream& out,
                      std::ostream& err, const std::filesystem::path& plot = {});

}  // namespace hil::launcher
