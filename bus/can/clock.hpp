#pragma once
// The CAN layer's clock: CLOCK_MONOTONIC in ns (frame-fault due times, bus-load metering).
#include <time.h>

#include <cstdint>

namespace hil::can {

[[nodiscard]] inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace hil::can
