#pragma once
// Helpers for the CANopen stack tests: frame builders and comparators, a small object
// dictionary with the communication objects and a set of application objects that exercise
// every access type, and a loopback that carries frames between two passive endpoints.
#include <gtest/gtest.h>

#include <cstdio>
#include <initializer_list>
#include <string>
#include <vector>

#include "bus/canopen/object_dictionary.hpp"
#include "bus/canopen/pdo.hpp"
#include "bus/canopen/queue.hpp"
#include "bus/canopen/types.hpp"

namespace hil::canopen::test {

inline can_frame F(uint32_t id, std::initializer_list<uint8_t> bytes) {
  can_frame f = make_frame(id, static_cast<uint8_t>(bytes.size()));
  std::size_t i = 0;
  for (const uint8_t b : bytes) f.data[i++] = b;
  return f;
}

inline std::string hex(const can_frame& f) {
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, "%03X#", static_cast<unsigned>(f.can_id));
  for (int i = 0; i < f.can_dlc && i < 8; ++i) {
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%02X", f.data[i]);
  }
  return buf;
}

/// Frame-exact comparison (identifier, dlc and every payload byte).
inline ::testing::AssertionResult FrameIs(const can_frame& f, uint32_t id,
                                          std::initializer_list<uint8_t> bytes) {
  const can_frame want = F(id, bytes);
  bool same = f.can_id == want.can_id && f.can_dlc == want.can_dlc;
  for (int i = 0; same && i < f.can_dlc; ++i) same = f.data[i] == want.data[i];
  if (same) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "frame " << hex(f) << ", expected " << hex(want);
}

inline std::vector<can_frame> drain(FrameQueue& q) {
  std::vector<can_frame> v;
  can_frame f{};
  while (q.pop(f)) v.push_back(f);
  return v;
}

/// The abort frame a server with node id `node` sends.
inline can_frame abort_frame(uint8_t node, uint16_t index, uint8_t sub, AbortCode c) {
  const auto v = static_cast<uint32_t>(c);
  return F(kSdoTxBase + node, {0x80, static_cast<uint8_t>(index), static_cast<uint8_t>(index >> 8),
                               sub, static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                               static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)});
}

inline SubObjectSpec spec(uint8_t sub, const std::string& name, DataType t, Access a,
                          double def = 0, bool pdo = false) {
  SubObjectSpec s;
  s.sub = sub;
  s.name = name;
  s.type = t;
  s.access = a;
  s.pdo_mappable = pdo;
  s.default_value = *encode_numeric(t, def);
  return s;
}

inline void add_pdo(ObjectDictionary& od, PdoDirection dir, unsigned n, uint32_t cob_id,
                    uint8_t type, std::vector<uint32_t> entries) {
  const bool rx = dir == PdoDirection::receive;
  const auto comm = static_cast<uint16_t>((rx ? 0x1400 : 0x1800) + n - 1);
  const auto map = static_cast<uint16_t>((rx ? 0x1600 : 0x1A00) + n - 1);
  std::vector<SubObjectSpec> c;
  c.push_back(spec(0, "highest", DataType::unsigned8, Access::constant, rx ? 5 : 6));
  c.push_back(spec(1, "COB-ID", DataType::unsigned32, Access::rw, cob_id));
  c.push_back(spec(2, "type", DataType::unsigned8, Access::rw, type));
  if (!rx) c.push_back(spec(3, "inhibit", DataType::unsigned16, Access::rw, 0));
  c.push_back(spec(5, "event timer", DataType::unsigned16, Access::rw, 0));
  if (!rx) c.push_back(spec(6, "SYNC start", DataType::unsigned8, Access::rw, 0));
  od.add(comm, rx ? "RPDO comm" : "TPDO comm", ObjectType::record, std::move(c));
  std::vector<SubObjectSpec> m;
  m.push_back(
      spec(0, "count", DataType::unsigned8, Access::rw, static_cast<double>(entries.size())));
  for (uint8_t i = 1; i <= 8; ++i) {
    const double e = i <= entries.size() ? entries[i - 1] : 0;
    m.push_back(spec(i, "entry", DataType::unsigned32, Access::rw, e));
  }
  od.add(map, rx ? "RPDO map" : "TPDO map", ObjectType::record, std::move(m));
}

/// Communication objects every test node has. 0x1003 holds 4 entries, 0x1016 two.
inline void add_communication_objects(ObjectDictionary& od, uint8_t node_id) {
  od.add_var(0x1000, "Device type", DataType::unsigned32, Access::ro, 0x00010000);
  od.add_var(0x1001, "Error register", DataType::unsigned8, Access::ro, 0, true);
  std::vector<SubObjectSpec> h;
  h.push_back(spec(0, "Number of errors", DataType::unsigned8, Access::rw, 0));
  for (uint8_t i = 1; i <= 4; ++i) h.push_back(spec(i, "error", DataType::unsigned32, Access::ro));
  od.add(0x1003, "Pre-defined error field", ObjectType::array, std::move(h));
  od.add_var(0x1005, "COB-ID SYNC", DataType::unsigned32, Access::rw, 0x80);
  od.add_var(0x1006, "Communication cycle period", DataType::unsigned32, Access::rw, 0);
  SubObjectSpec name;
  name.name = "Manufacturer device name";
  name.type = DataType::visible_string;
  name.access = Access::constant;
  const std::string n = "test node";
  name.default_value.assign(n.begin(), n.end());
  od.add(0x1008, "Manufacturer device name", ObjectType::var, {name});
  od.add_var(0x1014, "COB-ID EMCY", DataType::unsigned32, Access::rw, 0x80 + node_id);
  od.add_var(0x1015, "Inhibit time EMCY", DataType::unsigned16, Access::rw, 0);
  od.add(0x1016, "Consumer heartbeat time", ObjectType::array,
         {spec(0, "n", DataType::unsigned8, Access::constant, 2),
          spec(1, "c1", DataType::unsigned32, Access::rw),
          spec(2, "c2", DataType::unsigned32, Access::rw)});
  od.add_var(0x1017, "Producer heartbeat time", DataType::unsigned16, Access::rw, 0);
  od.add(0x1018, "Identity", ObjectType::record,
         {spec(0, "n", DataType::unsigned8, Access::constant, 4),
          spec(1, "vendor", DataType::unsigned32, Access::ro, 0x11223344),
          spec(2, "product", DataType::unsigned32, Access::ro, 7),
          spec(3, "revision", DataType::unsigned32, Access::ro, 0x00010002),
          spec(4, "serial", DataType::unsigned32, Access::ro, 0xCAFE)});
  od.add_var(0x1019, "Synchronous counter overflow value", DataType::unsigned8, Access::rw, 0);
}

/// Application objects:
///   0x2000 U8 rw            0x2001 I32 rww, mappable   0x2002 I16 rw, limits -100..100
///   0x2003 U32 ro, mappable 0x2004 VISIBLE_STRING rw, capacity 40, "hello world!"
///   0x2005 U32 wo           0x2006 U16 const 0xBEEF     0x2007 U32 rw, not mappable
///   0x2008 U32 rw (tests attach hooks)                 0x2009 I16 ro, mappable
///   0x200A U8 rww, mappable 0x200B ARRAY of 2 U8 rw
inline void add_application_objects(ObjectDictionary& od) {
  od.add_var(0x2000, "u8 rw", DataType::unsigned8, Access::rw, 0);
  od.add_var(0x2001, "i32 rww", DataType::integer32, Access::rww, 0, true);
  od.add_var(0x2002, "i16 limited", DataType::integer16, Access::rw, 0, false, -100, 100);
  od.add_var(0x2003, "u32 ro", DataType::unsigned32, Access::ro, 0x01020304, true);
  SubObjectSpec s;
  s.name = "string";
  s.type = DataType::visible_string;
  s.access = Access::rw;
  const std::string v = "hello world!";
  s.default_value.assign(v.begin(), v.end());
  s.capacity = 40;
  od.add(0x2004, "string", ObjectType::var, {s});
  od.add_var(0x2005, "u32 wo", DataType::unsigned32, Access::wo, 0);
  od.add_var(0x2006, "u16 const", DataType::unsigned16, Access::constant, 0xBEEF);
  od.add_var(0x2007, "u32 not mappable", DataType::unsigned32, Access::rw, 0);
  od.add_var(0x2008, "u32 hooked", DataType::unsigned32, Access::rw, 0);
  od.add_var(0x2009, "i16 ro", DataType::integer16, Access::ro, -2, true);
  od.add_var(0x200A, "u8 rww", DataType::unsigned8, Access::rww, 0, true);
  od.add(0x200B, "array", ObjectType::array,
         {spec(0, "n", DataType::unsigned8, Access::constant, 2),
          spec(1, "a1", DataType::unsigned8, Access::rw),
          spec(2, "a2", DataType::unsigned8, Access::rw)});
}

/// The full test dictionary: communication objects, application objects, RPDO1 (0x200 + id,
/// `rpdo_type`, maps 0x2001 + 0x200A) and TPDO1 (0x180 + id, `tpdo_type`, maps 0x2003 + 0x2009).
inline ObjectDictionary make_test_od(uint8_t node_id, uint8_t rpdo_type = 1,
                                     uint8_t tpdo_type = 1) {
  ObjectDictionary od;
  add_communication_objects(od, node_id);
  add_application_objects(od);
  add_pdo(od, PdoDirection::receive, 1, 0x200u + node_id, rpdo_type,
          {pdo_mapping_entry(0x2001, 0, 32), pdo_mapping_entry(0x200A, 0, 8)});
  add_pdo(od, PdoDirection::transmit, 1, 0x180u + node_id, tpdo_type,
          {pdo_mapping_entry(0x2003, 0, 32), pdo_mapping_entry(0x2009, 0, 16)});
  return od;
}

}  // namespace hil::canopen::test
