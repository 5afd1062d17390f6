#pragma once
/// @file types.hpp
/// Vocabulary of the CANopen (CiA 301) stack: data types, access types, object types, NMT states
/// and commands, SDO abort codes, the pre-defined connection set's COB-IDs, and the result of
/// pushing a frame into a service.
///
/// Frames are Linux `struct can_frame` (classic CAN, 11-bit identifiers; the stack neither sends
/// nor accepts RTR, extended or error frames). Time is always an argument: int64 nanoseconds of
/// whatever clock the caller runs on (monotonic or simulation time).
///
/// Real-time note: everything here is constexpr or a lookup into static tables; no allocation.

#include <linux/can.h>

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace hil::canopen {

// --- Object dictionary vocabulary (CiA 301 §7.4.7 data types, §7.4.3 object codes) -----------

/// Data types by their CiA 301 index (the value an EDS writes in DataType=).
enum class DataType : uint16_t {
  boolean = 0x0001,
  integer8 = 0x0002,
  integer16 = 0x0003,
  integer32 = 0x0004,
  unsigned8 = 0x0005,
  unsigned16 = 0x0006,
  unsigned32 = 0x0007,
  real32 = 0x0008,
  visible_string = 0x0009,
  octet_string = 0x000A,
  domain = 0x000F,
};

/// Object codes (EDS ObjectType=).
enum class ObjectType : uint8_t {
  domain = 0x02,
  var = 0x07,
  array = 0x08,
  record = 0x09,
};

/// Access types (EDS AccessType=). rwr / rww are rw objects meant for TPDOs / RPDOs.
enum class Access : uint8_t { ro, wo, rw, rwr, rww, constant };

/// True for the access types an SDO upload may read (all but wo).
[[nodiscard]] constexpr bool readable(Access a) noexcept { return a != Access::wo; }
/// True for the access types an SDO download may write (wo, rw, rwr, rww).
[[nodiscard]] constexpr bool writable(Access a) noexcept {
  return a == Access::wo || a == Access::rw || a == Access::rwr || a == Access::rww;
}

/// Size in bytes of a fixed-size type; 0 for the variable-size ones (strings, domain).
[[nodiscard]] constexpr std::size_t type_size(DataType t) noexcept {
  switch (t) {
    case DataType::boolean:
    case DataType::integer8:
    case DataType::unsigned8:
      return 1;
    case DataType::integer16:
    case DataType::unsigned16:
      return 2;
    case DataType::integer32:
    case DataType::unsigned32:
    case DataType::real32:
      return 4;
    case DataType::visible_string:
    case DataType::octet_string:
    case DataType::domain:
      return 0;
  }
  return 0;
}
[[nodiscard]] constexpr bool is_numeric(DataType t) noexcept { return type_size(t) != 0; }
[[nodiscard]] constexpr bool is_signed(DataType t) noexcept {
  return t == DataType::integer8 || t == DataType::integer16 || t == DataType::integer32;
}

/// The DataType for a CiA 301 type index, false when the stack does not support it.
[[nodiscard]] bool data_type_from_index(uint16_t index, DataType& out) noexcept;
/// "UNSIGNED32", "VISIBLE_STRING", ...
[[nodiscard]] std::string_view data_type_name(DataType t) noexcept;
/// "ro", "wo", "rw", "rwr", "rww", "const".
[[nodiscard]] std::string_view access_name(Access a) noexcept;

// --- NMT (CiA 301 §7.3.2) ---------------------------------------------------------------------

/// NMT states, valued as in the heartbeat / boot-up message.
enum class NmtState : uint8_t {
  initialising = 0x00,  ///< also the boot-up message's state byte
  stopped = 0x04,
  operational = 0x05,
  pre_operational = 0x7F,
};
[[nodiscard]] std::string_view nmt_state_name(NmtState s) noexcept;

/// NMT command specifiers (byte 0 of the NMT frame).
enum class NmtCommand : uint8_t {
  start = 0x01,
  stop = 0x02,
  enter_pre_operational = 0x80,
  reset_node = 0x81,
  reset_communication = 0x82,
};

// --- SDO abort codes (CiA 301 §7.2.4.3.17) ----------------------------------------------------

enum class AbortCode : uint32_t {
  none = 0,
  toggle_bit = 0x05030000,          ///< toggle bit not alternated
  timeout = 0x05040000,             ///< SDO protocol timed out
  invalid_command = 0x05040001,     ///< client/server command specifier not valid or unknown
  unsupported_access = 0x06010000,  ///< unsupported access to an object
  write_only = 0x06010001,          ///< attempt to read a write-only object
  read_only = 0x06010002,           ///< attempt to write a read-only object
  no_object = 0x06020000,           ///< object does not exist in the object dictionary
  not_mappable = 0x06040041,        ///< object cannot be mapped to the PDO
  pdo_length = 0x06040042,          ///< number and length of mapped objects would exceed PDO length
  length_mismatch = 0x06070010,     ///< data type does not match, length does not match
  length_too_high = 0x06070012,     ///< data type does not match, length too high
  length_too_low = 0x06070013,      ///< data type does not match, length too low
  no_sub = 0x06090011,              ///< sub-index does not exist
  value_range = 0x06090030,         ///< invalid value for parameter / value range exceeded
  general = 0x08000000,             ///< general error
  cannot_transfer = 0x08000020,     ///< data cannot be transferred or stored to the application
  local_control = 0x08000021,       ///< ... because of local control
  device_state = 0x08000022,        ///< ... because of the present device state
};
/// CiA 301 text of an abort code ("toggle bit not alternated", ...), "unknown abort code" else.
[[nodiscard]] std::string_view abort_text(AbortCode c) noexcept;

// --- Pre-defined connection set (CiA 301 §7.3.3) ----------------------------------------------

inline constexpr uint32_t kNmtCobId = 0x000;
inline constexpr uint32_t kSyncCobIdDefault = 0x080;
inline constexpr uint32_t kEmcyBase = 0x080;
inline constexpr uint32_t kTpdoBase[4] = {0x180, 0x280, 0x380, 0x480};
inline constexpr uint32_t kRpdoBase[4] = {0x200, 0x300, 0x400, 0x500};
inline constexpr uint32_t kSdoTxBase = 0x580;  ///< server -> client
inline constexpr uint32_t kSdoRxBase = 0x600;  ///< client -> server
inline constexpr uint32_t kHeartbeatBase = 0x700;

/// COB-ID bit 31: the object (PDO, EMCY, SYNC consumer...) does not exist / is not valid.
inline constexpr uint32_t kCobIdInvalid = 0x80000000u;
/// COB-ID bit 30: for SYNC (0x1005) "this device generates SYNC"; for TPDOs "no RTR allowed".
inline constexpr uint32_t kCobIdBit30 = 0x40000000u;
/// COB-ID bit 29: 29-bit identifier (not supported by this stack).
inline constexpr uint32_t kCobIdFrame = 0x20000000u;

/// Node ids 1..127 are valid (0 addresses all nodes in an NMT command).
[[nodiscard]] constexpr bool valid_node_id(uint8_t id) noexcept { return id >= 1 && id <= 127; }

// --- Frame handling ---------------------------------------------------------------------------

/// What a service did with a frame pushed into it.
enum class RxResult : uint8_t {
  ignored,   ///< not addressed to this service (or not allowed in the present NMT state)
  handled,   ///< processed
  rejected,  ///< addressed to this service but malformed; dropped and counted
};

/// A zeroed classic frame with the given 11-bit identifier and dlc.
[[nodiscard]] constexpr can_frame make_frame(uint32_t id, uint8_t dlc) noexcept {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = dlc;
  return f;
}
/// True for an 11-bit data frame (no EFF, RTR or ERR flag) with dlc <= 8.
[[nodiscard]] constexpr bool is_plain_frame(const can_frame& f) noexcept {
  return (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) == 0 && f.can_dlc <= 8;
}

inline constexpr int64_t kNsPerMs = 1'000'000;
inline constexpr int64_t kNsPerUs = 1'000;

}  // namespace hil::canopen
