#pragma once
/// @file heap_watch.hpp
/// "No heap allocation in a loop after start-up", checked in the running node processes.
///
/// Every node executable links this file, which puts counting wrappers in front of the C heap
/// (malloc, calloc, realloc, aligned_alloc, posix_memalign, memalign: every path to the heap,
/// so operator new, Eigen's aligned allocator, Cyclone DDS's ddsrt_malloc, spdlog and fmt are
/// all seen). A thread that calls watch_this_thread() has its allocations counted from then on;
/// other threads and the start-up before it are not counted. A node's loop starts watching
/// once it is warmed up (a few ticks in), and run_node reports the count in the node's
/// counters as `loop_heap_allocations`, with the call stack of the first one in the log.

#include <cstdint>

namespace hil::node::heap {

/// Counts the calling thread's heap allocations from now until unwatch_this_thread().
void watch_this_thread() noexcept;
void unwatch_this_thread() noexcept;
/// Stops counting on this thread for its lifetime, for work that is not the loop's own (a
/// fault the test bench injects, a device re-configured after a reboot), then resumes.
class Pause {
 public:
  Pause() noexcept;
  ~Pause();
  Pause(const Pause&) = delete;
  Pause& operator=(const Pause&) = delete;

 private:
  bool was_watching_;
};

/// Allocations counted so far, all watched threads together, except Cyclone DDS's own.
[[nodiscard]] uint64_t allocations() noexcept;
/// Allocations Cyclone DDS itself made on a watched thread (the library's own code called
/// malloc: e.g. the serialised copy of a sample that dds_write keeps; in secure mode also its
/// security plugins and OpenSSL, which allocate per message they encrypt), counted apart from
/// allocations().
[[nodiscard]] uint64_t dds_allocations() noexcept;
/// Threads that ever watched (0: no loop reached its warmed-up state).
[[nodiscard]] uint64_t watched_threads() noexcept;
/// Writes the call stack of the first counted allocation to stderr (nothing if none).
void print_first_allocation_stack() noexcept;

}  // namespace hil::node::heap
