#pragma once
/// @file emcy.hpp
/// Emergency object (CiA 301 §7.2.7): producer with error register (0x1001), pre-defined error
/// field (0x1003), COB-ID EMCY (0x1014) and inhibit time (0x1015); consumer-side decode.
///
///   EMCY  COB-ID 0x080 + id (default), dlc 8:
///         [error code u16 LE, error register u8 (0x1001), 5 manufacturer-specific bytes]
///
/// Producer semantics:
///  - raise(code, bits): the error becomes active; 0x1001 = OR of the active errors' register
///    bits plus bit 0 (generic) while any error is active; 0x1003 gets the code at sub-index 1
///    (older entries move up, the oldest falls off; sub-index 0 = number of entries); an EMCY
///    frame is queued.
///  - clear(code): the error is no longer active; 0x1001 is recomputed and an "error reset"
///    EMCY (code 0x0000, the new register) is queued.
///  - Writing 0 to 0x1003 sub-index 0 by SDO clears the history; any other value is refused with
///    value_range (CiA 301 §7.5.2.5).
///  - 0x1014 bit 31 set: no EMCY frames (the history is still kept). 0x1015 [100 us]: frames
///    closer together than the inhibit time wait in a small fixed queue for on_tick().
///  - The node passes `allowed` = false while its NMT state forbids EMCY (stopped): the history
///    and register are updated, no frame is sent (and none is deferred).
///
/// Real-time note: raise(), clear(), on_tick() do not allocate or block. The constructor
/// (configure time) installs the write hook on 0x1003.

#include <linux/can.h>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "bus/canopen/object_dictionary.hpp"
#include "bus/canopen/queue.hpp"
#include "bus/canopen/types.hpp"

namespace hil::canopen {

/// Error codes (CiA 301 Table 21) used by the stack and the emulated devices.
namespace emcy {
inline constexpr uint16_t kNoError = 0x0000;  ///< error reset / no error
inline constexpr uint16_t kGeneric = 0x1000;
inline constexpr uint16_t kCurrent = 0x2000;
inline constexpr uint16_t kVoltage = 0x3000;
inline constexpr uint16_t kTemperature = 0x4000;
inline constexpr uint16_t kDeviceHardware = 0x5000;
inline constexpr uint16_t kDeviceSoftware = 0x6000;
inline constexpr uint16_t kAdditionalModules = 0x7000;
inline constexpr uint16_t kMonitoring = 0x8000;
inline constexpr uint16_t kCanOverrun = 0x8110;
inline constexpr uint16_t kCanErrorPassive = 0x8120;
inline constexpr uint16_t kHeartbeat = 0x8130;  ///< life guard / heartbeat consumer timeout
inline constexpr uint16_t kBusOffRecovered = 0x8140;
inline constexpr uint16_t kPdoLength = 0x8210;          ///< PDO not processed: too short
inline constexpr uint16_t kPdoLengthExceeded = 0x8220;  ///< PDO longer than its mapping
inline constexpr uint16_t kSyncLength = 0x8240;         ///< unexpected SYNC data length
inline constexpr uint16_t kRpdoTimeout = 0x8250;
inline constexpr uint16_t kExternal = 0x9000;
inline constexpr uint16_t kDeviceSpecific = 0xFF00;

/// Error register (0x1001) bits.
inline constexpr uint8_t kRegGeneric = 0x01;
inline constexpr uint8_t kRegCurrent = 0x02;
inline constexpr uint8_t kRegVoltage = 0x04;
inline constexpr uint8_t kRegTemperature = 0x08;
inline constexpr uint8_t kRegCommunication = 0x10;
inline constexpr uint8_t kRegDeviceProfile = 0x20;
inline constexpr uint8_t kRegManufacturer = 0x80;
}  // namespace emcy

/// A decoded emergency message.
struct EmcyMessage {
  uint8_t node_id = 0;
  uint16_t error_code = 0;
  uint8_t error_register = 0;
  std::array<uint8_t, 5> manufacturer{};
};

/// The EMCY frame on `cob_id` (11 bits).
[[nodiscard]] can_frame encode_emcy(uint32_t cob_id, uint16_t error_code, uint8_t error_register,
                                    std::span<const uint8_t, 5> manufacturer) noexcept;
/// Decodes an EMCY in the pre-defined range 0x081..0x0FF (node id = COB-ID - 0x80); nullopt for
/// another COB-ID, dlc != 8, RTR/extended frames.
[[nodiscard]] std::optional<EmcyMessage> decode_emcy(const can_frame& f) noexcept;

class EmcyProducer {
 public:
  /// Uses 0x1001 (required), 0x1003, 0x1014, 0x1015 of `od` when present; room for
  /// `max_active` simultaneously active errors and `max_deferred` inhibited frames.
  /// Throws std::invalid_argument when 0x1001 is missing or 0x1003 is not an UNSIGNED32 array.
  EmcyProducer(ObjectDictionary& od, uint8_t node_id, std::size_t max_active = 16,
               std::size_t max_deferred = 8);
  EmcyProducer(const EmcyProducer&) = delete;
  EmcyProducer& operator=(const EmcyProducer&) = delete;

  /// Raises `code` with register `bits` and manufacturer bytes `mfr` (at most 5, zero-padded).
  /// Raising an already active code only re-sends the EMCY. Returns false when the active list
  /// is full (the EMCY and history entry are still produced).
  bool raise(uint16_t code, uint8_t bits, std::span<const uint8_t> mfr, int64_t now_ns,
             bool allowed, FrameQueue& out) noexcept;

  /// Clears active error `code` and sends the error reset EMCY. False when it was not active.
  bool clear(uint16_t code, int64_t now_ns, bool allowed, FrameQueue& out) noexcept;

  /// Sends deferred (inhibited) EMCYs whose time has come.
  void on_tick(int64_t now_ns, bool allowed, FrameQueue& out) noexcept;

  /// Forgets active errors and deferred frames, writes 0x1001 = 0 (NMT reset node).
  void reset() noexcept;
  /// Rewrites 0x1001 from the active errors (after a communication reset restored defaults).
  void refresh_register() noexcept;

  [[nodiscard]] uint8_t error_register() const noexcept { return register_; }
  [[nodiscard]] bool active(uint16_t code) const noexcept;
  [[nodiscard]] std::size_t active_count() const noexcept { return n_active_; }
  [[nodiscard]] uint64_t sent() const noexcept { return sent_; }

 private:
  struct Active {
    uint16_t code;
    uint8_t bits;
  };
  struct Deferred {
    uint16_t code;
    uint8_t reg;
    std::array<uint8_t, 5> mfr;
  };
  void send(uint16_t code, uint8_t reg, std::span<const uint8_t, 5> mfr, int64_t now_ns,
            bool allowed, FrameQueue& out) noexcept;
  void push_history(uint16_t code) noexcept;
  void recompute() noexcept;
  [[nodiscard]] uint32_t cob_id() const noexcept;

  ObjectDictionary& od_;
  uint8_t node_id_;
  const SubObject* cob_id_sub_ = nullptr;   // 0x1014
  const SubObject* inhibit_sub_ = nullptr;  // 0x1015
  std::size_t history_len_ = 0;             // sub-indices 1..n of 0x1003
  std::vector<Active> active_;
  std::size_t n_active_ = 0;
  FixedQueue<Deferred> deferred_;
  uint8_t register_ = 0;
  bool any_sent_ = false;
  int64_t last_sent_ns_ = 0;
  uint64_t sent_ = 0;
};

}  // namespace hil::canopen
