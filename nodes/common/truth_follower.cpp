#include "nodes/common/truth_follower.hpp"

namespace hil::node {

TruthFollower::TruthFollower(dds::Participant& p) : reader_(p), ws_(p) { ws_.attach(reader_); }

void TruthFollower::drain() noexcept {
  msg::TruthState t{};
  while (reader_.take(t)) {
    latest_ = t;
    have_ = true;
  }
}

const msg::TruthState& TruthFollower::at(uint64_t tick, bool lockstep) noexcept {
  drain();
  const int64_t give_up = monotonic_ns() + 5'000'000'000;
  while (lockstep && (!have_ || latest_.tick < tick) && !stop_requested() && monotonic_ns() < give_up) {
    (void)ws_.wait(std::chrono::milliseconds(20));
    drain();
  }
  if (!have_ || latest_.tick != tick) ++stale_;
  return latest_;
}

}  // namespace hil::node
