#include "bus/can/metered_channel.hpp"

#include "bus/can/clock.hpp"

namespace hil::can {

MeteredChannel::MeteredChannel(std::unique_ptr<Channel> inner, std::uint32_t bitrate_bps)
    : inner_(std::move(inner)), meter_(bitrate_bps) {}

void MeteredChannel::count(const can_frame& f) noexcept {
  std::lock_guard lk(mu_);
  if ((f.can_id & CAN_ERR_FLAG) != 0) {
    ++error_frames_;  // the controller's report, not a frame on the wire
  } else {
    (void)meter_.add(f, monotonic_ns());
  }
}

Status MeteredChannel::send(const can_frame& f) noexcept {
  const Status st = inner_->send(f);
  if (st == Status::ok) count(f);
  return st;
}

Status MeteredChannel::receive(RxFrame& out, int timeout_ms) noexcept {
  const Status st = inner_->receive(out, timeout_ms);
  if (st == Status::ok) count(out.frame);
  return st;
}

MeteredChannel::Snapshot MeteredChannel::snapshot() const noexcept {
  std::lock_guard lk(mu_);
  return {meter_.frames(), error_frames_, meter_.busy_ns(), meter_.peak_window_load()};
}

}  // namespace hil::can
