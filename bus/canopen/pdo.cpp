#include "bus/canopen/pdo.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "bus/canopen/emcy.hpp"

namespace hil::canopen {

namespace {

std::string hex4(uint16_t v) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%04X", static_cast<unsigned>(v));
  return b;
}

bool transmission_type_supported(uint8_t t) noexcept { return t <= 240 || t >= 254; }

}  // namespace

bool pdo_cob_id_allowed(uint32_t id) noexcept {
  if (id == 0 || id > 0x7FF) return false;
  if (id <= 0x07F) return false;
  if (id >= 0x101 && id <= 0x180) return false;
  if (id >= 0x581 && id <= 0x5FF) return false;
  if (id >= 0x601 && id <= 0x67F) return false;
  if (id >= 0x6E0 && id <= 0x6FF) return false;
  if (id >= 0x701) return false;
  return true;
}

AbortCode check_mapping_entry(const ObjectDictionary& od, uint32_t entry,
                              PdoDirection dir) noexcept {
  if (entry == 0) return AbortCode::none;
  const auto index = static_cast<uint16_t>(entry >> 16);
  const auto sub = static_cast<uint8_t>(entry >> 8);
  const auto bits = static_cast<uint8_t>(entry);
  if (index >= 0x0001 && index <= 0x0007) {  // dummy entry: a data type index
    DataType t{};
    if (dir != PdoDirection::receive || sub != 0 || !data_type_from_index(index, t) ||
        t == DataType::boolean || bits != type_size(t) * 8) {
      return AbortCode::not_mappable;
    }
    return AbortCode::none;
  }
  const SubObject* s = od.find(index, sub);
  if (s == nullptr) return od.find_object(index) ? AbortCode::no_sub : AbortCode::no_object;
  if (!s->pdo_mappable() || !is_numeric(s->type())) return AbortCode::not_mappable;
  if (dir == PdoDirection::receive ? !writable(s->access()) : !readable(s->access())) {
    return AbortCode::not_mappable;
  }
  if (bits != type_size(s->type()) * 8) return AbortCode::not_mappable;
  return AbortCode::none;
}

PdoService::PdoService(ObjectDictionary& od, PdoListener* listener) : od_(od), listener_(listener) {
  discover(PdoDirection::receive);
  discover(PdoDirection::transmit);
}

void PdoService::discover(PdoDirection dir) {
  const bool rx = dir == PdoDirection::receive;
  const uint16_t comm_base = rx ? 0x1400 : 0x1800;
  const uint16_t map_base = rx ? 0x1600 : 0x1A00;
  auto& list = rx ? rpdos_ : tpdos_;
  for (uint16_t i = 0; i < 512; ++i) {
    const auto comm = static_cast<uint16_t>(comm_base + i);
    const auto map = static_cast<uint16_t>(map_base + i);
    if (od_.find_object(comm) == nullptr) {
      if (od_.find_object(map) != nullptr) {
        throw std::invalid_argument("object " + hex4(map) +
                                    ": mapping without communication "
                                    "parameter " +
                                    hex4(comm));
      }
      continue;
    }
    const std::string where = "object " + hex4(comm) + ": ";
    if (od_.find_object(map) == nullptr) {
      throw std::invalid_argument(where + "no mapping parameter " + hex4(map));
    }
    Pdo p;
    p.number = i + 1u;
    p.comm_index = comm;
    p.map_index = map;
    p.cob_id = od_.find(comm, 1);
    p.type = od_.find(comm, 2);
    p.inhibit = rx ? nullptr : od_.find(comm, 3);
    p.event = od_.find(comm, 5);
    p.sync_start = rx ? nullptr : od_.find(comm, 6);
    if (p.cob_id == nullptr || p.cob_id->type() != DataType::unsigned32) {
      throw std::invalid_argument(where + "sub-index 1 (COB-ID) must be UNSIGNED32");
    }
    if (p.type == nullptr || p.type->type() != DataType::unsigned8) {
      throw std::invalid_argument(where + "sub-index 2 (transmission type) must be UNSIGNED8");
    }
    if ((p.inhibit && p.inhibit->type() != DataType::unsigned16) ||
        (p.event && p.event->type() != DataType::unsigned16) ||
        (p.sync_start && p.sync_start->type() != DataType::unsigned8)) {
      throw std::invalid_argument(where +
                                  "inhibit/event timer must be UNSIGNED16, SYNC start "
                                  "value UNSIGNED8");
    }
    const uint32_t cob = p.cob_id->as_u32();
    if ((cob & kCobIdFrame) != 0 || (cob & 0x1FFFF800u) != 0 ||
        ((cob & kCobIdInvalid) == 0 && !pdo_cob_id_allowed(cob & CAN_SFF_MASK))) {
      throw std::invalid_argument(where + "default COB-ID is not a valid 11-bit PDO identifier");
    }
    if (!transmission_type_supported(static_cast<uint8_t>(p.type->as_u32()))) {
      throw std::invalid_argument(where + "transmission type " + std::to_string(p.type->as_u32()) +
                                  " is not supported");
    }
    const SubObject* count = od_.find(map, 0);
    if (count == nullptr || count->type() != DataType::unsigned8) {
      throw std::invalid_argument("object " + hex4(map) + ": sub-index 0 must be UNSIGNED8");
    }
    const AbortCode c = resolve(p, dir, count->as_u32());
    if (c != AbortCode::none) {
      throw std::invalid_argument("object " + hex4(map) +
                                  ": default mapping invalid: " + std::string(abort_text(c)));
    }
    list.push_back(p);
  }
  for (std::size_t k = 0; k < list.size(); ++k) {
    od_.set_write_hook(list[k].comm_index, [this, k, dir](const WriteRequest& r) {
      auto& l = dir == PdoDirection::receive ? rpdos_ : tpdos_;
      return comm_hook(l[k], dir, r);
    });
    od_.set_write_hook(list[k].map_index, [this, k, dir](const WriteRequest& r) {
      auto& l = dir == PdoDirection::receive ? rpdos_ : tpdos_;
      return map_hook(l[k], dir, r);
    });
  }
}

AbortCode PdoService::resolve(Pdo& p, PdoDirection dir, std::size_t count) noexcept {
  if (count > kMaxPdoEntries) return AbortCode::value_range;
  Mapping m;
  for (std::size_t i = 1; i <= count; ++i) {
    const SubObject* e = od_.find(p.map_index, static_cast<uint8_t>(i));
    if (e == nullptr || e->type() != DataType::unsigned32) return AbortCode::value_range;
    const uint32_t entry = e->as_u32();
    const AbortCode c = check_mapping_entry(od_, entry, dir);
    if (c != AbortCode::none) return c;
    const auto index = static_cast<uint16_t>(entry >> 16);
    const auto bytes = static_cast<uint8_t>((entry & 0xFF) / 8);
    m.sub[m.count] = (entry == 0 || index <= 0x0007)
                         ? nullptr
                         : od_.find(index, static_cast<uint8_t>(entry >> 8));
    m.bytes[m.count] = bytes;
    ++m.count;
    m.total += bytes;
    if (m.total > 8) return AbortCode::pdo_length;
  }
  p.map = m;
  return AbortCode::none;
}

bool PdoService::valid(const Pdo& p) noexcept { return (p.cob_id->as_u32() & kCobIdInvalid) == 0; }

AbortCode PdoService::comm_hook(Pdo& p, PdoDirection dir, const WriteRequest& r) noexcept {
  const uint32_t v = detail::load_le(r.data);
  switch (r.sub) {
    case 0:
      return AbortCode::read_only;
    case 1: {
      const uint32_t old = p.cob_id->as_u32();
      if (v == old) return AbortCode::none;
      const bool now_valid = (v & kCobIdInvalid) == 0;
      const bool was_valid = (old & kCobIdInvalid) == 0;
      if ((v & kCobIdFrame) != 0 || (v & 0x1FFFF800u) != 0) return AbortCode::value_range;
      if (now_valid && was_valid && (v & CAN_SFF_MASK) != (old & CAN_SFF_MASK)) {
        return AbortCode::value_range;
      }
      if (now_valid && !pdo_cob_id_allowed(v & CAN_SFF_MASK)) return AbortCode::value_range;
      if (now_valid && !was_valid) {
        p.pending = false;
        p.sync_count = 0;
        p.sync_started = false;
        p.sent_once = false;
        p.rx_seen = false;
        p.timed_out = false;
      }
      return AbortCode::none;
    }
    case 2:
      if (!transmission_type_supported(static_cast<uint8_t>(v))) return AbortCode::value_range;
      p.sync_count = 0;
      p.pending = false;
      return AbortCode::none;
    case 3:
      if (dir == PdoDirection::transmit && valid(p) && p.inhibit != nullptr &&
          v != p.inhibit->as_u32()) {
        return AbortCode::value_range;
      }
      return AbortCode::none;
    case 6:
      return v <= 240 ? AbortCode::none : AbortCode::value_range;
    default:
      return AbortCode::none;
  }
}

AbortCode PdoService::map_hook(Pdo& p, PdoDirection dir, const WriteRequest& r) noexcept {
  const uint32_t v = detail::load_le(r.data);
  const SubObject* current = od_.find(p.map_index, r.sub);
  if (current != nullptr && current->as_u32() == v) return AbortCode::none;
  if (valid(p)) return AbortCode::device_state;
  if (r.sub == 0) return resolve(p, dir, v);
  if (od_.find(p.map_index, 0)->as_u32() != 0) return AbortCode::unsupported_access;
  return check_mapping_entry(od_, v, dir);
}

void PdoService::start(int64_t now_ns) noexcept {
  for (auto* list : {&rpdos_, &tpdos_}) {
    for (auto& p : *list) {
      p.pending = false;
      p.sync_count = 0;
      p.sync_started = false;
      p.sent_once = false;
      p.rx_seen = false;
      p.timed_out = false;
      p.last_ns = now_ns;
    }
  }
}

bool PdoService::reset() noexcept {
  bool ok = true;
  for (auto& p : rpdos_) {
    ok = resolve(p, PdoDirection::receive, od_.find(p.map_index, 0)->as_u32()) == AbortCode::none &&
         ok;
  }
  for (auto& p : tpdos_) {
    ok =
        resolve(p, PdoDirection::transmit, od_.find(p.map_index, 0)->as_u32()) == AbortCode::none &&
        ok;
  }
  start(0);
  return ok;
}

std::size_t PdoService::mapped_bytes(PdoDirection dir, unsigned n) const noexcept {
  const auto& list = dir == PdoDirection::receive ? rpdos_ : tpdos_;
  if (n == 0 || n > list.size()) return 0;
  return list[n - 1].map.total;
}

void PdoService::apply(Pdo& p, int64_t now_ns) noexcept {
  std::size_t off = 0;
  for (std::size_t i = 0; i < p.map.count; ++i) {
    const SubObject* s = p.map.sub[i];
    const std::size_t n = p.map.bytes[i];
    if (s != nullptr) {
      const AbortCode c = od_.write(
          s->index(), s->sub(), std::span<const uint8_t>(p.data.data() + off, n), WriteOrigin::pdo);
      if (c != AbortCode::none) ++counters_.rpdo_write_errors;
    }
    off += n;
  }
  ++counters_.rpdo_applied;
  if (listener_ != nullptr) listener_->on_rpdo_applied(p.number, p.exact, now_ns);
}

RxResult PdoService::on_frame(const can_frame& f, int64_t now_ns) noexcept {
  if ((f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) != 0) return RxResult::ignored;
  const uint32_t id = f.can_id & CAN_SFF_MASK;
  for (auto& p : rpdos_) {
    const uint32_t cob = p.cob_id->as_u32();
    if ((cob & kCobIdInvalid) != 0 || (cob & CAN_SFF_MASK) != id) continue;
    if ((f.can_id & CAN_RTR_FLAG) != 0 || f.can_dlc > 8) return RxResult::rejected;
    ++counters_.rpdo_received;
    p.last_ns = now_ns;
    p.rx_seen = true;
    p.timed_out = false;
    if (f.can_dlc < p.map.total) {
      ++counters_.rpdo_short;
      if (listener_ != nullptr) listener_->on_pdo_error(emcy::kPdoLength, p.number, now_ns);
      return RxResult::rejected;
    }
    if (f.can_dlc > p.map.total) {
      ++counters_.rpdo_long;
      if (listener_ != nullptr) {
        listener_->on_pdo_error(emcy::kPdoLengthExceeded, p.number, now_ns);
      }
    }
    std::copy(f.data, f.data + f.can_dlc, p.data.begin());
    p.dlc = f.can_dlc;
    p.exact = f.can_dlc == p.map.total;
    if (p.type->as_u32() <= 240) {
      p.pending = true;  // applied at the next SYNC
    } else {
      apply(p, now_ns);
    }
    return RxResult::handled;
  }
  return RxResult::ignored;
}

void PdoService::apply_sync(int64_t now_ns) noexcept {
  for (auto& p : rpdos_) {
    if (!p.pending || !valid(p) || p.type->as_u32() > 240) continue;
    p.pending = false;
    apply(p, now_ns);
  }
}

void PdoService::transmit(Pdo& p, int64_t now_ns, FrameQueue& out) noexcept {
  can_frame f = make_frame(p.cob_id->as_u32() & CAN_SFF_MASK, static_cast<uint8_t>(p.map.total));
  std::size_t off = 0;
  for (std::size_t i = 0; i < p.map.count; ++i) {
    const SubObject* s = p.map.sub[i];
    if (s != nullptr) {
      const auto v = s->value();
      std::copy(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(p.map.bytes[i]), f.data + off);
    }
    off += p.map.bytes[i];
  }
  out.push(f);
  p.last_ns = now_ns;
  p.sent_once = true;
  ++counters_.tpdo_sent;
}

void PdoService::on_sync(uint8_t counter, int64_t now_ns, FrameQueue& out) noexcept {
  for (auto& p : tpdos_) {
    if (!valid(p)) continue;
    const uint32_t type = p.type->as_u32();
    if (type > 240) continue;
    if (type == 0) {
      if (p.pending) {
        p.pending = false;
        transmit(p, now_ns, out);
      }
      continue;
    }
    const uint32_t start = p.sync_start != nullptr ? p.sync_start->as_u32() : 0;
    if (start != 0 && counter != 0 && !p.sync_started) {
      if (counter != start) continue;
      p.sync_started = true;
      p.sync_count = 0;
      transmit(p, now_ns, out);
      continue;
    }
    if (++p.sync_count >= type) {
      p.sync_count = 0;
      transmit(p, now_ns, out);
    }
  }
}

bool PdoService::request(unsigned n, int64_t now_ns, FrameQueue& out) noexcept {
  if (n == 0 || n > tpdos_.size()) return false;
  Pdo& p = tpdos_[n - 1];
  if (!valid(p)) return false;
  const uint32_t type = p.type->as_u32();
  if (type == 0) {
    p.pending = true;
    return true;
  }
  if (type <= 240) return false;
  const int64_t inhibit_ns =
      p.inhibit != nullptr ? static_cast<int64_t>(p.inhibit->as_u32()) * 100 * kNsPerUs : 0;
  if (p.sent_once && now_ns - p.last_ns < inhibit_ns) {
    if (!p.pending) ++counters_.tpdo_inhibited;
    p.pending = true;
    return true;
  }
  p.pending = false;
  transmit(p, now_ns, out);
  return true;
}

void PdoService::on_tick(int64_t now_ns, FrameQueue& out) noexcept {
  for (auto& p : tpdos_) {
    if (!valid(p) || p.type->as_u32() < 254) continue;
    const int64_t inhibit_ns =
        p.inhibit != nullptr ? static_cast<int64_t>(p.inhibit->as_u32()) * 100 * kNsPerUs : 0;
    const bool inhibit_over = !p.sent_once || now_ns - p.last_ns >= inhibit_ns;
    const int64_t event_ns =
        p.event != nullptr ? static_cast<int64_t>(p.event->as_u32()) * kNsPerMs : 0;
    const bool event_due = event_ns > 0 && now_ns - p.last_ns >= event_ns;
    if ((p.pending || event_due) && inhibit_over) {
      p.pending = false;
      transmit(p, now_ns, out);
    }
  }
  for (auto& p : rpdos_) {
    if (!valid(p) || !p.rx_seen || p.timed_out || p.event == nullptr) continue;
    const int64_t event_ns = static_cast<int64_t>(p.event->as_u32()) * kNsPerMs;
    if (event_ns == 0 || now_ns - p.last_ns <= event_ns) continue;
    p.timed_out = true;
    ++counters_.rpdo_timeouts;
    if (listener_ != nullptr) listener_->on_pdo_error(emcy::kRpdoTimeout, p.number, now_ns);
  }
}

}  // namespace hil::canopen
