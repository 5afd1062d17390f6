#include "bus/canopen/pdo_layout.hpp"

#include <bit>
#include <cmath>
#include <limits>

#include "bus/canopen/object_dictionary.hpp"

namespace hil::canopen {

namespace {

[[noreturn]] void fail(const Eds& eds, uint16_t index, const std::string& what) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04X", index);
  throw PdoLayoutError(eds.file + ": PDO object " + buf + ": " + what);
}

// The default value of (index, sub) as an integer, nullopt when the EDS lacks it.
std::optional<int64_t> default_of(const Eds& eds, uint16_t index, uint8_t sub, uint8_t node_id) {
  const EdsObject* o = eds.find(index);
  if (o == nullptr) return std::nullopt;
  for (const auto& s : o->subs) {
    if (s.sub != sub) continue;
    int64_t v = 0;
    if (s.default_value.empty()) return 0;
    if (!parse_eds_integer(s.default_value, node_id, v)) fail(eds, index, "default is not an integer");
    return v;
  }
  return std::nullopt;
}

bool integer_bounds(DataType t, double& lo, double& hi) noexcept {
  switch (t) {
    case DataType::boolean: lo = 0; hi = 1; return true;
    case DataType::unsigned8: lo = 0; hi = 255; return true;
    case DataType::unsigned16: lo = 0; hi = 65535; return true;
    case DataType::unsigned32: lo = 0; hi = 4294967295.0; return true;
    case DataType::integer8: lo = -128; hi = 127; return true;
    case DataType::integer16: lo = -32768; hi = 32767; return true;
    case DataType::integer32: lo = -2147483648.0; hi = 2147483647.0; return true;
    default: return false;
  }
}

void add_layouts(const Eds& eds, uint8_t node_id, PdoDirection dir, std::vector<PdoLayout>& out) {
  const uint16_t comm_base = dir == PdoDirection::receive ? 0x1400 : 0x1800;
  const uint16_t map_base = dir == PdoDirection::receive ? 0x1600 : 0x1A00;
  for (unsigned n = 0; n < 512; ++n) {
    const auto comm = static_cast<uint16_t>(comm_base + n);
    const auto map = static_cast<uint16_t>(map_base + n);
    if (eds.find(comm) == nullptr) continue;
    if (eds.find(map) == nullptr) fail(eds, map, "mapping object missing for its communication object");
    PdoLayout l;
    l.direction = dir;
    l.number = n + 1;
    const auto cob = default_of(eds, comm, 1, node_id);
    if (!cob) fail(eds, comm, "sub-index 1 (COB-ID) missing");
    const auto raw = static_cast<uint32_t>(*cob);
    l.valid = (raw & 0x80000000u) == 0;
    l.cob_id = raw & CAN_SFF_MASK;
    l.transmission = static_cast<uint8_t>(default_of(eds, comm, 2, node_id).value_or(0xFE));
    const int64_t count = default_of(eds, map, 0, node_id).value_or(0);
    unsigned offset = 0;
    for (int64_t i = 1; i <= count; ++i) {
      const auto entry = default_of(eds, map, static_cast<uint8_t>(i), node_id);
      if (!entry) fail(eds, map, "mapping entry " + std::to_string(i) + " missing");
      const auto v = static_cast<uint32_t>(*entry);
      PdoEntry e;
      e.index = static_cast<uint16_t>(v >> 16);
      e.sub = static_cast<uint8_t>(v >> 8);
      const unsigned bits = v & 0xFFu;
      if (bits == 0 || bits % 8 != 0) fail(eds, map, "entry " + std::to_string(i) + ": bit length not whole bytes");
      e.bytes = static_cast<uint8_t>(bits / 8);
      e.byte_offset = static_cast<uint8_t>(offset);
      offset += e.bytes;
      if (offset > 8) fail(eds, map, "mapping exceeds 64 bits");
      if (e.index >= 0x0002 && e.index <= 0x0007) {
        e.dummy = true;
        (void)data_type_from_index(e.index, e.type);
      } else {
        const EdsObject* o = eds.find(e.index);
        const EdsSubObject* s = nullptr;
        if (o != nullptr) {
          for (const auto& x : o->subs) {
            if (x.sub == e.sub) s = &x;
          }
        }
        if (s == nullptr) {
          char buf[48];
          std::snprintf(buf, sizeof buf, "entry %lld maps 0x%04Xsub%u", static_cast<long long>(i),
                        e.index, e.sub);
          fail(eds, map, std::string(buf) + ", which the EDS does not define");
        }
        e.type = s->type;
        if (type_size(e.type) != e.bytes) {
          fail(eds, map, "entry " + std::to_string(i) + ": length is not the object's size");
        }
      }
      l.entries.push_back(e);
    }
    l.dlc = static_cast<uint8_t>(offset);
    out.push_back(std::move(l));
  }
}

}  // namespace

const PdoEntry* PdoLayout::find(uint16_t index, uint8_t sub) const noexcept {
  for (const auto& e : entries) {
    if (!e.dummy && e.index == index && e.sub == sub) return &e;
  }
  return nullptr;
}

std::vector<PdoLayout> pdo_layouts_from_eds(const Eds& eds, uint8_t node_id) {
  std::vector<PdoLayout> out;
  add_layouts(eds, node_id, PdoDirection::receive, out);
  add_layouts(eds, node_id, PdoDirection::transmit, out);
  return out;
}

bool encode_entry(const PdoEntry& e, double value, std::span<uint8_t, 8> frame_data) noexcept {
  if (e.dummy || e.byte_offset + e.bytes > 8) return true;
  uint32_t raw = 0;
  bool exact = std::isfinite(value);
  if (!exact) value = 0.0;
  if (e.type == DataType::real32) {
    raw = std::bit_cast<uint32_t>(static_cast<float>(value));
  } else {
    double lo = 0, hi = 0;
    if (!integer_bounds(e.type, lo, hi)) return false;
    double r = std::nearbyint(value);
    if (r < lo) {
      r = lo;
      exact = false;
    } else if (r > hi) {
      r = hi;
      exact = false;
    }
    raw = r < 0 ? static_cast<uint32_t>(static_cast<int32_t>(r)) : static_cast<uint32_t>(r);
  }
  detail::store_le(frame_data.subspan(e.byte_offset, e.bytes), raw);
  return exact;
}

std::optional<double> decode_entry(const PdoEntry& e, const can_frame& f) noexcept {
  if (e.byte_offset + e.bytes > f.can_dlc) return std::nullopt;
  return decode_numeric(e.type, std::span<const uint8_t>(f.data + e.byte_offset, e.bytes));
}

}  // namespace hil::canopen
