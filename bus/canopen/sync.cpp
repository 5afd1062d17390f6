#include "bus/canopen/sync.hpp"

namespace hil::canopen {

can_frame encode_sync(uint32_t cob_id, uint8_t counter) noexcept {
  can_frame f = make_frame(cob_id & CAN_SFF_MASK, counter != 0 ? 1 : 0);
  f.data[0] = counter;
  return f;
}

std::optional<uint8_t> decode_sync(const can_frame& f, uint32_t cob_id) noexcept {
  if (!is_plain_frame(f) || f.can_id != (cob_id & CAN_SFF_MASK) || f.can_dlc > 1) {
    return std::nullopt;
  }
  if (f.can_dlc == 0) return uint8_t{0};
  if (f.data[0] == 0 || f.data[0] > 240) return std::nullopt;
  return f.data[0];
}

void SyncProducer::configure(uint32_t cob_id, uint32_t period_us, uint8_t overflow) noexcept {
  if (overflow == 1) overflow = 0;
  if (overflow > 240) overflow = 240;
  cob_id &= CAN_SFF_MASK;
  if (cob_id == cob_id_ && period_us == period_us_ && overflow == overflow_) return;
  cob_id_ = cob_id;
  period_us_ = period_us;
  overflow_ = overflow;
  next_counter_ = 1;  // the next due time is kept: a new period applies from the SYNC after it
}

void SyncProducer::start(int64_t now_ns) noexcept {
  running_ = true;
  next_counter_ = 1;
  next_ns_ = now_ns + static_cast<int64_t>(period_us_) * kNsPerUs;
}

void SyncProducer::produce(FrameQueue& out) noexcept {
  uint8_t counter = 0;
  if (overflow_ >= 2) {
    counter = next_counter_;
    next_counter_ = counter >= overflow_ ? 1 : static_cast<uint8_t>(counter + 1);
  }
  last_counter_ = counter;
  ++produced_;
  out.push(encode_sync(cob_id_, counter));
}

bool SyncProducer::on_tick(int64_t now_ns, FrameQueue& out) noexcept {
  if (!running_ || period_us_ == 0 || now_ns < next_ns_) return false;
  const int64_t period = static_cast<int64_t>(period_us_) * kNsPerUs;
  next_ns_ += period;
  if (next_ns_ <= now_ns) {
    const int64_t behind = (now_ns - next_ns_) / period + 1;
    missed_ += static_cast<uint64_t>(behind);
    next_ns_ = now_ns + period;
  }
  produce(out);
  return true;
}

}  // namespace hil::canopen
