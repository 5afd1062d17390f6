#pragma once
/// @file object_dictionary.hpp
/// The object dictionary (CiA 301 §7.4): objects at a 16-bit index, each with sub-objects at an
/// 8-bit sub-index carrying a data type, an access type, a PDO-mappable flag, a default value,
/// optional low/high limits and the current value, stored as typed little-endian bytes.
///
/// Built at configure time (by code with add(), or from an EDS file, see eds.hpp), then frozen
/// by the Node that owns it. Every access afterwards is a binary search plus a byte copy into
/// storage sized at configure time.
///
/// Writes go through write(), which checks, in this order and with these abort codes:
///   object exists (no_object), sub-index exists (no_sub), access for SDO writes (read_only),
///   length (length_mismatch for fixed-size types, length_too_high beyond a string's capacity),
///   limits and BOOLEAN 0/1 (value_range), then the object's write hook (any code it returns);
/// and commits the bytes only when all pass. Local writes (the device itself) skip the access
/// check and the hook.
///
/// Errors: add() and set_write_hook() throw std::invalid_argument (naming the object in hex)
/// for an inconsistent definition, std::logic_error once frozen. Run-time accessors return
/// AbortCode / std::optional and never throw.
///
/// Real-time note: find(), read(), write(), get(), set() and restore_defaults() do not allocate
/// (hooks are invoked, never copied) and do not block. Not thread-safe.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "bus/canopen/types.hpp"

namespace hil::canopen {

/// Who is writing: an SDO client, a received PDO, or the device application itself.
enum class WriteOrigin : uint8_t { sdo, pdo, local };

/// What a write hook sees: the proposed value, not yet committed.
struct WriteRequest {
  uint16_t index;
  uint8_t sub;
  std::span<const uint8_t>
      data;  ///< proposed value, little-endian, already length- and range-checked
  WriteOrigin origin;
};

/// Called for SDO and PDO writes to the object it is attached to, after the dictionary's own
/// checks and before the value is committed. Return AbortCode::none to accept; any other code
/// refuses the write and is sent to the SDO client (PDO writes count it). Must not allocate or
/// throw when used on the real-time path.
using WriteHook = std::function<AbortCode(const WriteRequest&)>;

/// Definition of one sub-object (configure time).
struct SubObjectSpec {
  uint8_t sub = 0;
  std::string name;
  DataType type = DataType::unsigned8;
  Access access = Access::ro;
  bool pdo_mappable = false;
  std::vector<uint8_t> default_value;  ///< little-endian bytes; empty = zero / empty string
  std::optional<double> low_limit;     ///< inclusive, in the type's units (numeric types only)
  std::optional<double> high_limit;    ///< inclusive
  std::size_t capacity = 0;            ///< strings/domain: max bytes; 0 = max(default, 32)
};

/// Capacity given to strings and domains whose spec leaves it 0 and whose default is shorter.
inline constexpr std::size_t kDefaultStringCapacity = 32;

class SubObject {
 public:
  [[nodiscard]] uint16_t index() const noexcept { return index_; }
  [[nodiscard]] uint8_t sub() const noexcept { return sub_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] DataType type() const noexcept { return type_; }
  [[nodiscard]] Access access() const noexcept { return access_; }
  [[nodiscard]] bool pdo_mappable() const noexcept { return pdo_mappable_; }
  [[nodiscard]] const std::optional<double>& low_limit() const noexcept { return low_; }
  [[nodiscard]] const std::optional<double>& high_limit() const noexcept { return high_; }
  /// Current value (size() bytes).
  [[nodiscard]] std::span<const uint8_t> value() const noexcept { return {value_.data(), size_}; }
  [[nodiscard]] std::span<const uint8_t> default_value() const noexcept { return default_; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return value_.size(); }
  /// Current value as an unsigned integer (numeric types up to 32 bits), 0 otherwise.
  [[nodiscard]] uint32_t as_u32() const noexcept;

 private:
  friend class ObjectDictionary;
  uint16_t index_ = 0;
  uint8_t sub_ = 0;
  DataType type_ = DataType::unsigned8;
  Access access_ = Access::ro;
  bool pdo_mappable_ = false;
  std::string name_;
  std::optional<double> low_, high_;
  std::vector<uint8_t> value_;    // capacity bytes, allocated once
  std::vector<uint8_t> default_;  // default value bytes
  std::size_t size_ = 0;
};

class Object {
 public:
  [[nodiscard]] uint16_t index() const noexcept { return index_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] ObjectType type() const noexcept { return type_; }
  [[nodiscard]] bool has_hook() const noexcept { return static_cast<bool>(hook_); }

 private:
  friend class ObjectDictionary;
  uint16_t index_ = 0;
  std::string name_;
  ObjectType type_ = ObjectType::var;
  WriteHook hook_;
  std::size_t first_ = 0;  // position of its first sub-object in the sorted sub list
  std::size_t count_ = 0;
};

/// Result of read(): the value bytes, valid until the next write to that sub-object.
struct ReadResult {
  AbortCode code = AbortCode::none;
  std::span<const uint8_t> data;
};

class ObjectDictionary {
 public:
  ObjectDictionary() = default;
  ObjectDictionary(const ObjectDictionary&) = delete;
  ObjectDictionary& operator=(const ObjectDictionary&) = delete;
  ObjectDictionary(ObjectDictionary&&) noexcept = default;
  ObjectDictionary& operator=(ObjectDictionary&&) noexcept = default;
  ~ObjectDictionary() = default;

  /// Adds an object. VAR: exactly one sub-object, sub-index 0. ARRAY/RECORD: sub-index 0 present,
  /// UNSIGNED8. Throws std::invalid_argument ("object 0x2001: ...") for an index already present,
  /// index 0, a duplicate sub-index, a default whose length does not fit the type or is outside
  /// the limits, limits on a non-numeric type; std::logic_error once frozen.
  void add(uint16_t index, std::string name, ObjectType type, std::vector<SubObjectSpec> subs);

  /// Shorthand for a numeric VAR; `default_value` is in the type's units (must be representable).
  void add_var(uint16_t index, std::string name, DataType type, Access access,
               double default_value = 0.0, bool pdo_mappable = false,
               std::optional<double> low_limit = std::nullopt,
               std::optional<double> high_limit = std::nullopt);

  /// Attaches `hook` to every sub-object of `index` (replacing a previous one). Throws
  /// std::invalid_argument when the object does not exist. Allowed after freeze() (configure
  /// time of the Node); not on the real-time path (std::function may allocate).
  void set_write_hook(uint16_t index, WriteHook hook);

  /// No more add() after this; SubObject addresses stay stable from here on.
  void freeze() noexcept { frozen_ = true; }
  [[nodiscard]] bool frozen() const noexcept { return frozen_; }

  [[nodiscard]] const Object* find_object(uint16_t index) const noexcept;
  [[nodiscard]] const SubObject* find(uint16_t index, uint8_t sub) const noexcept;
  /// Sub-objects of `o` by ascending sub-index.
  [[nodiscard]] std::span<const SubObject> subs_of(const Object& o) const noexcept;
  [[nodiscard]] const std::vector<Object>& objects() const noexcept { return objects_; }
  [[nodiscard]] std::size_t sub_object_count() const noexcept { return subs_.size(); }
  /// Largest value capacity of any sub-object [bytes] (SDO transfer buffers are sized by it).
  [[nodiscard]] std::size_t max_value_size() const noexcept;

  /// Reads a value; for origin sdo, a wo object gives write_only. no_object / no_sub otherwise.
  [[nodiscard]] ReadResult read(uint16_t index, uint8_t sub, WriteOrigin origin) const noexcept;

  /// Checks and commits a write (see the file comment for the order of checks).
  [[nodiscard]] AbortCode write(uint16_t index, uint8_t sub, std::span<const uint8_t> data,
                                WriteOrigin origin) noexcept;

  /// Typed read of a numeric sub-object whose size is sizeof(T); nullopt if missing or sized
  /// otherwise. T: bool, int8/16/32, uint8/16/32, float.
  template <typename T>
  [[nodiscard]] std::optional<T> get(uint16_t index, uint8_t sub) const noexcept;

  /// Typed local write (origin local: no access check, no hook; length and limits checked).
  template <typename T>
  [[nodiscard]] AbortCode set(uint16_t index, uint8_t sub, T value) noexcept;

  /// Restores the default value of every sub-object with first <= index <= last.
  void restore_defaults(uint16_t first, uint16_t last) noexcept;

 private:
  [[nodiscard]] SubObject* find_mut(uint16_t index, uint8_t sub) noexcept;
  [[nodiscard]] const Object* object_at(uint16_t index) const noexcept;
  void reindex();

  std::vector<Object> objects_;  // sorted by index
  std::vector<SubObject> subs_;  // sorted by (index, sub)
  bool frozen_ = false;
};

// --- Value encoding helpers -------------------------------------------------------------------

/// The numeric value of `bytes` read as `type` (exact for every supported type), 0 for
/// non-numeric types or a short span.
[[nodiscard]] double decode_numeric(DataType type, std::span<const uint8_t> bytes) noexcept;

/// Little-endian bytes of integer `v` as `type` (BOOLEAN: 0/1). nullopt when `v` is outside the
/// type's range or the type is not an integer type. Configure-time (allocates).
[[nodiscard]] std::optional<std::vector<uint8_t>> encode_integer(DataType type, int64_t v);
/// Little-endian bytes of `v` as `type` (integers must be integral and in range, REAL32 any
/// finite value). nullopt otherwise. Configure-time (allocates).
[[nodiscard]] std::optional<std::vector<uint8_t>> encode_numeric(DataType type, double v);

namespace detail {
[[nodiscard]] constexpr uint32_t load_le(std::span<const uint8_t> b) noexcept {
  uint32_t v = 0;
  for (std::size_t i = 0; i < b.size() && i < 4; ++i) v |= static_cast<uint32_t>(b[i]) << (8 * i);
  return v;
}
constexpr void store_le(std::span<uint8_t> b, uint32_t v) noexcept {
  for (std::size_t i = 0; i < b.size() && i < 4; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
}
template <typename T>
inline constexpr bool kOdScalar =
    std::is_same_v<T, bool> || std::is_same_v<T, int8_t> || std::is_same_v<T, int16_t> ||
    std::is_same_v<T, int32_t> || std::is_same_v<T, uint8_t> || std::is_same_v<T, uint16_t> ||
    std::is_same_v<T, uint32_t> || std::is_same_v<T, float>;
}  // namespace detail

template <typename T>
std::optional<T> ObjectDictionary::get(uint16_t index, uint8_t sub) const noexcept {
  static_assert(detail::kOdScalar<T>, "unsupported object dictionary scalar type");
  const SubObject* s = find(index, sub);
  if (s == nullptr || s->size() != sizeof(T) || !is_numeric(s->type())) return std::nullopt;
  const uint32_t raw = detail::load_le(s->value());
  if constexpr (std::is_same_v<T, float>) {
    return std::bit_cast<float>(raw);
  } else if constexpr (std::is_same_v<T, bool>) {
    return raw != 0;
  } else {
    return static_cast<T>(static_cast<std::make_unsigned_t<T>>(raw));
  }
}

template <typename T>
AbortCode ObjectDictionary::set(uint16_t index, uint8_t sub, T value) noexcept {
  static_assert(detail::kOdScalar<T>, "unsupported object dictionary scalar type");
  uint8_t b[sizeof(T)];
  uint32_t raw = 0;
  if constexpr (std::is_same_v<T, float>) {
    raw = std::bit_cast<uint32_t>(value);
  } else if constexpr (std::is_same_v<T, bool>) {
    raw = value ? 1u : 0u;
  } else {
    raw = static_cast<uint32_t>(static_cast<std::make_unsigned_t<T>>(value));
  }
  detail::store_le(b, raw);
  return write(index, sub, b, WriteOrigin::local);
}

}  // namespace hil::canopen
