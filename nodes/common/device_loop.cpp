#include "nodes/common/device_loop.hpp"

#include <spdlog/spdlog.h>

#include "bus/devices/reaction_wheel_pdo.hpp"

namespace hil::node {

int run_device_loop(NodeContext& ctx, can::Channel& can,
                    const std::function<FrameVerdict(const can_frame&, uint8_t*)>& on_frame,
                    const std::function<void(uint64_t tick)>& on_sync) {
  DeviceLoopCounters c;
  uint64_t rejected = 0;
  int rc = 0;
  can::RxFrame rx{};
  while (!stop_requested()) {
    const can::Status st = can.receive(rx, 100);
    if (st == can::Status::timeout) continue;
    if (st == can::Status::closed) {
      spdlog::error("CAN channel {} closed", can.name());
      rc = 1;
      break;
    }
    if (st != can::Status::ok) {
      ++c.rx_errors;
      ctx.health->count_error();
      continue;
    }
    uint8_t counter = 0;
    const FrameVerdict v = on_frame(rx.frame, &counter);
    if (v == FrameVerdict::rejected) {
      ctx.health->count_warning();
      if (rejected++ < 20) {
        spdlog::warn("rejected malformed frame id 0x{:03x} dlc {}", rx.frame.can_id, rx.frame.can_dlc);
      }
      continue;
    }
    if (v != FrameVerdict::sync) continue;
    if (counter != 0 && counter != devices::rw::sync_counter_for_tick(c.ticks) &&
        c.sync_counter_mismatches++ < 10) {
      spdlog::warn("SYNC counter {} does not match tick {}", counter, c.ticks);
    }
    on_sync(c.ticks);
    ++c.ticks;
  }
  ctx.metrics.counter("sync_counter_mismatches", static_cast<double>(c.sync_counter_mismatches));
  ctx.metrics.counter("rx_errors", static_cast<double>(c.rx_errors));
  return rc;
}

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
