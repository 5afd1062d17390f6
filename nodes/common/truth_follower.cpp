#include "nodes/common/truth_follower.hpp"

#include <algorithm>

namespace hil::node {

TruthFollower::TruthFollower(dds::Participant& p, std::chrono::nanoseconds realtime_wait)
    : reader_(p), ws_(p), realtime_wait_(realtime_wait) {
  ws_.attach(reader_);
}

void TruthFollower::drain() noexcept {
  msg::TruthState t{};
  while (reader_.take(t)) {
    latest_ = t;
    have_ = true;
  }
}

const msg::TruthState& TruthFollower::at(uint64_t tick, bool lockstep) noexcept {
  drain();
  if (lockstep) {
    const int64_t give_up = monotonic_ns() + 5'000'000'000;
    while ((!have_ || latest_.tick < tick) && !stop_requested() && monotonic_ns() < give_up) {
      (void)ws_.wait(std::chrono::milliseconds(20));
      drain();
    }
    if (!have_ || latest_.tick != tick) ++stale_;
    return latest_;
  }
  auto fresh = [&] { return have_ && (!served_any_ || latest_.tick > served_tick_); };
  const int64_t give_up = monotonic_ns() + realtime_wait_.count();
  while (!fresh() && !stop_requested()) {
    const int64_t left = give_up - monotonic_ns();
    if (left <= 0) break;
    (void)ws_.wait(std::chrono::nanoseconds(std::min<int64_t>(left, 5'000'000)));
    drain();
  }
  if (!fresh()) ++stale_;
  if (have_) {
    served_any_ = true;
    served_tick_ = latest_.tick;
  }
  return latest_;
}

}  // namespace hil::node
