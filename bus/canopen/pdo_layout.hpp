#pragma once
/// @file pdo_layout.hpp
/// The PDO layout of a *remote* device, as its EDS defines it: for the master side (the CAN
/// gateway), which frame carries which object at which byte. A device's RPDOs are the frames
/// the master sends, its TPDOs the frames the master receives. Read from the EDS default values
/// of 0x1400..0x15FF / 0x1600..0x17FF (RPDO communication / mapping) and 0x1800..0x19FF /
/// 0x1A00..0x1BFF (TPDO), with $NODEID resolved: mapping entry = index << 16 | sub << 8 | bits.
///
/// encode_entry / decode_entry convert one mapped value between its raw integer (or REAL32) in
/// the object's units and its little-endian bytes in the frame. Encoding rounds to nearest and
/// saturates at the type's range (counted by the caller through the returned flag).
///
/// Errors (configure time): PdoLayoutError naming the EDS file and object, for a mapping entry
/// naming an object the EDS lacks, a length that is not the object's size, more than 64 bits, or
/// a bit length that is not a whole number of bytes. Real-time note: encode/decode/find do not
/// allocate.

#include <linux/can.h>

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "bus/canopen/eds.hpp"
#include "bus/canopen/pdo.hpp"
#include "bus/canopen/types.hpp"

namespace hil::canopen {

class PdoLayoutError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One mapped object inside a PDO.
struct PdoEntry {
  uint16_t index = 0;
  uint8_t sub = 0;
  uint8_t byte_offset = 0;  ///< first byte in the frame
  uint8_t bytes = 0;        ///< length in the frame
  DataType type = DataType::unsigned8;
  bool dummy = false;  ///< dummy mapping (index 0x0002..0x0007): bytes left 0 / ignored
};


struct PdoLayout {
  PdoDirection direction = PdoDirection::receive;  ///< receive = an RPDO of the device
  unsigned number = 1;      ///< 1-based (RPDO1 = 0x1400/0x1600)
  uint32_t cob_id = 0;      ///< 11-bit identifier
  bool valid = false;       ///< COB-ID bit 31 clear
  uint8_t transmission = 0; ///< transmission type (0..240 synchronous, 0xFE/0xFF event)
  uint8_t dlc = 0;          ///< bytes the mapping fills
  std::vector<PdoEntry> entries;

  /// The entry mapping (index, sub), nullptr when absent.
  [[nodiscard]] const PdoEntry* find(uint16_t index, uint8_t sub) const noexcept;
};

/// Every RPDO and TPDO of the device `node_id` described by `eds` (valid or not).
[[nodiscard]] std::vector<PdoLayout> pdo_layouts_from_eds(const Eds& eds, uint8_t node_id);

/// Writes `value` (in the object's units: counts for integers) into `frame_data` at the
/// entry's bytes. Returns false when it had to saturate (or the value was not finite).
bool encode_entry(const PdoEntry& e, double value, std::span<uint8_t, 8> frame_data) noexcept;
/// The entry's value from a received frame, nullopt when the frame is shorter than the entry.
[[nodiscard]] std::optional<double> decode_entry(const PdoEntry& e, const can_frame& f) noexcept;

}  // namespace hil::canopen
