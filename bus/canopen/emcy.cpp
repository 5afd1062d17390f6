#include "bus/canopen/emcy.hpp"

#include <stdexcept>

namespace hil::canopen {

can_frame encode_emcy(uint32_t cob_id, uint16_t error_code, uint8_t error_register,
                      std::span<const uint8_t, 5> manufacturer) noexcept {
  can_frame f = make_frame(cob_id & CAN_SFF_MASK, 8);
  f.data[0] = static_cast<uint8_t>(error_code);
  f.data[1] = static_cast<uint8_t>(error_code >> 8);
  f.data[2] = error_register;
  for (std::size_t i = 0; i < 5; ++i) f.data[3 + i] = manufacturer[i];
  return f;
}

std::optional<EmcyMessage> decode_emcy(const can_frame& f) noexcept {
  if (!is_plain_frame(f) || f.can_id <= kEmcyBase || f.can_id > kEmcyBase + 127 || f.can_dlc != 8) {
    return std::nullopt;
  }
  EmcyMessage m;
  m.node_id = static_cast<uint8_t>(f.can_id - kEmcyBase);
  m.error_code = static_cast<uint16_t>(f.data[0] | (f.data[1] << 8));
  m.error_register = f.data[2];
  for (std::size_t i = 0; i < 5; ++i) m.manufacturer[i] = f.data[3 + i];
  return m;
}

EmcyProducer::EmcyProducer(ObjectDictionary& od, uint8_t node_id, std::size_t max_active,
                           std::size_t max_deferred)
    : od_(od), node_id_(node_id), active_(max_active), deferred_(max_deferred) {
  const SubObject* reg = od_.find(0x1001, 0);
  if (reg == nullptr || reg->type() != DataType::unsigned8) {
    throw std::invalid_argument("object 0x1001 (error register, UNSIGNED8) is required");
  }
  cob_id_sub_ = od_.find(0x1014, 0);
  inhibit_sub_ = od_.find(0x1015, 0);
  if (const Object* o = od_.find_object(0x1003)) {
    const auto subs = od_.subs_of(*o);
    for (const auto& s : subs) {
      if (s.sub() != 0 && s.type() != DataType::unsigned32) {
        throw std::invalid_argument("object 0x1003: entries must be UNSIGNED32");
      }
    }
    history_len_ = subs.size() - 1;
    od_.set_write_hook(0x1003, [this](const WriteRequest& r) {
      if (r.sub != 0) return AbortCode::read_only;
      if (r.data.size() != 1 || r.data[0] != 0) return AbortCode::value_range;
      for (std::size_t i = 1; i <= history_len_; ++i) {
        (void)od_.set<uint32_t>(0x1003, static_cast<uint8_t>(i), 0);
      }
      return AbortCode::none;
    });
  }
}

uint32_t EmcyProducer::cob_id() const noexcept {
  return cob_id_sub_ != nullptr ? cob_id_sub_->as_u32() : kEmcyBase + node_id_;
}

bool EmcyProducer::active(uint16_t code) const noexcept {
  for (std::size_t i = 0; i < n_active_; ++i) {
    if (active_[i].code == code) return true;
  }
  return false;
}

void EmcyProducer::recompute() noexcept {
  uint8_t reg = 0;
  for (std::size_t i = 0; i < n_active_; ++i) reg = static_cast<uint8_t>(reg | active_[i].bits);
  if (n_active_ > 0) reg = static_cast<uint8_t>(reg | emcy::kRegGeneric);
  register_ = reg;
  (void)od_.set<uint8_t>(0x1001, 0, reg);
}

void EmcyProducer::refresh_register() noexcept { recompute(); }

void EmcyProducer::push_history(uint16_t code) noexcept {
  if (history_len_ == 0) return;
  for (std::size_t i = history_len_; i > 1; --i) {
    const auto older = od_.get<uint32_t>(0x1003, static_cast<uint8_t>(i - 1));
    (void)od_.set<uint32_t>(0x1003, static_cast<uint8_t>(i), older.value_or(0));
  }
  (void)od_.set<uint32_t>(0x1003, 1, code);
  const uint8_t n = od_.get<uint8_t>(0x1003, 0).value_or(0);
  if (n < history_len_) (void)od_.set<uint8_t>(0x1003, 0, static_cast<uint8_t>(n + 1));
}

void EmcyProducer::send(uint16_t code, uint8_t reg, std::span<const uint8_t, 5> mfr, int64_t now_ns,
                        bool allowed, FrameQueue& out) noexcept {
  const uint32_t id = cob_id();
  if (!allowed || (id & kCobIdInvalid) != 0) return;
  const int64_t inhibit_ns =
      inhibit_sub_ != nullptr ? static_cast<int64_t>(inhibit_sub_->as_u32()) * 100 * kNsPerUs : 0;
  if (any_sent_ && inhibit_ns > 0 && (now_ns - last_sent_ns_ < inhibit_ns || !deferred_.empty())) {
    Deferred d{code, reg, {}};
    for (std::size_t i = 0; i < 5; ++i) d.mfr[i] = mfr[i];
    deferred_.push(d);
    return;
  }
  out.push(encode_emcy(id, code, reg, mfr));
  any_sent_ = true;
  last_sent_ns_ = now_ns;
  ++sent_;
}

bool EmcyProducer::raise(uint16_t code, uint8_t bits, std::span<const uint8_t> mfr, int64_t now_ns,
                         bool allowed, FrameQueue& out) noexcept {
  bool stored = true;
  if (!active(code)) {
    if (n_active_ < active_.size()) {
      active_[n_active_++] = Active{code, bits};
    } else {
      stored = false;
    }
  }
  recompute();
  // Bit 0 is set for every error even when the active list overflowed.
  const auto reg = static_cast<uint8_t>(register_ | bits | emcy::kRegGeneric);
  push_history(code);
  std::array<uint8_t, 5> m{};
  for (std::size_t i = 0; i < mfr.size() && i < 5; ++i) m[i] = mfr[i];
  send(code, reg, m, now_ns, allowed, out);
  return stored;
}

bool EmcyProducer::clear(uint16_t code, int64_t now_ns, bool allowed, FrameQueue& out) noexcept {
  for (std::size_t i = 0; i < n_active_; ++i) {
    if (active_[i].code != code) continue;
    active_[i] = active_[n_active_ - 1];
    --n_active_;
    recompute();
    const std::array<uint8_t, 5> m{};
    send(emcy::kNoError, register_, m, now_ns, allowed, out);
    return true;
  }
  return false;
}

void EmcyProducer::on_tick(int64_t now_ns, bool allowed, FrameQueue& out) noexcept {
  if (deferred_.empty()) return;
  if (!allowed) {
    deferred_.clear();
    return;
  }
  const int64_t inhibit_ns =
      inhibit_sub_ != nullptr ? static_cast<int64_t>(inhibit_sub_->as_u32()) * 100 * kNsPerUs : 0;
  if (now_ns - last_sent_ns_ < inhibit_ns) return;
  Deferred d{};
  (void)deferred_.pop(d);
  const uint32_t id = cob_id();
  if ((id & kCobIdInvalid) != 0) return;
  out.push(encode_emcy(id, d.code, d.reg, d.mfr));
  last_sent_ns_ = now_ns;
  ++sent_;
}

void EmcyProducer::reset() noexcept {
  n_active_ = 0;
  deferred_.clear();
  any_sent_ = false;
  recompute();
}

}  // namespace hil::canopen
