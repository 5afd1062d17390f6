#include "bus/can/frame.hpp"

#include <algorithm>
#include <stdexcept>

namespace hil::can {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void append_hex(std::string& out, std::uint32_t value, int digits) {
  for (int i = digits - 1; i >= 0; --i) {
    out.push_back(kHex[(value >> (4 * i)) & 0xFU]);
  }
}

std::optional<can_frame> fail(std::string* reason, std::string why) {
  if (reason != nullptr) {
    *reason = std::move(why);
  }
  return std::nullopt;
}

std::string hex_text(std::uint32_t value) {
  std::string s = "0x";
  int digits = 1;
  while (digits < 8 && (value >> (4 * digits)) != 0) ++digits;
  append_hex(s, value, digits);
  return s;
}

}  // namespace

std::string_view frame_defect(const can_frame& f) noexcept {
  if (f.can_dlc > kMaxDlc) return "dlc exceeds 8";
  if ((f.can_id & CAN_ERR_FLAG) != 0) return "error frames cannot be sent";
  if ((f.can_id & CAN_EFF_FLAG) == 0 && (f.can_id & CAN_EFF_MASK) > CAN_SFF_MASK) {
    return "standard identifier exceeds 11 bits";
  }
  return {};
}

bool frame_valid(const can_frame& f) noexcept { return frame_defect(f).empty(); }

can_frame make_frame(canid_t id, std::span<const std::uint8_t> bytes) {
  if (bytes.size() > kMaxDlc) {
    throw std::invalid_argument("make_frame: " + std::to_string(bytes.size()) +
                                " data bytes, a classic CAN frame holds at most 8");
  }
  can_frame f{};
  f.can_id = id;
  f.can_dlc = static_cast<std::uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data);
  return f;
}

can_frame make_frame(canid_t id, std::initializer_list<std::uint8_t> bytes) {
  return make_frame(id, std::span<const std::uint8_t>(bytes.begin(), bytes.size()));
}

std::string frame_to_string(const can_frame& f) {
  std::string s;
  s.reserve(32);
  if ((f.can_id & CAN_ERR_FLAG) != 0) {
    append_hex(s, f.can_id & (CAN_ERR_MASK | CAN_ERR_FLAG), 8);
  } else if ((f.can_id & CAN_EFF_FLAG) != 0) {
    append_hex(s, f.can_id & CAN_EFF_MASK, 8);
  } else {
    append_hex(s, f.can_id & CAN_SFF_MASK, 3);
  }
  s.push_back('#');
  if ((f.can_id & CAN_RTR_FLAG) != 0 && (f.can_id & CAN_ERR_FLAG) == 0) {
    s.push_back('R');
    if (f.can_dlc > 0 && f.can_dlc <= kMaxDlc) s.push_back(kHex[f.can_dlc]);
    return s;
  }
  const std::size_t n = std::min<std::size_t>(f.can_dlc, kMaxDlc);
  for (std::size_t i = 0; i < n; ++i) append_hex(s, f.data[i], 2);
  return s;
}

std::optional<can_frame> try_parse_frame(std::string_view text, std::string* reason) {
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos) return fail(reason, "missing '#' after the identifier");
  if (hash != 3 && hash != 8) {
    return fail(reason, "identifier must be 3 (standard) or 8 (extended) hex digits");
  }
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(text[i]);
    if (v < 0) return fail(reason, "invalid hex digit in identifier");
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  can_frame f{};
  if (hash == 3) {
    if (id > CAN_SFF_MASK) {
      return fail(reason, "standard identifier " + hex_text(id) + " exceeds 0x7FF");
    }
    f.can_id = id;
  } else if ((id & CAN_ERR_FLAG) != 0) {
    if ((id & ~(CAN_ERR_FLAG | CAN_ERR_MASK)) != 0) {
      return fail(reason, "error frame identifier " + hex_text(id) + " has bits 30/31 set");
    }
    f.can_id = id;
  } else {
    if (id > CAN_EFF_MASK) {
      return fail(reason, "extended identifier " + hex_text(id) + " exceeds 0x1FFFFFFF");
    }
    f.can_id = id | CAN_EFF_FLAG;
  }

  std::string_view rest = text.substr(hash + 1);
  if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {
    if ((f.can_id & CAN_ERR_FLAG) != 0) return fail(reason, "error frames cannot be RTR");
    f.can_id |= CAN_RTR_FLAG;
    if (rest.size() > 2) return fail(reason, "unexpected text after RTR length");
    if (rest.size() == 2) {
      const int dlc = hex_value(rest[1]);
      if (dlc < 0 || dlc > static_cast<int>(kMaxDlc)) {
        return fail(reason, "RTR length must be a digit 0..8");
      }
      f.can_dlc = static_cast<std::uint8_t>(dlc);
    }
    return f;
  }

  std::size_t n = 0;
  for (std::size_t i = 0; i < rest.size();) {
    if (rest[i] == '.') {
      ++i;
      continue;
    }
    if (i + 1 >= rest.size() || rest[i + 1] == '.') {
      return fail(reason, "data bytes must be pairs of hex digits");
    }
    const int hi = hex_value(rest[i]);
    const int lo = hex_value(rest[i + 1]);
    if (hi < 0 || lo < 0) return fail(reason, "invalid hex digit in data");
    if (n == kMaxDlc) return fail(reason, "more than 8 data bytes");
    f.data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  f.can_dlc = static_cast<std::uint8_t>(n);
  return f;
}

can_frame parse_frame(std::string_view text) {
  std::string reason;
  if (auto f = try_parse_frame(text, &reason)) return *f;
  throw std::invalid_argument("invalid CAN frame '" + std::string(text) + "': " + reason);
}

bool filter_match(const can_frame& f, std::span<const can_filter> filters) noexcept {
  const canid_t id = f.can_id;
  for (const can_filter& flt : filters) {
    canid_t mask = flt.can_mask;
    canid_t fid = flt.can_id;
    if ((mask & CAN_ERR_FLAG) != 0) {
      if ((id & CAN_ERR_FLAG) != 0 && (id & mask & CAN_ERR_MASK) != 0) return true;
      continue;
    }
    if ((id & CAN_ERR_FLAG) != 0) continue;
    const bool inverted = (fid & CAN_INV_FILTER) != 0;
    if ((mask & CAN_EFF_FLAG) != 0 && (fid & CAN_EFF_FLAG) == 0) {
      mask &= CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    fid &= mask;
    if (((id & mask) == fid) != inverted) return true;
  }
  return false;
}

bool error_mask_match(const can_frame& f, can_err_mask_t err_mask) noexcept {
  return (f.can_id & CAN_ERR_FLAG) != 0 && (f.can_id & err_mask & CAN_ERR_MASK) != 0;
}

}  // namespace hil::can
