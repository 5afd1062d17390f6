#include "bus/canopen/object_dictionary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

namespace hil::canopen {

namespace {

constexpr uint32_t key(uint16_t index, uint8_t sub) noexcept {
  return (static_cast<uint32_t>(index) << 8) | sub;
}
uint32_t key(const SubObject& s) noexcept { return key(s.index(), s.sub()); }

std::string hex_index(uint16_t index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04X", static_cast<unsigned>(index));
  return buf;
}

[[noreturn]] void fail(uint16_t index, const std::string& what) {
  throw std::invalid_argument("object " + hex_index(index) + ": " + what);
}

bool integer_range(DataType t, int64_t& lo, int64_t& hi) noexcept {
  switch (t) {
    case DataType::boolean:
      lo = 0;
      hi = 1;
      return true;
    case DataType::integer8:
      lo = INT8_MIN;
      hi = INT8_MAX;
      return true;
    case DataType::integer16:
      lo = INT16_MIN;
      hi = INT16_MAX;
      return true;
    case DataType::integer32:
      lo = INT32_MIN;
      hi = INT32_MAX;
      return true;
    case DataType::unsigned8:
      lo = 0;
      hi = UINT8_MAX;
      return true;
    case DataType::unsigned16:
      lo = 0;
      hi = UINT16_MAX;
      return true;
    case DataType::unsigned32:
      lo = 0;
      hi = UINT32_MAX;
      return true;
    default:
      return false;
  }
}

}  // namespace

uint32_t SubObject::as_u32() const noexcept {
  if (!is_numeric(type_)) return 0;
  return detail::load_le(value());
}

double decode_numeric(DataType type, std::span<const uint8_t> bytes) noexcept {
  const std::size_t n = type_size(type);
  if (n == 0 || bytes.size() < n) return 0.0;
  const uint32_t raw = detail::load_le(bytes.first(n));
  switch (type) {
    case DataType::boolean:
    case DataType::unsigned8:
    case DataType::unsigned16:
    case DataType::unsigned32:
      return static_cast<double>(raw);
    case DataType::integer8:
      return static_cast<double>(static_cast<int8_t>(static_cast<uint8_t>(raw)));
    case DataType::integer16:
      return static_cast<double>(static_cast<int16_t>(static_cast<uint16_t>(raw)));
    case DataType::integer32:
      return static_cast<double>(static_cast<int32_t>(raw));
    case DataType::real32:
      return static_cast<double>(std::bit_cast<float>(raw));
    default:
      return 0.0;
  }
}

std::optional<std::vector<uint8_t>> encode_integer(DataType type, int64_t v) {
  int64_t lo = 0, hi = 0;
  if (!integer_range(type, lo, hi) || v < lo || v > hi) return std::nullopt;
  std::vector<uint8_t> out(type_size(type));
  detail::store_le(out, static_cast<uint32_t>(static_cast<uint64_t>(v)));
  return out;
}

std::optional<std::vector<uint8_t>> encode_numeric(DataType type, double v) {
  if (type == DataType::real32) {
    if (!std::isfinite(v)) return std::nullopt;
    std::vector<uint8_t> out(4);
    detail::store_le(out, std::bit_cast<uint32_t>(static_cast<float>(v)));
    return out;
  }
  if (!std::isfinite(v) || std::trunc(v) != v || std::fabs(v) > 9.0e15) return std::nullopt;
  return encode_integer(type, static_cast<int64_t>(v));
}

void ObjectDictionary::add(uint16_t index, std::string name, ObjectType type,
                           std::vector<SubObjectSpec> subs) {
  if (frozen_) throw std::logic_error("object " + hex_index(index) + ": dictionary is frozen");
  if (index == 0) fail(index, "index 0 is not an object");
  if (object_at(index) != nullptr) fail(index, "defined twice");
  if (subs.empty()) fail(index, "has no sub-objects");
  std::sort(subs.begin(), subs.end(),
            [](const SubObjectSpec& a, const SubObjectSpec& b) { return a.sub < b.sub; });
  for (std::size_t i = 1; i < subs.size(); ++i) {
    if (subs[i].sub == subs[i - 1].sub) {
      fail(index, "sub-index " + std::to_string(subs[i].sub) + " defined twice");
    }
  }
  if ((type == ObjectType::var || type == ObjectType::domain) &&
      (subs.size() != 1 || subs[0].sub != 0)) {
    fail(index, "a VAR/DOMAIN object has exactly one sub-object, sub-index 0");
  }
  if ((type == ObjectType::array || type == ObjectType::record) &&
      (subs[0].sub != 0 || subs[0].type != DataType::unsigned8)) {
    fail(index, "an ARRAY/RECORD needs sub-index 0 of type UNSIGNED8 (highest sub-index)");
  }

  std::vector<SubObject> built;
  built.reserve(subs.size());
  for (auto& spec : subs) {
    const std::string where = "sub-index " + std::to_string(spec.sub) + " (" + spec.name + ")";
    SubObject s;
    s.index_ = index;
    s.sub_ = spec.sub;
    s.type_ = spec.type;
    s.access_ = spec.access;
    s.pdo_mappable_ = spec.pdo_mappable;
    s.name_ = std::move(spec.name);
    s.low_ = spec.low_limit;
    s.high_ = spec.high_limit;
    const std::size_t fixed = type_size(spec.type);
    if (fixed != 0) {
      if (spec.default_value.empty()) spec.default_value.assign(fixed, 0);
      if (spec.default_value.size() != fixed) {
        fail(index, where + ": default has " + std::to_string(spec.default_value.size()) +
                        " bytes, type needs " + std::to_string(fixed));
      }
      const double d = decode_numeric(spec.type, spec.default_value);
      if ((s.low_ && d < *s.low_) || (s.high_ && d > *s.high_)) {
        fail(index, where + ": default outside [LowLimit, HighLimit]");
      }
      if (s.low_ && s.high_ && *s.low_ > *s.high_) fail(index, where + ": LowLimit > HighLimit");
      s.value_.assign(fixed, 0);
    } else {
      if (s.low_ || s.high_) fail(index, where + ": limits on a non-numeric type");
      std::size_t cap = spec.capacity;
      if (cap == 0) cap = std::max(spec.default_value.size(), kDefaultStringCapacity);
      if (spec.default_value.size() > cap) fail(index, where + ": default longer than capacity");
      s.value_.assign(cap, 0);
    }
    s.default_ = std::move(spec.default_value);
    std::copy(s.default_.begin(), s.default_.end(), s.value_.begin());
    s.size_ = s.default_.size();
    built.push_back(std::move(s));
  }

  Object o;
  o.index_ = index;
  o.name_ = std::move(name);
  o.type_ = type;
  const auto opos = std::lower_bound(objects_.begin(), objects_.end(), index,
                                     [](const Object& a, uint16_t i) { return a.index_ < i; });
  objects_.insert(opos, std::move(o));
  const auto spos = std::lower_bound(subs_.begin(), subs_.end(), key(index, 0),
                                     [](const SubObject& a, uint32_t k) { return key(a) < k; });
  subs_.insert(spos, std::make_move_iterator(built.begin()), std::make_move_iterator(built.end()));
  reindex();
}

void ObjectDictionary::add_var(uint16_t index, std::string name, DataType type, Access access,
                               double default_value, bool pdo_mappable,
                               std::optional<double> low_limit, std::optional<double> high_limit) {
  auto bytes = encode_numeric(type, default_value);
  if (!bytes)
    fail(index, "default value not representable as " + std::string(data_type_name(type)));
  SubObjectSpec s;
  s.sub = 0;
  s.name = name;
  s.type = type;
  s.access = access;
  s.pdo_mappable = pdo_mappable;
  s.default_value = std::move(*bytes);
  s.low_limit = low_limit;
  s.high_limit = high_limit;
  std::vector<SubObjectSpec> v;
  v.push_back(std::move(s));
  add(index, std::move(name), ObjectType::var, std::move(v));
}

void ObjectDictionary::reindex() {
  std::size_t pos = 0;
  for (auto& o : objects_) {
    while (pos < subs_.size() && subs_[pos].index_ < o.index_) ++pos;
    o.first_ = pos;
    std::size_t n = 0;
    while (pos + n < subs_.size() && subs_[pos + n].index_ == o.index_) ++n;
    o.count_ = n;
    pos += n;
  }
}

void ObjectDictionary::set_write_hook(uint16_t index, WriteHook hook) {
  const auto it = std::lower_bound(objects_.begin(), objects_.end(), index,
                                   [](const Object& a, uint16_t i) { return a.index_ < i; });
  if (it == objects_.end() || it->index_ != index) fail(index, "no such object for a write hook");
  it->hook_ = std::move(hook);
}

const Object* ObjectDictionary::object_at(uint16_t index) const noexcept {
  const auto it = std::lower_bound(objects_.begin(), objects_.end(), index,
                                   [](const Object& a, uint16_t i) { return a.index_ < i; });
  return (it == objects_.end() || it->index_ != index) ? nullptr : &*it;
}

const Object* ObjectDictionary::find_object(uint16_t index) const noexcept {
  return object_at(index);
}

const SubObject* ObjectDictionary::find(uint16_t index, uint8_t sub) const noexcept {
  const uint32_t k = key(index, sub);
  const auto it = std::lower_bound(subs_.begin(), subs_.end(), k,
                                   [](const SubObject& a, uint32_t kk) { return key(a) < kk; });
  return (it == subs_.end() || key(*it) != k) ? nullptr : &*it;
}

SubObject* ObjectDictionary::find_mut(uint16_t index, uint8_t sub) noexcept {
  return const_cast<SubObject*>(std::as_const(*this).find(index, sub));
}

std::span<const SubObject> ObjectDictionary::subs_of(const Object& o) const noexcept {
  return std::span<const SubObject>(subs_).subspan(o.first_, o.count_);
}

std::size_t ObjectDictionary::max_value_size() const noexcept {
  std::size_t m = 0;
  for (const auto& s : subs_) m = std::max(m, s.capacity());
  return m;
}

ReadResult ObjectDictionary::read(uint16_t index, uint8_t sub, WriteOrigin origin) const noexcept {
  const SubObject* s = find(index, sub);
  if (s == nullptr) {
    return {object_at(index) == nullptr ? AbortCode::no_object : AbortCode::no_sub, {}};
  }
  if (origin == WriteOrigin::sdo && !readable(s->access())) return {AbortCode::write_only, {}};
  return {AbortCode::none, s->value()};
}

AbortCode ObjectDictionary::write(uint16_t index, uint8_t sub, std::span<const uint8_t> data,
                                  WriteOrigin origin) noexcept {
  SubObject* s = find_mut(index, sub);
  if (s == nullptr) return object_at(index) == nullptr ? AbortCode::no_object : AbortCode::no_sub;
  if (origin == WriteOrigin::sdo && !writable(s->access_)) return AbortCode::read_only;
  const std::size_t fixed = type_size(s->type_);
  if (fixed != 0) {
    if (data.size() != fixed) return AbortCode::length_mismatch;
    const double v = decode_numeric(s->type_, data);
    if (s->type_ == DataType::boolean && data[0] > 1) return AbortCode::value_range;
    if ((s->low_ && v < *s->low_) || (s->high_ && v > *s->high_)) return AbortCode::value_range;
  } else if (data.size() > s->value_.size()) {
    return AbortCode::length_too_high;
  }
  if (origin != WriteOrigin::local) {
    const Object* o = object_at(index);
    if (o != nullptr && o->hook_) {
      const AbortCode c = o->hook_(WriteRequest{index, sub, data, origin});
      if (c != AbortCode::none) return c;
    }
  }
  std::copy(data.begin(), data.end(), s->value_.begin());
  s->size_ = data.size();
  return AbortCode::none;
}

void ObjectDictionary::restore_defaults(uint16_t first, uint16_t last) noexcept {
  for (auto& s : subs_) {
    if (s.index_ < first || s.index_ > last) continue;
    std::copy(s.default_.begin(), s.default_.end(), s.value_.begin());
    s.size_ = s.default_.size();
  }
}

}  // namespace hil::canopen
