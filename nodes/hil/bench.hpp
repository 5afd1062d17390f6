#pragma once
/// @file bench.hpp
/// `hil bench --out DIR`: in one run, on one machine, side by side:
///  - the floor: cyclictest at the loop period (1 ms, SCHED_FIFO 80); ddsperf ping-pong between
///    two processes (the denominator of the end-to-end figure), the same paced at one ping every
///    10 ms, and in one process (-L) for reference; a raw CAN frame round trip on the CAN backend;
///  - the testbed: zhang_hao_damping in lockstep at 1 kHz physics / 100 Hz control, and the
///    skeleton (two_wheel_damping) in real time at 1 kHz physics with 100 Hz and 1 kHz control.
/// Writes DIR/bench.json: every figure (a ratio against the floor measured in the same run) with
/// its target, its formula and the raw p50 / p99 / p99.9 / max it came from; the floor's and the
/// runs' numbers; "plots": the histogram PNGs (wake-up latency against cyclictest's, tick
/// execution times, end-to-end latency against ddsperf), made with gnuplot from .dat files and
/// DIR/plots.gp. The tools' own output stays in DIR/floor, the runs in DIR/<run>.
/// A tool that is missing (cyclictest: rt-tests, ddsperf, gnuplot) leaves its figures null, or
/// "plots" {"error": ...}, with the reason.

#include <filesystem>
#include <string>

namespace hil::launcher {

struct BenchOptions {
  std::filesystem::path out;
  double duration_s = 10.0;      ///< [s] wall time of each floor measurement and real-time run
  double lockstep_sim_s = 200.0; ///< [s] simulated time of the lockstep run
  std::string can = "auto";      ///< CAN backend for the round trip and the runs
  unsigned domain = 0;           ///< DDS domain of ddsperf and the runs (one after the other)
  std::filesystem::path bin_dir; ///< where hil and the nodes are; empty = beside this executable
  /// DDS Security directory (scripts/dds-security): the lockstep run and the ddsperf ping-pong
  /// again, secured, with their ratios to the plain ones. Empty: not measured.
  std::filesystem::path secure;
};

/// Exit 0 when every measurement ran (targets met or not: they are reported), 1 when a testbed
/// run failed, 2 for bad input.
int run_bench(const BenchOptions& o);

}  // namespace hil::launcher
