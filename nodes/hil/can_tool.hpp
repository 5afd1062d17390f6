#pragma once
/// @file can_tool.hpp
/// `hil can sdo read|write`: SDO access to one device on a running bench's CAN bus, as any
/// CANopen tool would do it (client on 0x600+id, answers on 0x580+id; expedited or segmented).

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>

namespace hil::launcher {

struct CanSdoOptions {
  std::string can = "auto";  ///< socketcan:IFACE | sim:NAME | auto (vcan0 when the kernel has it)
  bool write = false;
  std::string node;   ///< node id, decimal or 0x hex, 1..127
  std::string index;  ///< 0x hex or decimal
  std::string sub;
  std::optional<std::string> value;  ///< write: the value
  std::string type;                  ///< u8|u16|u32|i8|i16|i32|f32|str; empty = from --eds
  std::filesystem::path eds;         ///< optional: names and types of the objects
  int timeout_ms = 1000;
};

/// Exit code: 0 done, 1 the device refused (SDO abort) or did not answer, 2 bad input.
int can_sdo(const CanSdoOptions& o, std::ostream& out, std::ostream& err);

}  // namespace hil::launcher
