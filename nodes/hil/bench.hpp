#pragma once
/// @file bench.hpp
/// `hil bench --out DIR`: in one run, on one machine, the floor (cyclictest at the loop period,
/// ddsperf ping-pong, a raw CAN frame round trip on the run's CAN backend) and the testbed
/// (zhang_hao_damping in lockstep at 1 kHz physics / 100 Hz control; the skeleton in real time
/// at 1 kHz physics with 100 Hz and 1 kHz control), side by side. Writes DIR/bench.json: every
/// figure with the raw p50 / p99 / p99.9 / max it came from, and the ratios that are the result.
/// A tool that is missing (cyclictest: rt-tests) leaves its figures null with the reason.

#include <filesystem>
#include <string>

namespace hil::launcher {

struct BenchOptions {
  std::filesystem::path out;
  double duration_s = 10.0;      ///< [s] wall time of each floor measurement and real-time run
  double lockstep_sim_s = 200.0; ///< [s] simulated time of the lockstep run
  std::string can = "auto";      ///< CAN backend for the round trip and the runs
  unsigned domain = 0;           ///< DDS domain of the runs (one after the other)
  std::filesystem::path bin_dir; ///< where hil and the nodes are; empty = beside this executable
};

/// Exit 0 when every measurement ran (targets met or not: they are reported), 1 when a testbed
/// run failed, 2 for bad input.
int run_bench(const BenchOptions& o);

}  // namespace hil::launcher
