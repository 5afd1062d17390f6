#pragma once
// Time a classic CAN frame occupies the wire, arbitration priority, and a bus-load accumulator.
// Shared by the userspace bus (which models the wire, see sim_bus.hpp) and anything that
// observes frames on a SocketCAN interface (the frames it receives, at the bus's bit rate).
//
// Frame length: worst-case bit stuffing after K. Tindell's analysis as revised by Davis et al.,
// "Controller Area Network (CAN) schedulability analysis: Refuted, revisited and revised",
// Real-Time Systems 35 (2007), eq. (3); the same figures as can-utils' CFL_WORSTCASE
// (canframelen.h, used by canbusload by default). With n payload bytes:
//   11-bit identifier:  8n + 47 + floor((34 + 8n - 1) / 4)  =  55 + 10n  bits
//   29-bit identifier:  8n + 67 + floor((54 + 8n - 1) / 4)  =  80 + 10n  bits
// 47 / 67 are the frame's fixed fields including the 3-bit intermission (so back-to-back frames
// add up to wire time); 34 + 8n / 54 + 8n are the bits exposed to stuffing (SOF to CRC).
// A remote frame (CAN_RTR_FLAG) carries no data field: n = 0 whatever its dlc. Error frames
// (CAN_ERR_FLAG) are the kernel's status reports, not frames on the wire: 0 bits.
//
// Real-time note: everything here is constexpr or noexcept, allocation-free and non-blocking.

#include <linux/can.h>

#include <cstddef>
#include <cstdint>

namespace hil::can {

/// Default bit rate of the testbed's CAN bus [bit/s].
inline constexpr std::uint32_t kDefaultBitrate = 1'000'000;

/// Wire bits of a classic data frame with `dlc` payload bytes (dlc > 8 counts as 8), worst-case
/// stuffing, intermission included. See the formula above.
[[nodiscard]] constexpr std::uint32_t frame_bits(bool extended_id, std::size_t dlc) noexcept {
  const std::uint32_t n = dlc > 8 ? 8u : static_cast<std::uint32_t>(dlc);
  return extended_id ? 8 * n + 67 + (54 + 8 * n - 1) / 4 : 8 * n + 47 + (34 + 8 * n - 1) / 4;
}

/// Wire bits of `f`: data frames as above, remote frames with n = 0, error frames 0.
[[nodiscard]] constexpr std::uint32_t frame_bits(const can_frame& f) noexcept {
  if ((f.can_id & CAN_ERR_FLAG) != 0) return 0;
  const bool remote = (f.can_id & CAN_RTR_FLAG) != 0;
  return frame_bits((f.can_id & CAN_EFF_FLAG) != 0, remote ? 0 : f.can_dlc);
}

/// Wire time [ns] of `bits` at `bitrate_bps` [bit/s] (> 0), rounded up to whole ns.
[[nodiscard]] constexpr std::int64_t bits_time_ns(std::uint64_t bits,
                                                  std::uint32_t bitrate_bps) noexcept {
  return static_cast<std::int64_t>((bits * 1'000'000'000ULL + bitrate_bps - 1) / bitrate_bps);
}

/// Wire time [ns] of `f` at `bitrate_bps` [bit/s] (> 0). 135 us for an 8-byte 11-bit frame at
/// 1 Mbit/s.
[[nodiscard]] constexpr std::int64_t frame_time_ns(const can_frame& f,
                                                   std::uint32_t bitrate_bps) noexcept {
  return bits_time_ns(frame_bits(f), bitrate_bps);
}

/// Arbitration priority of `f`: of two frames that start together, the one with the smaller
/// key wins the bus. The key is the arbitration field in transmission order, dominant = 0:
///   11-bit: ID[10:0] RTR IDE(0)                         (then zero)
///   29-bit: ID[28:18] SRR(1) IDE(1) ID[17:0] RTR
/// so a lower identifier wins, a data frame beats a remote frame of the same identifier, and a
/// standard frame beats an extended one with the same 11 leading identifier bits.
[[nodiscard]] constexpr std::uint32_t arbitration_key(const can_frame& f) noexcept {
  const std::uint32_t rtr = (f.can_id & CAN_RTR_FLAG) != 0 ? 1u : 0u;
  if ((f.can_id & CAN_EFF_FLAG) == 0) {
    return ((f.can_id & CAN_SFF_MASK) << 21) | (rtr << 20);
  }
  const std::uint32_t id = f.can_id & CAN_EFF_MASK;
  return ((id >> 18) << 21) | (1u << 20) | (1u << 19) | ((id & 0x3FFFFu) << 1) | rtr;
}

/// Accumulates the wire time of frames seen on one bus and reports the load:
///   average load = busy time / elapsed time, over the whole run (from the first frame's start
///                  to the last frame's end, or over an elapsed time the caller gives);
///   window load  = the same over consecutive windows of `window_ns`, of which the highest is
///                  kept (a frame counts in the window its start time falls in).
/// Times are whatever clock the caller uses (ns), non-decreasing from call to call.
/// Not thread-safe; plain value type.
class BusLoadMeter {
 public:
  /// bitrate_bps [bit/s] > 0; window_ns [ns] > 0 (default 100 ms).
  explicit constexpr BusLoadMeter(std::uint32_t bitrate_bps = kDefaultBitrate,
                                  std::int64_t window_ns = 100'000'000) noexcept
      : bitrate_bps_(bitrate_bps == 0 ? kDefaultBitrate : bitrate_bps),
        window_ns_(window_ns > 0 ? window_ns : 100'000'000) {}

  /// Counts `f`, which started on the wire at `start_ns` [ns]. Returns its wire time [ns].
  constexpr std::int64_t add(const can_frame& f, std::int64_t start_ns) noexcept {
    const std::uint32_t bits = frame_bits(f);
    if (bits == 0) return 0;
    const std::int64_t dt = bits_time_ns(bits, bitrate_bps_);
    if (frames_ == 0) {
      first_start_ns_ = start_ns;
      last_end_ns_ = start_ns;
      window_start_ns_ = start_ns;
    }
    if (start_ns >= window_start_ns_ + window_ns_) {
      close_window();
      // Skip empty windows; the next one starts on the grid laid from the first frame.
      window_start_ns_ += (start_ns - window_start_ns_) / window_ns_ * window_ns_;
    }
    ++frames_;
    bits_ += bits;
    busy_ns_ += dt;
    window_busy_ns_ += dt;
    if (start_ns + dt > last_end_ns_) last_end_ns_ = start_ns + dt;
    return dt;
  }

  [[nodiscard]] constexpr std::uint64_t frames() const noexcept { return frames_; }
  [[nodiscard]] constexpr std::uint64_t bits() const noexcept { return bits_; }
  /// [ns] total wire time of the frames counted.
  [[nodiscard]] constexpr std::int64_t busy_ns() const noexcept { return busy_ns_; }
  [[nodiscard]] constexpr std::uint32_t bitrate() const noexcept { return bitrate_bps_; }

  /// [ns] from the first frame's start to the last frame's end; 0 before the first frame.
  [[nodiscard]] constexpr std::int64_t span_ns() const noexcept {
    return frames_ == 0 ? 0 : last_end_ns_ - first_start_ns_;
  }

  /// Average load over the span [fraction, 1 = 100 %]; 0 before the first frame.
  [[nodiscard]] constexpr double average_load() const noexcept { return load_over(span_ns()); }

  /// busy time / elapsed_ns [fraction]; 0 for elapsed_ns <= 0. May exceed 1 when the frames
  /// counted could not have fitted on a real wire in that time.
  [[nodiscard]] constexpr double load_over(std::int64_t elapsed_ns) const noexcept {
    return elapsed_ns <= 0 ? 0.0 : static_cast<double>(busy_ns_) / static_cast<double>(elapsed_ns);
  }

  /// Highest load of a completed window, or of the current one if higher [fraction].
  [[nodiscard]] constexpr double peak_window_load() const noexcept {
    const std::int64_t peak =
        window_busy_ns_ > peak_window_busy_ns_ ? window_busy_ns_ : peak_window_busy_ns_;
    return static_cast<double>(peak) / static_cast<double>(window_ns_);
  }

 private:
  constexpr void close_window() noexcept {
    if (window_busy_ns_ > peak_window_busy_ns_) peak_window_busy_ns_ = window_busy_ns_;
    window_busy_ns_ = 0;
  }

  std::uint32_t bitrate_bps_;
  std::int64_t window_ns_;
  std::uint64_t frames_ = 0;
  std::uint64_t bits_ = 0;
  std::int64_t busy_ns_ = 0;
  std::int64_t first_start_ns_ = 0;
  std::int64_t last_end_ns_ = 0;
  std::int64_t window_start_ns_ = 0;
  std::int64_t window_busy_ns_ = 0;
  std::int64_t peak_window_busy_ns_ = 0;
};

}  // namespace hil::can
