#pragma once
/// @file replay.hpp
/// `hil replay RUN_DIR --node NAME`: feed one node, started alone on its own DDS domain, every
/// input another run recorded (RUN_DIR/recording.mcap: every sample not written by that node),
/// in the order the recorder received them, and compare what it writes with what the original
/// node wrote in that run. A regression test for the flight software against a real run, and
/// the way to check that a node is a deterministic function of its inputs.
///
/// Pacing follows the recording: the inputs before the original node's output for tick k go
/// out, then the replay waits for the replayed node's output for tick k (a lockstep node waits
/// for its inputs, so it cannot run ahead). When the node does not answer within 0.2 s, the
/// next input not sent yet of that tick or an earlier one goes out ahead, one every 0.2 s (the
/// recorder takes in batches, so an input can be recorded a little after the output it caused);
/// after 8 s (longer than a node's own 5 s wait for a missing input) the output is missing.
///
/// Lockstep recordings only (in real time a node's outputs depend on when inputs come). Nodes:
/// adcs (WheelCommand, ThrusterCommand, GimbalCommand compared) and sensors (GyroSample,
/// AttitudeSample, EncoderSample).
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>

namespace hil::launcher {

struct ReplayOptions {
  std::filesystem::path run_dir;   ///< a `hil run` out dir with recording.mcap and summary.json
  std::string node;                ///< the scenario node to replay
  std::filesystem::path out;       ///< where the replayed node's log and replay.json go
  std::filesystem::path scenario;  ///< empty: the one summary.json names
  uint32_t domain = 0;             ///< DDS domain of the replay (nothing else should run on it)
  double tolerance = 1e-9;         ///< largest |difference| of a numeric field that is a match
  std::filesystem::path bin_dir;   ///< where the node executables are; empty = beside hil
  bool progress = true;
};

/// Exit 0: every output of the recording came again and matched; 1: an output differed or did
/// not come; 2: bad input (no recording, not lockstep, unknown or unsupported node).
int run_replay(const ReplayOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace hil::launcher
