#include "bus/canopen/heartbeat.hpp"

#include <algorithm>

#include <stdexcept>
#include <string>

namespace hil::canopen {

void HeartbeatProducer::start(int64_t now_ns, uint16_t period_ms) noexcept {
  period_ms_ = period_ms;
  next_ns_ = now_ns + static_cast<int64_t>(period_ms) * kNsPerMs;
}

bool HeartbeatProducer::on_tick(int64_t now_ns, NmtState state, FrameQueue& out) noexcept {
  if (period_ms_ == 0 || now_ns < next_ns_) return false;
  const int64_t period = static_cast<int64_t>(period_ms_) * kNsPerMs;
  next_ns_ += period;
  if (next_ns_ <= now_ns) next_ns_ = now_ns + period;  // stalled past a whole period
  out.push(encode_heartbeat(node_id_, state));
  return true;
}

HeartbeatConsumer::HeartbeatConsumer(std::size_t max_nodes) : entries_(max_nodes) {}

void HeartbeatConsumer::add(uint8_t node_id, uint16_t consumer_ms) {
  if (!valid_node_id(node_id)) {
    throw std::invalid_argument("heartbeat consumer: invalid node id " + std::to_string(node_id));
  }
  if (entry(node_id) != nullptr) {
    throw std::invalid_argument("heartbeat consumer: node " + std::to_string(node_id) +
                                " added twice");
  }
  if (n_ == entries_.size()) {
    throw std::invalid_argument("heartbeat consumer: more than " + std::to_string(entries_.size()) +
                                " nodes");
  }
  entries_[n_++] = Entry{node_id, consumer_ms};
}

bool HeartbeatConsumer::set(uint8_t node_id, uint16_t consumer_ms, bool remove) noexcept {
  if (!valid_node_id(node_id)) return false;
  Entry* e = entry(node_id);
  if (remove) {
    if (e != nullptr) {
      *e = entries_[n_ - 1];
      --n_;
    }
    return true;
  }
  if (e != nullptr) {
    e->consumer_ms = consumer_ms;
    e->timed_out = false;
    return true;
  }
  if (n_ == entries_.size()) return false;
  entries_[n_++] = Entry{node_id, consumer_ms};
  return true;
}

HeartbeatConsumer::Entry* HeartbeatConsumer::entry(uint8_t node_id) noexcept {
  for (std::size_t i = 0; i < n_; ++i) {
    if (entries_[i].node_id == node_id) return &entries_[i];
  }
  return nullptr;
}
const HeartbeatConsumer::Entry* HeartbeatConsumer::entry(uint8_t node_id) const noexcept {
  return const_cast<HeartbeatConsumer*>(this)->entry(node_id);
}

RxResult HeartbeatConsumer::on_frame(const can_frame& f, int64_t now_ns,
                                     HeartbeatEventQueue& events) noexcept {
  if ((f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) != 0 ||
      !is_heartbeat_id(f.can_id & CAN_SFF_MASK)) {
    return RxResult::ignored;
  }
  Entry* e = entry(static_cast<uint8_t>((f.can_id & CAN_SFF_MASK) - kHeartbeatBase));
  if (e == nullptr) return RxResult::ignored;
  const auto hb = decode_heartbeat(f);
  if (!hb) return RxResult::rejected;

  const NmtState previous = e->state;
  const bool was_seen = e->seen;
  e->seen = true;
  e->heard_ns = now_ns;
  if (hb->state == NmtState::initialising) {
    // Boot-up: the node entered pre-operational; wait for its first heartbeat to monitor it.
    e->state = NmtState::pre_operational;
    e->monitoring = false;
    e->timed_out = false;
    e->last_ns = now_ns;
    events.push({HeartbeatEventKind::boot_up, e->node_id, e->state, previous, now_ns, 0});
    return RxResult::handled;
  }
  if (e->timed_out) {
    const int64_t deadline = e->last_ns + static_cast<int64_t>(e->consumer_ms) * kNsPerMs;
    events.push(
        {HeartbeatEventKind::resumed, e->node_id, hb->state, previous, now_ns, now_ns - deadline});
    e->timed_out = false;
  }
  if (!was_seen || hb->state != previous) {
    events.push({HeartbeatEventKind::state_changed, e->node_id, hb->state, previous, now_ns, 0});
  }
  e->state = hb->state;
  e->monitoring = true;
  e->last_ns = now_ns;
  return RxResult::handled;
}

void HeartbeatConsumer::on_tick(int64_t now_ns, HeartbeatEventQueue& events) noexcept {
  if (stall_guard_ns_ > 0 && last_tick_ns_ > 0 && now_ns - last_tick_ns_ > stall_guard_ns_) {
    const int64_t unwatched = now_ns - last_tick_ns_;
    ++stalls_;
    for (std::size_t i = 0; i < n_; ++i) {
      if (entries_[i].monitoring) entries_[i].last_ns = std::min(now_ns, entries_[i].last_ns + unwatched);
    }
  }
  last_tick_ns_ = now_ns;
  for (std::size_t i = 0; i < n_; ++i) {
    Entry& e = entries_[i];
    if (!e.monitoring || e.timed_out || e.consumer_ms == 0) continue;
    const int64_t deadline = e.last_ns + static_cast<int64_t>(e.consumer_ms) * kNsPerMs;
    if (now_ns <= deadline) continue;
    e.timed_out = true;
    ++timeouts_;
    events.push(
        {HeartbeatEventKind::timeout, e.node_id, e.state, e.state, now_ns, now_ns - deadline});
  }
}

std::optional<NmtState> HeartbeatConsumer::state(uint8_t node_id) const noexcept {
  const Entry* e = entry(node_id);
  if (e == nullptr || !e->seen) return std::nullopt;
  return e->state;
}

bool HeartbeatConsumer::timed_out(uint8_t node_id) const noexcept {
  const Entry* e = entry(node_id);
  return e != nullptr && e->timed_out;
}

std::optional<int64_t> HeartbeatConsumer::last_heard_ns(uint8_t node_id) const noexcept {
  const Entry* e = entry(node_id);
  if (e == nullptr || !e->seen) return std::nullopt;
  return e->heard_ns;
}

}  // namespace hil::canopen
