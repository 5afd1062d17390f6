#pragma once
// A Channel decorator that measures what passes through it: the wire time of every frame sent
// and received (bus_load.hpp), the error frames received, as a load over any interval the caller
// asks about. Put it directly on one bus's channel (under a RedundantChannel: one per bus).
//
// It sees what its owner sees: the frames it sends and the frames its receive filters pass.
// For the gateway that is the bus's traffic (every other node answers it or babbles on ids it
// listens to), not frames it filters out.
//
// Threads: send() and receive() from two threads, as Channel allows; snapshot() from any.
// Real time: no allocation, no exceptions after construction (a mutex guards the meter).
#include <memory>
#include <mutex>

#include "bus/can/bus_load.hpp"
#include "bus/can/channel.hpp"

namespace hil::can {

class MeteredChannel final : public Channel {
 public:
  /// Counts at `bitrate_bps` [bit/s] (the bus's nominal rate: the wire time of a frame).
  explicit MeteredChannel(std::unique_ptr<Channel> inner, std::uint32_t bitrate_bps = kDefaultBitrate);

  [[nodiscard]] Status send(const can_frame& f) noexcept override;
  [[nodiscard]] Status receive(RxFrame& out, int timeout_ms) noexcept override;
  void set_filters(std::span<const can_filter> filters) override { inner_->set_filters(filters); }
  void set_error_filter(can_err_mask_t mask) override { inner_->set_error_filter(mask); }
  [[nodiscard]] int fd() const noexcept override { return inner_->fd(); }
  [[nodiscard]] const std::string& name() const noexcept override { return inner_->name(); }
  [[nodiscard]] ChannelStats stats() const noexcept override { return inner_->stats(); }

  struct Snapshot {
    std::uint64_t frames = 0;        ///< data and remote frames sent or received
    std::uint64_t error_frames = 0;  ///< error frames received (no wire time counted)
    std::int64_t busy_ns = 0;        ///< [ns] their wire time so far
    double peak_window_load = 0.0;   ///< [fraction] highest 100 ms window so far
  };
  [[nodiscard]] Snapshot snapshot() const noexcept;

  /// Load between two snapshots taken `elapsed_ns` [ns] apart [fraction; 0 for elapsed_ns <= 0].
  [[nodiscard]] static double load_between(const Snapshot& before, const Snapshot& after,
                                           std::int64_t elapsed_ns) noexcept {
    return elapsed_ns <= 0 ? 0.0
                           : static_cast<double>(after.busy_ns - before.busy_ns) / static_cast<double>(elapsed_ns);
  }

 private:
  void count(const can_frame& f) noexcept;

  std::unique_ptr<Channel> inner_;
  mutable std::mutex mu_;
  BusLoadMeter meter_;
  std::uint64_t error_frames_ = 0;
};

}  // namespace hil::can
