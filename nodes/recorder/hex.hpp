#pragma once
/// @file hex.hpp
/// Bytes as upper-case hex text ("0A1B..."): CAN payloads in the recording and the CSV export.
#include <cstddef>
#include <cstdint>
#include <string>

namespace hil::record {

inline std::string hex(const void* data, std::size_t n) {
  static constexpr const char* kDigits = "0123456789ABCDEF";
  const auto* d = static_cast<const uint8_t*>(data);
  std::string s;
  s.reserve(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    s.push_back(kDigits[d[i] >> 4]);
    s.push_back(kDigits[d[i] & 0xF]);
  }
  return s;
}

}  // namespace hil::record
