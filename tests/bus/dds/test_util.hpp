#pragma once
/// Helpers shared by the bus/dds tests: a per-process domain id and topic names, so test
/// processes running in parallel never see each other's samples.

#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <string>

#include "bus/dds/topics.hpp"

namespace hil::dds::test {

/// Domain id in 20..219 derived from the process id.
inline uint32_t test_domain() { return static_cast<uint32_t>(::getpid() % 200 + 20); }

/// Topic name made unique to this process.
inline std::string unique_topic(const char* base) {
  return std::string(base) + "_" + std::to_string(::getpid());
}

inline constexpr std::chrono::seconds kTimeout{5};

/// Waits (on a private waitset) until `r` yields one sample or kTimeout passes.
template <class Msg>
bool take_within(Participant& p, Reader<Msg>& r, Msg& out,
                 std::chrono::nanoseconds timeout = kTimeout) {
  WaitSet ws(p);
  ws.attach(r);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (r.take(out)) return true;
    (void)ws.wait(std::chrono::milliseconds(100));
  }
  return r.take(out);
}

}  // namespace hil::dds::test
