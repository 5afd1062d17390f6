#include "bus/can/redundant_channel.hpp"

#include <poll.h>
#include <time.h>

#include <stdexcept>

namespace hil::can {

namespace {
std::int64_t monotonic_ms() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1'000'000;
}
}  // namespace

RedundantChannel::RedundantChannel(std::unique_ptr<Channel> bus0, std::unique_ptr<Channel> bus1)
    : bus_{std::move(bus0), std::move(bus1)} {
  if (!bus_[0] || !bus_[1]) throw std::invalid_argument("RedundantChannel needs two channels");
  name_ = bus_[0]->name() + "|" + bus_[1]->name();
}

RedundantChannel::~RedundantChannel() = default;

Status RedundantChannel::receive(RxFrame& out, int timeout_ms) noexcept {
  const std::int64_t until = timeout_ms < 0 ? -1 : monotonic_ms() + timeout_ms;
  for (;;) {
    // Whatever either bus has now, the two taken in turn.
    for (int k = 0; k < 2; ++k) {
      const std::uint8_t i = static_cast<std::uint8_t>((next_ + k) % 2);
      if (closed_[i]) continue;
      const Status st = bus_[i]->receive(out, 0);
      if (st == Status::closed) {
        closed_[i] = true;
        continue;
      }
      if (st == Status::timeout) continue;
      next_ = static_cast<std::uint8_t>((i + 1) % 2);
      out.bus = i;
      return st;  // ok or error
    }
    if (closed_[0] && closed_[1]) return Status::closed;
    int left = -1;
    if (until >= 0) {
      const std::int64_t now = monotonic_ms();
      if (now >= until) return Status::timeout;
      left = static_cast<int>(until - now);
    }
    pollfd p[2] = {{bus_[0]->fd(), POLLIN, 0}, {bus_[1]->fd(), POLLIN, 0}};
    if (closed_[0]) p[0].fd = -1;
    if (closed_[1]) p[1].fd = -1;
    if (::poll(p, 2, left) < 0) return Status::timeout;  // a signal: as Channel says
  }
}

void RedundantChannel::set_filters(std::span<const can_filter> filters) {
  bus_[0]->set_filters(filters);
  bus_[1]->set_filters(filters);
}

void RedundantChannel::set_error_filter(can_err_mask_t mask) {
  bus_[0]->set_error_filter(mask);
  bus_[1]->set_error_filter(mask);
}

ChannelStats RedundantChannel::stats() const noexcept {
  const ChannelStats a = bus_[0]->stats(), b = bus_[1]->stats();
  return {a.tx_frames + b.tx_frames, a.rx_frames + b.rx_frames, a.tx_errors + b.tx_errors, a.rx_errors + b.rx_errors,
          a.rx_dropped + b.rx_dropped};
}

}  // namespace hil::can
