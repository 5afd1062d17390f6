#pragma once
// Two CAN buses as one channel, for ECSS-E-ST-50-15C style bus redundancy: a node is attached
// to bus 0 (its nominal bus) and bus 1 (the redundant one) and talks on one of them, the
// selected bus; select() toggles. send() goes to the selected bus only, send_on() to a given
// one (a heartbeat both buses carry). receive() hears both: every frame that passes the filters
// is returned with RxFrame::bus saying where it came from, so the caller tells the selected
// bus's traffic from what it only monitors on the other one.
//
// Threads: as Channel (one sender, one receiver, concurrently); select() and selected() from
// any thread (one atomic). The two inner channels are only used through this one.
// After construction nothing here allocates or throws, except set_filters() as Channel says.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "bus/can/channel.hpp"

namespace hil::can {

class RedundantChannel final : public Channel {
 public:
  /// Takes both channels (not null). Bus 0 is selected.
  RedundantChannel(std::unique_ptr<Channel> bus0, std::unique_ptr<Channel> bus1);
  ~RedundantChannel() override;

  void select(std::uint8_t bus) noexcept { selected_.store(bus == 0 ? 0 : 1, std::memory_order_relaxed); }
  [[nodiscard]] std::uint8_t selected() const noexcept { return selected_.load(std::memory_order_relaxed); }
  [[nodiscard]] Channel& bus(std::uint8_t i) noexcept { return i == 0 ? *bus_[0] : *bus_[1]; }
  [[nodiscard]] const Channel& bus(std::uint8_t i) const noexcept { return i == 0 ? *bus_[0] : *bus_[1]; }

  /// Sends on the selected bus.
  [[nodiscard]] Status send(const can_frame& f) noexcept override { return bus(selected()).send(f); }
  /// Sends on bus `i` (0 or 1), whichever is selected.
  [[nodiscard]] Status send_on(std::uint8_t i, const can_frame& f) noexcept { return bus(i).send(f); }
  /// The next frame of either bus (RxFrame::bus says which). closed only when both are.
  [[nodiscard]] Status receive(RxFrame& out, int timeout_ms) noexcept override;
  /// Both buses get the same filters.
  void set_filters(std::span<const can_filter> filters) override;
  void set_error_filter(can_err_mask_t mask) override;
  /// The selected bus's descriptor (poll() on it does not see the other bus: use receive()).
  [[nodiscard]] int fd() const noexcept override { return bus(selected()).fd(); }
  /// "NAME0|NAME1".
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  /// Both buses' counters, summed.
  [[nodiscard]] ChannelStats stats() const noexcept override;

 private:
  std::unique_ptr<Channel> bus_[2];
  std::atomic<std::uint8_t> selected_{0};
  std::uint8_t next_ = 0;       // which bus receive() reads first (alternates: neither starves)
  bool closed_[2] = {false, false};
  std::string name_;
};

}  // namespace hil::can
