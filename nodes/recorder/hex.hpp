#pragma once
/// @file hex.hpp
/// Bytes as upper-case hex text ("0A1B..."): CAN payloads in the recording and the CSV export.
#include <cstddef>
#include <cstdint>
#include <string>

namespace hil::record {

/// Appends the hex of `n` bytes to `out` (no allocation once `out` has the room).
inline void append_hex(std::string& out, const void* data, std::size_t n) {
  static constexpr const char* kDigits = "0123456789ABCDEF";
  const auto* d = static_cast<const uint8_t*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(kDigits[d[i] >> 4]);
    out.push_back(kDigits[d[i] & 0xF]);
  }
}

inline std::string hex(const void* data, std::size_t n) {
  std::string s;
  s.reserve(2 * n);
  append_hex(s, data, n);
  return s;
}

}  // namespace hil::record
