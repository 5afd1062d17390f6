#include "bus/can/fault_channel.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>

#include "bus/can/clock.hpp"
#include "bus/can/frame.hpp"

namespace hil::can {
namespace {

constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

std::uint32_t frame_id(const can_frame& f) noexcept {
  return (f.can_id & CAN_EFF_FLAG) != 0 ? f.can_id & CAN_EFF_MASK : f.can_id & CAN_SFF_MASK;
}

// fraction of 2^64, saturating: a draw below it hits.
bool hits(std::uint64_t draw, double fraction) noexcept {
  if (fraction >= 1.0) return true;
  if (fraction <= 0.0) return false;
  return static_cast<double>(draw) < std::ldexp(fraction, 64);
}

}  // namespace

std::uint64_t fault_draw(std::uint64_t seed, std::uint8_t dir, std::uint32_t id, std::uint64_t n,
                         std::uint32_t draw) noexcept {
  std::uint64_t x = splitmix64(seed ^ (static_cast<std::uint64_t>(dir) << 62));
  x = splitmix64(x ^ id);
  x = splitmix64(x ^ n);
  return splitmix64(x ^ draw);
}

bool fault_rule_matches(const FrameFaultRule& rule, const can_frame& f) noexcept {
  if (rule.id_count == 0) return true;
  const std::uint32_t id = frame_id(f);
  bool listed = false;
  for (std::size_t i = 0; i < rule.id_count && i < kMaxFaultRuleIds; ++i) listed |= rule.ids[i] == id;
  return listed != rule.invert_ids;
}

std::size_t corrupt_payload(can_frame& f, std::uint8_t bits, std::uint64_t seed, std::uint8_t dir,
                            std::uint64_t n) noexcept {
  const std::size_t avail = 8u * std::min<std::size_t>(f.can_dlc, 8);
  const std::size_t want = std::min<std::size_t>(bits, avail);
  std::uint64_t flipped = 0;  // bit positions already flipped (avail <= 64)
  std::size_t done = 0;
  for (std::uint32_t draw = 1; done < want; ++draw) {
    const auto pos = static_cast<std::size_t>(fault_draw(seed, dir, frame_id(f), n, draw) % avail);
    if ((flipped >> pos) & 1u) continue;  // distinct positions; terminates since want <= avail
    flipped |= std::uint64_t{1} << pos;
    f.data[pos / 8] ^= static_cast<std::uint8_t>(1u << (pos % 8));
    ++done;
  }
  return done;
}

FaultChannel::FaultChannel(std::unique_ptr<Channel> inner, Clock clock)
    : inner_(std::move(inner)), clock_(clock != nullptr ? clock : &monotonic_ns) {}

FaultChannel::~FaultChannel() = default;

int FaultChannel::add_rule(const FrameFaultRule& rule) noexcept {
  const bool ok = std::isfinite(rule.fraction) && rule.fraction >= 0.0 && rule.fraction <= 1.0 &&
                  rule.delay_ns >= 0 && rule.bits > 0 && (rule.directions & kBothDirections) != 0 &&
                  rule.id_count <= kMaxFaultRuleIds;
  if (!ok) return -1;
  std::lock_guard lock(mu_);
  for (std::size_t i = 0; i < rules_.size(); ++i) {
    if (rules_[i].active) continue;
    rules_[i].rule = rule;
    for (auto& d : rules_[i].seen) d.fill(0);
    rules_[i].active = true;
    ++active_;
    return static_cast<int>(i);
  }
  return -1;
}

void FaultChannel::remove_rule(int slot) noexcept {
  if (slot < 0 || static_cast<std::size_t>(slot) >= rules_.size()) return;
  std::lock_guard lock(mu_);
  if (!rules_[static_cast<std::size_t>(slot)].active) return;
  rules_[static_cast<std::size_t>(slot)].active = false;
  --active_;
}

std::size_t FaultChannel::active_rules() const noexcept {
  std::lock_guard lock(mu_);
  return active_;
}

FaultChannelStats FaultChannel::fault_stats() const noexcept {
  std::lock_guard lock(mu_);
  return stats_;
}

FaultChannel::Verdict FaultChannel::judge(can_frame& f, std::uint8_t dir, std::int64_t now,
                                          std::int64_t& due_ns) noexcept {
  if (active_ == 0) return Verdict::pass;
  const std::size_t d = dir == kTx ? 0 : 1;
  const std::uint32_t id = frame_id(f);
  Verdict v = Verdict::pass;
  std::int64_t delay = 0;
  for (auto& s : rules_) {
    if (!s.active || (s.rule.directions & dir) == 0 || !fault_rule_matches(s.rule, f)) continue;
    const std::uint64_t n = s.seen[d][id & 0x7FF]++;
    if (!hits(fault_draw(s.rule.seed, dir, id, n, 0), s.rule.fraction)) continue;
    switch (s.rule.kind) {
      case FrameFaultKind::drop:
        ++stats_.dropped;
        return Verdict::drop;  // nothing else matters for a lost frame
      case FrameFaultKind::corrupt:
        if (corrupt_payload(f, s.rule.bits, s.rule.seed, dir, n) > 0) ++stats_.corrupted;
        break;
      case FrameFaultKind::delay:
        delay = std::max(delay, s.rule.delay_ns);
        v = Verdict::hold;
        break;
    }
  }
  if (v == Verdict::hold) {
    ++stats_.delayed;
    due_ns = now + delay;
  }
  return v;
}

bool FaultChannel::hold(HeldQueue& q, const RxFrame& f, std::int64_t due_ns) noexcept {
  if (q.count >= q.slots.size()) {
    ++stats_.overflowed;
    return false;
  }
  for (auto& h : q.slots) {
    if (h.used) continue;
    h = Held{f, due_ns, order_++, true};
    q.next_due_ns = q.count == 0 ? due_ns : std::min(q.next_due_ns, due_ns);
    ++q.count;
    return true;
  }
  return false;
}

bool FaultChannel::take_due(HeldQueue& q, std::int64_t now, RxFrame& out) noexcept {
  if (q.count == 0 || q.next_due_ns > now) return false;
  Held* best = nullptr;
  std::int64_t next = 0;
  bool have_next = false;
  for (auto& h : q.slots) {
    if (!h.used) continue;
    if (h.due_ns <= now && (best == nullptr || h.order < best->order)) {
      if (best != nullptr) {
        next = have_next ? std::min(next, best->due_ns) : best->due_ns;
        have_next = true;
      }
      best = &h;
    } else {
      next = have_next ? std::min(next, h.due_ns) : h.due_ns;
      have_next = true;
    }
  }
  if (best == nullptr) return false;
  out = best->frame;
  best->used = false;
  --q.count;
  q.next_due_ns = have_next ? next : 0;
  return true;
}

void FaultChannel::release_tx(std::int64_t now) noexcept {
  RxFrame r{};
  while (take_due(held_tx_, now, r)) (void)inner_->send(r.frame);
}

Status FaultChannel::send(const can_frame& f) noexcept {
  if (!frame_valid(f)) return Status::invalid;
  const std::int64_t now = clock_();
  std::lock_guard lock(mu_);
  release_tx(now);
  can_frame g = f;
  std::int64_t due = 0;
  switch (judge(g, kTx, now, due)) {
    case Verdict::drop:
      return Status::ok;  // the sender cannot tell: the frame was lost after it let go of it
    case Verdict::hold:
      (void)hold(held_tx_, RxFrame{g, now}, due);
      return Status::ok;
    case Verdict::pass:
      break;
  }
  return inner_->send(g);
}

Status FaultChannel::receive(RxFrame& out, int timeout_ms) noexcept {
  const std::int64_t start = clock_();
  const std::int64_t deadline = timeout_ms < 0 ? INT64_MAX : start + std::int64_t{timeout_ms} * 1'000'000;
  for (;;) {
    const std::int64_t now = clock_();
    int slice = timeout_ms < 0 ? -1 : static_cast<int>(std::max<std::int64_t>(0, (deadline - now) / 1'000'000));
    {
      std::lock_guard lock(mu_);
      release_tx(now);
      if (take_due(held_rx_, now, out)) return Status::ok;
      // Wake in time for the next held frame (either direction) to fall due.
      if (held_rx_.count > 0 || held_tx_.count > 0) slice = slice < 0 ? 1 : std::min(slice, 1);
    }
    RxFrame r{};
    const Status st = inner_->receive(r, slice);
    if (st == Status::ok) {
      std::lock_guard lock(mu_);
      std::int64_t due = 0;
      const std::int64_t at = clock_();
      switch (judge(r.frame, kRx, at, due)) {
        case Verdict::pass:
          out = r;
          return Status::ok;
        case Verdict::drop:
          break;
        case Verdict::hold:
          r.t_ns += due - at;  // stamped when it arrives, late
          (void)hold(held_rx_, r, due);
          break;
      }
    } else if (st != Status::timeout) {
      return st;
    }
    if (timeout_ms >= 0 && clock_() >= deadline) {
      // One last look: a held frame may have fallen due during the slice.
      std::lock_guard lock(mu_);
      return take_due(held_rx_, clock_(), out) ? Status::ok : Status::timeout;
    }
  }
}

}  // namespace hil::can
