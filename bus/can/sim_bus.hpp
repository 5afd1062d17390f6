#pragma once
// Userspace CAN bus for kernels without CAN support, with vcan's semantics.
//
// One SimBusServer per named bus listens on the abstract AF_UNIX SOCK_SEQPACKET address
// "\0hil-can/<NAME>" (see sim_bus_address()); each SimChannel is one connection to it. Every
// frame a client sends is stamped by the server (CLOCK_REALTIME, at receipt) and forwarded to
// every OTHER connected client in the order the server received them; it is never echoed to its
// sender. Forwarding never blocks: when a client's socket buffer is full the frame is dropped
// for that client and counted (like a kernel rx-queue overflow), the rest of the bus goes on.
// Filters are applied client side (filter_match()). The sim bus produces no error frames.
//
// The wire (SimBusOptions): every frame occupies a modelled classic CAN wire for its
// frame_time_ns() at the bus's bit rate (bus_load.hpp). Two modes:
//  - accounting only (default): frames are forwarded at once; the server lays them on a virtual
//    wire timeline (a frame starts when it arrives or when the previous one ends, whichever is
//    later) to measure busy time, load and the wait a real wire would have imposed. Adds no
//    latency: the lockstep runs' critical path goes through this bus.
//  - wire timing: frames really wait. The wire carries one frame at a time and delivers it to
//    the other clients when its last bit has passed (stamped then). Frames sent while the wire
//    is busy wait; each client's frames leave in the order it sent them (one transmit FIFO per
//    node, like a SocketCAN interface's queue), and when the wire frees, the head frames of all
//    waiting clients arbitrate: the lowest arbitration_key() (lower identifier) goes first, ties
//    in arrival order. A client with tx_queue_frames waiting is not read until one leaves, so
//    its socket fills and its send() returns Status::error, as a full kernel queue would.
// Either way there is one global order, the wire's, and every other client sees it.
//
// Wire message (both directions, one SEQPACKET message each, little-endian, wire::kMessageSize):
//   offset  0  int64   t_ns        [ns] CLOCK_REALTIME server stamp (ignored from clients)
//   offset  8  uint32  can_id      identifier and CAN_EFF_FLAG / CAN_RTR_FLAG
//   offset 12  uint8   dlc         0..8
//   offset 13  uint8[3] reserved   must be zero
//   offset 16  uint8[8] data
//   offset 24  uint32  rx_dropped  frames the server dropped for the receiving client so far
//                                  (cumulative, like SO_RXQ_OVFL; ignored from clients)
// The server rejects (counts, logs throttled, discards) any message of the wrong size, with
// non-zero reserved bytes, or whose frame is not frame_valid() (dlc > 8, an 11-bit identifier
// overflow without CAN_EFF_FLAG, CAN_ERR_FLAG); the sending client stays connected.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bus/can/bus_load.hpp"
#include "bus/can/channel.hpp"
#include "bus/can/unique_fd.hpp"

namespace hil::can {

namespace wire {

inline constexpr std::size_t kMessageSize = 28;

/// One wire message, decoded. Pure data.
struct Message {
  std::int64_t t_ns = 0;  ///< [ns] CLOCK_REALTIME
  std::uint32_t can_id = 0;
  std::uint8_t dlc = 0;
  std::array<std::uint8_t, 8> data{};
  std::uint32_t rx_dropped = 0;
};

/// Writes `m` into `out` (reserved bytes zero). Pure.
void encode(const Message& m, std::span<std::uint8_t, kMessageSize> out) noexcept;

/// Decodes `in`; std::nullopt if in.size() != kMessageSize or a reserved byte is not zero.
/// Does not check the frame itself (see frame_valid()). Pure.
[[nodiscard]] std::optional<Message> decode(std::span<const std::uint8_t> in) noexcept;

[[nodiscard]] Message from_frame(const can_frame& f, std::int64_t t_ns,
                                 std::uint32_t rx_dropped) noexcept;
[[nodiscard]] can_frame to_frame(const Message& m) noexcept;

}  // namespace wire

/// Bus names: 1..64 characters of [A-Za-z0-9._-].
[[nodiscard]] bool sim_bus_name_valid(std::string_view name) noexcept;

/// The abstract socket name of bus `name`: a leading '\0' followed by "hil-can/<name>".
[[nodiscard]] std::string sim_bus_address(std::string_view name);

/// True when a server for bus `name` is listening. Does not connect (reads /proc/net/unix when
/// available), so it does not show up in the server's client counts.
[[nodiscard]] bool sim_bus_running(std::string_view name) noexcept;

/// How a SimBusServer models its wire. See the file comment.
struct SimBusOptions {
  std::uint32_t bitrate_bps = kDefaultBitrate;  ///< [bit/s] > 0, the modelled wire's bit rate
  bool wire_timing = false;          ///< hold frames for their wire time (adds real latency)
  std::size_t tx_queue_frames = 64;  ///< frames a client may have waiting (wire timing), >= 1
  std::int64_t load_window_ns = 100'000'000;  ///< [ns] window of the peak load figure, > 0
  /// [bytes] send buffer of each client's socket: how far a client may fall behind before its
  /// frames are dropped (about 800 bytes a frame). 4 MiB: some 5000 frames, a second of a busy
  /// bus, so a recorder busy writing loses nothing. 0: the system default (about 270 frames).
  /// Above net.core.wmem_max only with CAP_NET_ADMIN (else the kernel's limit holds).
  int client_sndbuf_bytes = 4 << 20;
};

/// The server of one named bus. Single-threaded: run_once()/run() on one thread; stats() and
/// name() from any thread. Non-copyable, non-movable.
class SimBusServer {
 public:
  /// Binds and listens. Throws std::invalid_argument for an invalid name or options (bit rate
  /// 0, tx_queue_frames 0, load_window_ns <= 0), std::runtime_error ("userspace CAN bus 'NAME'
  /// is already running") if the address is taken, std::system_error for other OS failures.
  explicit SimBusServer(std::string name, SimBusOptions options = {});
  ~SimBusServer();
  SimBusServer(const SimBusServer&) = delete;
  SimBusServer& operator=(const SimBusServer&) = delete;
  SimBusServer(SimBusServer&&) = delete;
  SimBusServer& operator=(SimBusServer&&) = delete;

  /// Waits up to `timeout_ms` [ms] (-1 forever) for activity, then accepts new clients, reads
  /// their messages and forwards them (with wire timing: queues them, and delivers the frame
  /// on the wire once its time is up). Returns early when interrupted by a signal. Never
  /// throws; faults are counted and logged (throttled). Allocates only when a client connects.
  void run_once(int timeout_ms) noexcept;

  /// Calls run_once() with a short timeout until `stop` is true.
  void run(const std::atomic<bool>& stop) noexcept;

  /// The medium itself failing (the fault `can_bus_loss`: a cut harness, a shorted transceiver):
  /// while down, every frame a client sends is lost before it reaches the wire, as on a SocketCAN
  /// interface set down; clients stay connected and nothing is reported to them. Async-signal-safe
  /// (one atomic store), any thread.
  void set_medium_down(bool down) noexcept { medium_down_.store(down, std::memory_order_relaxed); }
  [[nodiscard]] bool medium_down() const noexcept { return medium_down_.load(std::memory_order_relaxed); }

  struct Stats {
    std::uint64_t frames;             ///< valid frames received and forwarded
    std::uint64_t rejected;           ///< malformed messages discarded
    std::uint64_t dropped;            ///< per-client deliveries lost to full socket buffers
    std::uint64_t clients_connected;  ///< connections accepted since start
    std::uint64_t clients_now;        ///< connections currently open
    std::uint64_t bits;               ///< wire bits of the frames (frame_bits())
    std::int64_t busy_ns;             ///< [ns] wire time of the frames at the bit rate
    std::int64_t span_ns;             ///< [ns] first frame's start to last frame's end
    double average_load;              ///< busy_ns / span_ns [fraction]; 0 before any frame
    double peak_load;                 ///< highest load of one load window [fraction]
    std::int64_t max_wait_ns;         ///< [ns] longest a frame waited for the wire
                                      ///< (accounting only: the wait a real wire would impose)
    std::uint64_t lost_medium_down;   ///< frames lost while the medium was down
  };
  [[nodiscard]] Stats stats() const noexcept;
  /// Frames forwarded per 11-bit identifier (extended frames not counted here): a bus
  /// analyser's view, for comparing traffic with another capture. Read after run() returned.
  [[nodiscard]] const std::array<std::uint64_t, 2048>& frames_by_id() const noexcept { return frames_by_id_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const SimBusOptions& options() const noexcept { return options_; }

 private:
  struct Pending {
    can_frame frame{};
    std::int64_t arrival_ns = 0;  // [ns] CLOCK_MONOTONIC
    std::uint64_t seq = 0;        // arrival order on the bus
  };
  struct Client {
    UniqueFd fd;
    std::uint64_t number = 0;   // for log messages; identifies the sender of a frame
    std::uint32_t dropped = 0;  // cumulative, sent along in wire::Message::rx_dropped
    bool dead = false;
    bool paused = false;        // transmit FIFO full: not read until a frame leaves
    std::vector<Pending> fifo;  // ring of options_.tx_queue_frames (wire timing only)
    std::size_t fifo_head = 0;
    std::size_t fifo_count = 0;
  };
  struct OnWire {
    can_frame frame{};
    std::uint64_t sender = 0;  // client number
    std::int64_t end_ns = 0;   // [ns] CLOCK_MONOTONIC, when its last bit has passed
  };

  void accept_clients() noexcept;
  void service_client(std::size_t index, std::uint32_t events) noexcept;
  void handle_message(std::size_t index, std::span<const std::uint8_t> bytes) noexcept;
  void reject(std::size_t index, std::string_view why) noexcept;
  void sweep_dead_clients() noexcept;
  void forward(const can_frame& frame, std::uint64_t sender, std::int64_t t_ns) noexcept;
  void account(const can_frame& frame, std::int64_t start_ns, std::int64_t wait_ns) noexcept;
  void advance_wire() noexcept;
  bool start_next_frame(std::int64_t now_ns) noexcept;
  void set_reading(Client& c, bool on) noexcept;

  std::string name_;
  SimBusOptions options_;
  UniqueFd listener_;
  UniqueFd epoll_;
  UniqueFd wire_timer_;  // timerfd for the end of the frame on the wire (wire timing)
  BusLoadMeter load_;
  std::int64_t wire_free_ns_ = 0;  // [ns] CLOCK_MONOTONIC, end of the last frame on the wire
  std::optional<OnWire> on_wire_;
  std::uint64_t next_seq_ = 0;
  std::vector<Client> clients_;
  std::uint64_t next_client_number_ = 1;
  std::atomic<std::uint64_t> frames_{0};
  std::array<std::uint64_t, 2048> frames_by_id_{};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> clients_connected_{0};
  std::atomic<std::uint64_t> clients_now_{0};
  std::atomic<std::uint64_t> bits_{0};
  std::atomic<std::int64_t> busy_ns_{0};
  std::atomic<std::int64_t> span_ns_{0};
  std::atomic<double> peak_load_{0.0};
  std::atomic<std::int64_t> max_wait_ns_{0};
  std::int64_t reject_log_after_ns_ = 0;  // throttling of fault logs [ns, CLOCK_MONOTONIC]
  std::int64_t drop_log_after_ns_ = 0;
  std::uint64_t rejects_unlogged_ = 0;
  std::uint64_t drops_unlogged_ = 0;
  std::atomic<bool> medium_down_{false};
  std::atomic<std::uint64_t> lost_medium_down_{0};
};

/// A client of a SimBusServer; see Channel for the contract. rx_dropped in stats() is the
/// server's count of frames dropped for this client, as of the last frame received.
class SimChannel final : public Channel {
 public:
  /// Connects to bus `bus`. Throws std::invalid_argument for an invalid name,
  /// std::runtime_error if the bus is not running, std::system_error for other OS failures.
  explicit SimChannel(std::string bus);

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
  std::vector<can_filter> filters_{can_filter{0, 0}};
  can_err_mask_t err_mask_ = 0;
  std::atomic<bool> closed_{false};
  std::atomic<std::uint64_t> tx_frames_{0};
  std::atomic<std::uint64_t> rx_frames_{0};
  std::atomic<std::uint64_t> tx_errors_{0};
  std::atomic<std::uint64_t> rx_errors_{0};
  std::atomic<std::uint64_t> rx_dropped_{0};
};

}  // namespace hil::can
