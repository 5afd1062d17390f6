#pragma once
// One CAN channel interface for the testbed, several implementations:
//   "socketcan:IFACE"  a PF_CAN raw socket bound to a kernel interface (can0, vcan0, ...)
//   "sim:NAME"         a client of the userspace bus `hil-canbus --bus NAME` (see sim_bus.hpp),
//                      for kernels without CAN support; it keeps vcan's semantics.
// A channel is a transport only: it never knows which device is on the bus.
//
// Semantics shared by all implementations (those of a Linux raw CAN socket with defaults):
//  - a frame sent on a channel reaches every other channel on the same bus, in one global
//    order, and is not received back by the sender (CAN_RAW_RECV_OWN_MSGS off);
//  - receive filters follow CAN_RAW_FILTER, error frames follow CAN_RAW_ERR_FILTER
//    (see filter_match() and error_mask_match() in frame.hpp);
//  - classic CAN only (can_dlc 0..8).
//
// Threads: send() and receive() may be called concurrently from two threads (one sender, one
// receiver). set_filters() / set_error_filter() are set-up calls: make them before receiving, or
// from the receiving thread. stats() may be called from any thread.
//
// Real-time note: after open_channel() returns, send(), receive(), fd(), name() and stats() do not
// allocate and do not throw; send() never blocks, receive() blocks at most timeout_ms.

#include <linux/can.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace hil::can {

/// A received frame and when it was received.
struct RxFrame {
  can_frame frame;
  std::int64_t t_ns;  ///< [ns] receive timestamp, CLOCK_REALTIME (kernel or bus-server stamp)
  std::uint8_t bus = 0;  ///< which bus of a RedundantChannel it came on (0: the first; else 0)
};

/// Outcome of a run-time bus operation.
enum class Status {
  ok,       ///< frame sent / received
  timeout,  ///< nothing received within the timeout (also: interrupted by a signal)
  closed,   ///< the bus went away (sim server stopped, interface removed); final
  invalid,  ///< the frame is not a valid classic CAN frame (see frame_defect()); nothing sent
  error,    ///< transient fault: transmit queue full (EAGAIN/ENOBUFS), socket error; counted
};

/// Monotonic counters of one channel since it was opened.
struct ChannelStats {
  std::uint64_t tx_frames;   ///< frames handed to the bus
  std::uint64_t rx_frames;   ///< frames delivered by receive() (after filtering)
  std::uint64_t tx_errors;   ///< send() calls that returned Status::error
  std::uint64_t rx_errors;   ///< receive faults (socket errors, malformed messages)
  std::uint64_t rx_dropped;  ///< frames lost because this channel's receive queue was full
};

class Channel {
 public:
  virtual ~Channel();
  Channel(const Channel&) = delete;
  Channel& operator=(const Channel&) = delete;
  Channel(Channel&&) = delete;
  Channel& operator=(Channel&&) = delete;

  /// Queues `f` for transmission without blocking. Returns ok, invalid (frame_defect(f) not
  /// empty; nothing sent, not counted), error (queue full or socket fault; counted in tx_errors),
  /// or closed (the bus is gone).
  [[nodiscard]] virtual Status send(const can_frame& f) noexcept = 0;

  /// Waits up to `timeout_ms` [ms] for a frame that passes the filters and stores it in `out`.
  /// timeout_ms: 0 = poll once, -1 = wait forever. Returns ok, timeout, closed or error.
  [[nodiscard]] virtual Status receive(RxFrame& out, int timeout_ms) noexcept = 0;

  /// Replaces the receive filters (CAN_RAW_FILTER semantics, at most kMaxFilters entries).
  /// Never called: receive all data frames. Empty span: receive no data frames.
  /// Throws std::invalid_argument for too many filters, std::system_error if the OS refuses.
  virtual void set_filters(std::span<const can_filter> filters) = 0;

  /// Selects which error frames are received (CAN_RAW_ERR_FILTER semantics; default 0 = none).
  /// Throws std::system_error if the OS refuses.
  virtual void set_error_filter(can_err_mask_t mask) = 0;

  /// Pollable descriptor: readable when receive(out, 0) would find data. With filters set it may
  /// still return timeout after discarding frames that do not pass them.
  [[nodiscard]] virtual int fd() const noexcept = 0;

  /// "socketcan:IFACE" or "sim:NAME".
  [[nodiscard]] virtual const std::string& name() const noexcept = 0;

  [[nodiscard]] virtual ChannelStats stats() const noexcept = 0;

 protected:
  Channel() = default;
};

/// Largest number of receive filters a channel accepts (the kernel's CAN_RAW_FILTER_MAX).
inline constexpr std::size_t kMaxFilters = 512;

/// True when socket(PF_CAN, SOCK_RAW, CAN_RAW) succeeds on this kernel.
[[nodiscard]] bool kernel_has_socketcan() noexcept;

/// Resolves a channel spec: "auto" | "socketcan:IFACE" | "sim:NAME".
/// "auto" becomes "socketcan:vcan0" when the kernel has SocketCAN and vcan0 exists, else
/// "sim:hil0"; the choice and its reason are logged (spdlog info). Other well-formed specs are
/// returned unchanged. Throws std::invalid_argument for a malformed spec; the message names the
/// spec and the accepted forms.
[[nodiscard]] std::string resolve_spec(std::string_view spec);

/// Opens the channel named by `spec` (resolved as by resolve_spec()). Throws
///  - std::invalid_argument for a malformed spec,
///  - std::system_error with errno text for OS failures
///    (e.g. "socketcan:vcan0: socket(AF_CAN): Address family not supported by protocol"),
///  - std::runtime_error when the sim bus is not running ("userspace CAN bus 'NAME' is not
///    running: start `hil-canbus --bus NAME` (hil run starts it for you)").
[[nodiscard]] std::unique_ptr<Channel> open_channel(std::string_view spec);

}  // namespace hil::can
