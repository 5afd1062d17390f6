#pragma once
/// @file pdo.hpp
/// Process data objects (CiA 301 §7.2.2, §7.5.2.35-38): RPDO/TPDO communication parameters
/// (0x1400+n / 0x1800+n) and mapping parameters (0x1600+n / 0x1A00+n), their validation when
/// written, and the run-time behaviour.
///
/// Communication parameter sub-indices:
///   1 COB-ID (bit 31 = PDO not valid; bit 30 on TPDOs = no RTR; bit 29 = 29-bit id, refused),
///     default 0x200/0x300/0x400/0x500 + id (RPDO1..4), 0x180/0x280/0x380/0x480 + id (TPDO1..4)
///   2 transmission type: 0 synchronous acyclic, 1..240 every n-th SYNC, 254/255 event-driven
///     (241..251 reserved; 252/253 RTR-only are not supported: value_range)
///   3 inhibit time [100 us] (TPDO; changeable only while the PDO is not valid)
///   5 event timer [ms] (TPDO: send at least this often when event-driven; RPDO: deadline,
///     EMCY 0x8250 when no RPDO arrived within it)
///   6 SYNC start value (TPDO, synchronous, with SYNC counter: first transmission at the SYNC
///     carrying this counter value)
/// Mapping entries: (index << 16) | (sub-index << 8) | length in bits, sub-index 0 = count.
/// Granularity 8: entries are whole objects of 8/16/32 bits; RPDOs may map dummy entries
/// 0x0002..0x0007 (INTEGER8..UNSIGNED32) to skip bytes.
///
/// CiA 301 mapping procedure and the abort codes of each step:
///   1. set bit 31 of the COB-ID (PDO not valid)
///   2. write 0 to mapping sub-index 0          (PDO still valid: device_state)
///   3. write the entries 1..n                  (PDO valid: device_state; count != 0:
///                                               unsupported_access; missing object: no_object
///                                               / no_sub; not mappable, wrong direction or
///                                               length != object size: not_mappable)
///   4. write n to sub-index 0                  (n > 8: value_range; entries re-checked as in 3;
///                                               more than 64 bits: pdo_length)
///   5. clear bit 31 of the COB-ID              (restricted COB-ID or change of a valid one:
///                                               value_range)
///
/// Run time (only while the node is operational; the node gates the calls):
///  - RPDO received: synchronous types are buffered and applied to the dictionary at the next
///    SYNC (apply_sync()); event-driven types are applied at once. A frame shorter than its
///    mapping is dropped (EMCY 0x8210); a longer one is applied and reported (EMCY 0x8220).
///  - TPDO: synchronous types are sampled and sent from on_sync(); event-driven ones on
///    request() or when their event timer expires, never closer together than the inhibit time.
/// Errors go to a PdoListener as EMCY error codes for the node to raise.
///
/// Real-time note: on_frame(), apply_sync(), on_sync(), request(), on_tick() and the write hooks
/// do not allocate or block. The constructor (configure time) throws std::invalid_argument,
/// naming the object, when a default mapping or communication parameter is invalid.

#include <linux/can.h>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "bus/canopen/object_dictionary.hpp"
#include "bus/canopen/queue.hpp"
#include "bus/canopen/types.hpp"

namespace hil::canopen {

enum class PdoDirection : uint8_t { receive, transmit };

inline constexpr std::size_t kMaxPdoEntries = 8;  ///< mapping entries per PDO (granularity 8)

[[nodiscard]] constexpr uint32_t pdo_mapping_entry(uint16_t index, uint8_t sub,
                                                   uint8_t bits) noexcept {
  return (static_cast<uint32_t>(index) << 16) | (static_cast<uint32_t>(sub) << 8) | bits;
}

/// Checks one mapping entry against `od` (see step 3 above). Entry 0 is accepted (unused).
[[nodiscard]] AbortCode check_mapping_entry(const ObjectDictionary& od, uint32_t entry,
                                            PdoDirection dir) noexcept;

/// True when an 11-bit COB-ID may carry a PDO: not one of the CiA 301 restricted identifiers
/// (0x000, 0x001-0x07F, 0x101-0x180, 0x581-0x5FF, 0x601-0x67F, 0x6E0-0x6FF, 0x701-0x7FF).
[[nodiscard]] bool pdo_cob_id_allowed(uint32_t id11) noexcept;

/// Receives PDO errors and writes from the PDO service (the node raises EMCYs from them).
class PdoListener {
 public:
  virtual ~PdoListener() = default;
  /// RPDO `n` (1-based) was written to the dictionary; exact_length: the frame had exactly the
  /// mapped length (the node clears its PDO error EMCYs on such a frame).
  virtual void on_rpdo_applied(unsigned n, bool exact_length, int64_t now_ns) noexcept = 0;
  /// A PDO error: `emcy_code` is emcy::kPdoLength, kPdoLengthExceeded or kRpdoTimeout.
  virtual void on_pdo_error(uint16_t emcy_code, unsigned n, int64_t now_ns) noexcept = 0;

 protected:
  PdoListener() = default;
  PdoListener(const PdoListener&) = default;
  PdoListener& operator=(const PdoListener&) = default;
};

struct PdoCounters {
  uint64_t rpdo_received = 0;
  uint64_t rpdo_applied = 0;
  uint64_t rpdo_short = 0;         ///< dropped: shorter than the mapping
  uint64_t rpdo_long = 0;          ///< applied, but longer than the mapping
  uint64_t rpdo_write_errors = 0;  ///< a mapped value refused by the dictionary (limits, hook)
  uint64_t rpdo_timeouts = 0;
  uint64_t tpdo_sent = 0;
  uint64_t tpdo_inhibited = 0;  ///< requests deferred by the inhibit time
};

class PdoService {
 public:
  /// Discovers the PDOs in `od` (0x1400..0x15FF with 0x1600.., 0x1800..0x19FF with 0x1A00..),
  /// validates their defaults and installs write hooks on them. `listener` may be null.
  PdoService(ObjectDictionary& od, PdoListener* listener);
  PdoService(const PdoService&) = delete;
  PdoService& operator=(const PdoService&) = delete;

  /// After a communication reset restored defaults: re-reads the mappings and forgets buffered
  /// data and timers. Returns false when the restored defaults are inconsistent (should not
  /// happen: they were checked at construction).
  bool reset() noexcept;
  /// Entering operational at `now_ns`: starts SYNC counting and event / deadline timers.
  void start(int64_t now_ns) noexcept;

  /// Handles a frame on a valid RPDO's COB-ID (ignored otherwise).
  [[nodiscard]] RxResult on_frame(const can_frame& f, int64_t now_ns) noexcept;
  /// At a SYNC: applies the buffered synchronous RPDOs.
  void apply_sync(int64_t now_ns) noexcept;
  /// At a SYNC with `counter` (0 = none): samples and sends the synchronous TPDOs that are due.
  void on_sync(uint8_t counter, int64_t now_ns, FrameQueue& out) noexcept;
  /// Application event for TPDO `n` (1-based): event-driven types send now (or when the inhibit
  /// time has passed), type 0 sends at the next SYNC. False for an unknown or invalid TPDO or a
  /// cyclic synchronous type.
  [[nodiscard]] bool request(unsigned n, int64_t now_ns, FrameQueue& out) noexcept;
  /// Event timers, inhibited requests, RPDO deadlines.
  void on_tick(int64_t now_ns, FrameQueue& out) noexcept;

  [[nodiscard]] std::size_t rpdo_count() const noexcept { return rpdos_.size(); }
  [[nodiscard]] std::size_t tpdo_count() const noexcept { return tpdos_.size(); }
  [[nodiscard]] const PdoCounters& counters() const noexcept { return counters_; }
  /// Current payload length [bytes] of RPDO/TPDO n's mapping (0 for an unknown PDO).
  [[nodiscard]] std::size_t mapped_bytes(PdoDirection dir, unsigned n) const noexcept;

 private:
  struct Mapping {
    std::array<const SubObject*, kMaxPdoEntries> sub{};  // nullptr = dummy entry
    std::array<uint8_t, kMaxPdoEntries> bytes{};
    std::size_t count = 0;
    std::size_t total = 0;  // bytes
  };
  struct Pdo {
    unsigned number = 0;  // 1-based
    uint16_t comm_index = 0;
    uint16_t map_index = 0;
    const SubObject* cob_id = nullptr;
    const SubObject* type = nullptr;
    const SubObject* inhibit = nullptr;  // TPDO only
    const SubObject* event = nullptr;
    const SubObject* sync_start = nullptr;
    Mapping map;
    // run-time state
    bool pending = false;  // RPDO: sync data buffered; TPDO: event requested
    std::array<uint8_t, 8> data{};
    uint8_t dlc = 0;
    bool exact = true;  // RPDO: the buffered frame had exactly the mapped length
    unsigned sync_count = 0;
    bool sync_started = false;
    bool sent_once = false;
    int64_t last_ns = 0;  // RPDO: last receipt; TPDO: last transmission
    bool rx_seen = false;
    bool timed_out = false;
  };

  void discover(PdoDirection dir);
  [[nodiscard]] AbortCode resolve(Pdo& p, PdoDirection dir, std::size_t count) noexcept;
  [[nodiscard]] AbortCode comm_hook(Pdo& p, PdoDirection dir, const WriteRequest& r) noexcept;
  [[nodiscard]] AbortCode map_hook(Pdo& p, PdoDirection dir, const WriteRequest& r) noexcept;
  void apply(Pdo& p, int64_t now_ns) noexcept;
  void transmit(Pdo& p, int64_t now_ns, FrameQueue& out) noexcept;
  [[nodiscard]] static bool valid(const Pdo& p) noexcept;

  ObjectDictionary& od_;
  PdoListener* listener_;
  std::vector<Pdo> rpdos_;
  std::vector<Pdo> tpdos_;
  PdoCounters counters_;
};

}  // namespace hil::canopen
