#include "bus/canopen/types.hpp"

namespace hil::canopen {

bool data_type_from_index(uint16_t index, DataType& out) noexcept {
  switch (index) {
    case 0x0001:
    case 0x0002:
    case 0x0003:
    case 0x0004:
    case 0x0005:
    case 0x0006:
    case 0x0007:
    case 0x0008:
    case 0x0009:
    case 0x000A:
    case 0x000F:
      out = static_cast<DataType>(index);
      return true;
    default:
      return false;
  }
}

std::string_view data_type_name(DataType t) noexcept {
  switch (t) {
    case DataType::boolean:
      return "BOOLEAN";
    case DataType::integer8:
      return "INTEGER8";
    case DataType::integer16:
      return "INTEGER16";
    case DataType::integer32:
      return "INTEGER32";
    case DataType::unsigned8:
      return "UNSIGNED8";
    case DataType::unsigned16:
      return "UNSIGNED16";
    case DataType::unsigned32:
      return "UNSIGNED32";
    case DataType::real32:
      return "REAL32";
    case DataType::visible_string:
      return "VISIBLE_STRING";
    case DataType::octet_string:
      return "OCTET_STRING";
    case DataType::domain:
      return "DOMAIN";
  }
  return "?";
}

std::string_view access_name(Access a) noexcept {
  switch (a) {
    case Access::ro:
      return "ro";
    case Access::wo:
      return "wo";
    case Access::rw:
      return "rw";
    case Access::rwr:
      return "rwr";
    case Access::rww:
      return "rww";
    case Access::constant:
      return "const";
  }
  return "?";
}

std::string_view nmt_state_name(NmtState s) noexcept {
  switch (s) {
    case NmtState::initialising:
      return "initialising";
    case NmtState::stopped:
      return "stopped";
    case NmtState::operational:
      return "operational";
    case NmtState::pre_operational:
      return "pre-operational";
  }
  return "?";
}

std::string_view abort_text(AbortCode c) noexcept {
  switch (c) {
    case AbortCode::none:
      return "no error";
    case AbortCode::toggle_bit:
      return "toggle bit not alternated";
    case AbortCode::timeout:
      return "SDO protocol timed out";
    case AbortCode::invalid_command:
      return "client/server command specifier not valid or unknown";
    case AbortCode::unsupported_access:
      return "unsupported access to an object";
    case AbortCode::write_only:
      return "attempt to read a write only object";
    case AbortCode::read_only:
      return "attempt to write a read only object";
    case AbortCode::no_object:
      return "object does not exist in the object dictionary";
    case AbortCode::not_mappable:
      return "object cannot be mapped to the PDO";
    case AbortCode::pdo_length:
      return "the number and length of the objects to be mapped would exceed PDO length";
    case AbortCode::length_mismatch:
      return "data type does not match, length of service parameter does not match";
    case AbortCode::length_too_high:
      return "data type does not match, length of service parameter too high";
    case AbortCode::length_too_low:
      return "data type does not match, length of service parameter too low";
    case AbortCode::no_sub:
      return "sub-index does not exist";
    case AbortCode::value_range:
      return "invalid value for parameter (value range exceeded)";
    case AbortCode::general:
      return "general error";
    case AbortCode::cannot_transfer:
      return "data cannot be transferred or stored to the application";
    case AbortCode::local_control:
      return "data cannot be transferred or stored to the application because of local control";
    case AbortCode::device_state:
      return "data cannot be transferred or stored to the application because of the present "
             "device state";
  }
  return "unknown abort code";
}

}  // namespace hil::canopen
