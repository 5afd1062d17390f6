#pragma once
// Channel over real SocketCAN: a PF_CAN raw socket bound to one interface (can0, vcan0, ...).
//
// Receive filtering is done by the kernel (CAN_RAW_FILTER, CAN_RAW_ERR_FILTER). Receive
// timestamps come from SO_TIMESTAMPNS (CLOCK_REALTIME, stamped by the kernel on arrival);
// rx_dropped comes from SO_RXQ_OVFL when the kernel supports it. send() writes with
// MSG_DONTWAIT: a full transmit queue (EAGAIN/ENOBUFS) returns Status::error and is counted.
// A removed interface (ENODEV/ENXIO) returns Status::closed.
//
// Real-time note: send()/receive() do one poll() and one send()/recvmsg() system call, no
// allocation, no exceptions.

#include <atomic>
#include <cstdint>
#include <string>

#include "bus/can/channel.hpp"
#include "bus/can/unique_fd.hpp"

namespace hil::can {

class SocketCanChannel final : public Channel {
 public:
  /// Opens a raw socket on interface `iface` (1..15 characters). Throws std::system_error with
  /// errno text naming the failing step, e.g. "socketcan:vcan0: socket(AF_CAN): Address family
  /// not supported by protocol" or "socketcan:can7: if_nametoindex: No such device".
  explicit SocketCanChannel(std::string iface);

  [[nodiscard]] Status send(const can_frame& f) noexcept override;
  [[nodiscard]] Status receive(RxFrame& out, int timeout_ms) noexcept override;
  void set_filters(std::span<const can_filter> filters) override;
  void set_error_filter(can_err_mask_t mask) override;
  [[nodiscard]] int fd() const noexcept override { return fd_.get(); }
  [[nodiscard]] const std::string& name() const noexcept override { return name_; }
  [[nodiscard]] ChannelStats stats() const noexcept override;

 private:
  std::string name_;
  UniqueFd fd_;
  std::atomic<std::uint64_t> tx_frames_{0};
  std::atomic<std::uint64_t> rx_frames_{0};
  std::atomic<std::uint64_t> tx_errors_{0};
  std::atomic<std::uint64_t> rx_errors_{0};
  std::atomic<std::uint64_t> rx_dropped_{0};
};

}  // namespace hil::can
