#pragma once
/// @file fault_tool.hpp
/// `hil fault inject TARGET KIND`: a fault into a running bench, over DDS (FaultCommand). The
/// gateway that owns the target checks it exactly as a scenario's fault and answers with a
/// FaultEvent: injected at the next tick, or rejected with the reason (it then does nothing).

#include <filesystem>
#include <string>
#include <vector>

namespace hil::launcher {

struct FaultInjectOptions {
  std::string target;               ///< device as the scenario names it
  std::string kind;                 ///< catalogue kind (nodes/common/faults.hpp)
  std::vector<std::string> params;  ///< KEY=VALUE, VALUE in YAML ("5", "[jet_a, jet_b]")
  double for_s = 0.0;               ///< sim seconds until cleared; 0 = stays
  std::string name;                 ///< default: live-<pid>
  unsigned domain = 0;
  std::filesystem::path scenario;   ///< optional: check against it before sending
  double timeout_s = 5.0;           ///< wait this long (wall) for the bench's answer
  /// Joined with DDS Security (--secure): every reader's match waits for an authentication
  /// handshake, so matches come slower and further apart.
  bool secure = false;
};

/// Exit code: 0 injected, 1 rejected by the bench or no answer, 2 bad input.
int run_fault_inject(const FaultInjectOptions& o);

}  // namespace hil::launcher
