#pragma once
/// @file realtime.hpp
/// Real-time set-up of a periodic loop's process: lock memory (mlockall), SCHED_FIFO at a
/// priority, pin to a CPU. Each step that the system refuses (no CAP_IPC_LOCK / CAP_SYS_NICE,
/// RLIMIT_RTPRIO, a CPU not in the process's set) falls back to the default with one logged
/// warning naming the step and the errno text; the run goes on. Set-up only, never in a loop.

#include <string>

namespace hil::node {

struct RealtimeConfig {
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  int priority = 0;         ///< SCHED_FIFO priority 1..99; 0 = keep SCHED_OTHER
  int cpu = -1;             ///< pin to this CPU; -1 = no affinity
};

struct RealtimeResult {
  bool memory_locked = false;
  bool fifo = false;
  bool pinned = false;
  std::string summary;  ///< e.g. "memory locked, SCHED_FIFO 80, CPU 1" or what fell back
};

RealtimeResult apply_realtime(const RealtimeConfig& c);

}  // namespace hil::node
