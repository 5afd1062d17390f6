#pragma once
/// @file little_endian.hpp
/// Explicit little-endian load/store over byte spans (CANopen is little-endian on the wire).
/// Never memcpy a struct onto the wire. Pure, no allocation.

#include <cstddef>
#include <cstdint>
#include <span>

namespace hil::devices {

[[nodiscard]] constexpr uint16_t load_le16(std::span<const uint8_t, 2> b) noexcept {
  return static_cast<uint16_t>(b[0] | (b[1] << 8));
}
[[nodiscard]] constexpr uint32_t load_le32(std::span<const uint8_t, 4> b) noexcept {
  return static_cast<uint32_t>(b[0]) | (static_cast<uint32_t>(b[1]) << 8) |
         (static_cast<uint32_t>(b[2]) << 16) | (static_cast<uint32_t>(b[3]) << 24);
}
constexpr void store_le16(std::span<uint8_t, 2> b, uint16_t v) noexcept {
  b[0] = static_cast<uint8_t>(v);
  b[1] = static_cast<uint8_t>(v >> 8);
}
constexpr void store_le32(std::span<uint8_t, 4> b, uint32_t v) noexcept {
  for (std::size_t i = 0; i < 4; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
}
[[nodiscard]] constexpr int32_t load_le32s(std::span<const uint8_t, 4> b) noexcept {
  return static_cast<int32_t>(load_le32(b));
}
constexpr void store_le32s(std::span<uint8_t, 4> b, int32_t v) noexcept {
  store_le32(b, static_cast<uint32_t>(v));
}

}  // namespace hil::devices
