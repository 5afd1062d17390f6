#include "nodes/hil/can_tool.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "bus/can/channel.hpp"
#include "bus/canopen/eds.hpp"
#include "bus/canopen/master.hpp"
#include "nodes/can_gateway/master_link.hpp"

namespace hil::launcher {

namespace {

bool parse_uint(const std::string& s, uint64_t max, uint64_t& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 0);
  if (end == nullptr || *end != '\0' || s[0] == '-' || v > max) return false;
  out = v;
  return true;
}

struct TypeInfo {
  const char* name;
  canopen::DataType type;
};
constexpr TypeInfo kTypes[] = {{"u8", canopen::DataType::unsigned8},   {"u16", canopen::DataType::unsigned16},
                               {"u32", canopen::DataType::unsigned32}, {"i8", canopen::DataType::integer8},
                               {"i16", canopen::DataType::integer16},  {"i32", canopen::DataType::integer32},
                               {"f32", canopen::DataType::real32},     {"str", canopen::DataType::visible_string}};

std::string hex_bytes(const std::vector<uint8_t>& d) {
  std::string s;
  char b[4];
  for (uint8_t x : d) {
    std::snprintf(b, sizeof b, "%s%02x", s.empty() ? "" : " ", x);
    s += b;
  }
  return s;
}

std::string render(const std::vector<uint8_t>& d, std::optional<canopen::DataType> t) {
  char buf[96];
  if (t && (*t == canopen::DataType::visible_string || *t == canopen::DataType::octet_string)) {
    return "\"" + std::string(d.begin(), d.end()) + "\"";
  }
  if (t && canopen::is_numeric(*t) && d.size() == canopen::type_size(*t)) {
    const double v = canopen::decode_numeric(*t, d);
    if (*t == canopen::DataType::real32) {
      std::snprintf(buf, sizeof buf, "%.9g", v);
    } else {
      uint32_t raw = 0;
      for (std::size_t i = 0; i < d.size(); ++i) raw |= static_cast<uint32_t>(d[i]) << (8 * i);
      std::snprintf(buf, sizeof buf, "%.0f (0x%0*X)", v, static_cast<int>(2 * d.size()), raw);
    }
    return buf;
  }
  if (d.size() >= 1 && d.size() <= 4) {
    uint32_t raw = 0;
    for (std::size_t i = 0; i < d.size(); ++i) raw |= static_cast<uint32_t>(d[i]) << (8 * i);
    std::snprintf(buf, sizeof buf, "%u (0x%0*X)", raw, static_cast<int>(2 * d.size()), raw);
    return buf;
  }
  bool printable = !d.empty();
  for (uint8_t c : d) printable &= c >= 0x20 && c < 0x7F;
  if (printable) return "\"" + std::string(d.begin(), d.end()) + "\"";
  return "[" + hex_bytes(d) + "]";
}

}  // namespace

int can_sdo(const CanSdoOptions& o, std::ostream& out, std::ostream& err) {
  uint64_t node = 0, index = 0, sub = 0;
  if (!parse_uint(o.node, 127, node) || node == 0) {
    err << "hil can sdo: node id '" << o.node << "' must be 1..127 (decimal or 0x hex)\n";
    return 2;
  }
  if (!parse_uint(o.index, 0xFFFF, index) || index == 0) {
    err << "hil can sdo: index '" << o.index << "' must be 0x0001..0xFFFF\n";
    return 2;
  }
  if (!parse_uint(o.sub, 0xFF, sub)) {
    err << "hil can sdo: sub-index '" << o.sub << "' must be 0..255\n";
    return 2;
  }
  // The object's type: --type, else the EDS.
  std::optional<canopen::DataType> type;
  std::string object_name;
  if (!o.type.empty()) {
    for (const auto& t : kTypes) {
      if (o.type == t.name) type = t.type;
    }
    if (!type) {
      err << "hil can sdo: --type '" << o.type << "' is not one of u8 u16 u32 i8 i16 i32 f32 str\n";
      return 2;
    }
  }
  if (!o.eds.empty()) {
    try {
      const auto eds = canopen::parse_eds(o.eds);
      if (const auto* obj = eds.find(static_cast<uint16_t>(index))) {
        for (const auto& s : obj->subs) {
          if (s.sub != sub) continue;
          object_name = s.name;
          if (!type) type = s.type;
        }
      }
      if (object_name.empty()) {
        err << "hil can sdo: warning: " << o.eds.string() << " has no object " << o.index << "sub" << sub << "\n";
      }
    } catch (const canopen::EdsError& e) {
      err << "hil can sdo: " << e.what() << "\n";
      return 2;
    }
  }
  std::vector<uint8_t> data;
  if (o.write) {
    if (!o.value) {
      err << "hil can sdo write: give the VALUE to write\n";
      return 2;
    }
    if (!type) {
      err << "hil can sdo write: give --type (u8|u16|u32|i8|i16|i32|f32|str) or --eds FILE so the value's size is known\n";
      return 2;
    }
    if (*type == canopen::DataType::visible_string) {
      data.assign(o.value->begin(), o.value->end());
    } else {
      char* end = nullptr;
      const double v = std::strtod(o.value->c_str(), &end);
      long long iv = std::strtoll(o.value->c_str(), nullptr, 0);
      if (end == nullptr || *end != '\0') {
        // 0x hex integers do not parse as doubles everywhere; take the integer parse then.
        char* e2 = nullptr;
        iv = std::strtoll(o.value->c_str(), &e2, 0);
        if (e2 == nullptr || *e2 != '\0') {
          err << "hil can sdo write: value '" << *o.value << "' is not a number\n";
          return 2;
        }
      } else if (*type != canopen::DataType::real32) {
        if (std::floor(v) != v) {
          err << "hil can sdo write: value '" << *o.value << "' is not an integer\n";
          return 2;
        }
        iv = static_cast<long long>(v);
      }
      if (*type == canopen::DataType::real32) {
        const auto raw = std::bit_cast<uint32_t>(static_cast<float>(v));
        for (int i = 0; i < 4; ++i) data.push_back(static_cast<uint8_t>(raw >> (8 * i)));
      } else {
        const auto enc = canopen::encode_integer(*type, iv);
        if (!enc) {
          err << "hil can sdo write: value " << *o.value << " does not fit " << canopen::data_type_name(*type) << "\n";
          return 2;
        }
        data = *enc;
      }
    }
  }

  std::unique_ptr<can::Channel> ch;
  try {
    ch = can::open_channel(can::resolve_spec(o.can));
  } catch (const std::exception& e) {
    err << "hil can sdo: cannot open CAN bus '" << o.can << "': " << e.what()
        << "\n  (give --can sim:NAME or socketcan:IFACE of the running bench: `hil run` prints it)\n";
    return 2;
  }
  const auto id = static_cast<uint8_t>(node);
  const can_filter f[] = {{0x580u + id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}};
  ch->set_filters(f);
  canopen::MasterConfig mc;
  mc.max_slaves = 1;
  canopen::Master master(mc);
  master.add_slave(id, 0);
  can::Channel& chan = *ch;
  can_gateway::MasterLink* self = nullptr;
  can_gateway::MasterLink link(chan, master, [&](int ms) {
    can::RxFrame rx{};
    if (chan.receive(rx, ms) == can::Status::ok && self != nullptr) {
      timespec ts{};
      clock_gettime(CLOCK_MONOTONIC, &ts);
      (void)self->feed(rx.frame, static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
    }
  });
  self = &link;
  const auto r = o.write ? link.download(id, static_cast<uint16_t>(index), static_cast<uint8_t>(sub), data, o.timeout_ms)
                         : link.upload(id, static_cast<uint16_t>(index), static_cast<uint8_t>(sub), o.timeout_ms);
  char where[48];
  std::snprintf(where, sizeof where, "node %u 0x%04Xsub%u", id, static_cast<unsigned>(index), static_cast<unsigned>(sub));
  if (!r.ok) {
    err << "hil can sdo: " << where << ": " << r.error << "\n";
    return 1;
  }
  out << where;
  if (!object_name.empty()) out << " (" << object_name << ")";
  if (o.write) {
    out << " <- " << render(data, type) << ": written\n";
  } else {
    out << " = " << render(r.data, type) << "\n";
  }
  return 0;
}

}  // namespace hil::launcher
