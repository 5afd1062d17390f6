#include "nodes/common/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include <spdlog/spdlog.h>

namespace hil::node {

RealtimeResult apply_realtime(const RealtimeConfig& c) {
  RealtimeResult r;
  auto add = [&](const std::string& s) { r.summary += (r.summary.empty() ? "" : ", ") + s; };
  if (c.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
      add("memory locked");
    } else {
      spdlog::warn("real time: mlockall failed ({}): pages may be swapped out; going on unlocked",
                   std::strerror(errno));
      add("memory not locked");
    }
  }
  if (c.priority > 0) {
    sched_param p{};
    p.sched_priority = c.priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) {
      r.fifo = true;
      add("SCHED_FIFO " + std::to_string(c.priority));
    } else {
      spdlog::warn("real time: SCHED_FIFO priority {} refused ({}): going on with SCHED_OTHER",
                   c.priority, std::strerror(errno));
      add("SCHED_OTHER (FIFO refused)");
    }
  }
  if (c.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(c.cpu), &set);
    if (sched_setaffinity(0, sizeof set, &set) == 0) {
      r.pinned = true;
      add("CPU " + std::to_string(c.cpu));
    } else {
      spdlog::warn("real time: pinning to CPU {} refused ({}): going on unpinned", c.cpu, std::strerror(errno));
      add("unpinned (CPU " + std::to_string(c.cpu) + " refused)");
    }
  }
  if (r.summary.empty()) r.summary = "no real-time settings requested";
  return r;
}

}  // namespace hil::node
