#include <algorithm>

#include "bus/canopen/sdo.hpp"

namespace hil::canopen {

using sdo::frame_index;
using sdo::frame_u32;
using sdo::put_mux;

can_frame encode_sdo_abort(uint32_t cob_id, uint16_t index, uint8_t sub, AbortCode code) noexcept {
  can_frame f = make_frame(cob_id & CAN_SFF_MASK, 8);
  f.data[0] = 0x80;
  put_mux(f, index, sub);
  detail::store_le(std::span<uint8_t>(f.data + 4, 4), static_cast<uint32_t>(code));
  return f;
}

SdoServer::SdoServer(ObjectDictionary& od, uint8_t node_id, int64_t timeout_ns)
    : od_(od),
      timeout_ns_(timeout_ns),
      rx_id_(kSdoRxBase + node_id),
      tx_id_(kSdoTxBase + node_id),
      buffer_(std::max<std::size_t>(od.max_value_size(), 8)) {}

void SdoServer::set_cob_ids(uint32_t rx_cob_id, uint32_t tx_cob_id) noexcept {
  rx_id_ = rx_cob_id & CAN_SFF_MASK;
  tx_id_ = tx_cob_id & CAN_SFF_MASK;
  state_ = State::idle;
}

void SdoServer::respond(const can_frame& f, FrameQueue& out) noexcept { out.push(f); }

void SdoServer::abort(uint16_t index, uint8_t sub, AbortCode code, FrameQueue& out) noexcept {
  out.push(encode_sdo_abort(tx_id_, index, sub, code));
  ++counters_.aborts_sent;
  last_abort_ = code;
  state_ = State::idle;
}

RxResult SdoServer::on_frame(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept {
  if ((f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) != 0 || (f.can_id & CAN_SFF_MASK) != rx_id_) {
    return RxResult::ignored;
  }
  if ((f.can_id & CAN_RTR_FLAG) != 0 || f.can_dlc != 8) {
    ++counters_.rejected;
    return RxResult::rejected;
  }
  ++counters_.requests;
  const uint8_t cs = static_cast<uint8_t>(f.data[0] >> 5);
  switch (cs) {
    case sdo::kCsAbort:
      if (state_ != State::idle) {
        ++counters_.aborts_received;
        last_abort_ = static_cast<AbortCode>(frame_u32(f));
      }
      state_ = State::idle;
      break;
    case sdo::kCcsInitiateDownload:
      if (state_ != State::idle) {
        abort(index_, sub_, AbortCode::invalid_command, out);
        break;
      }
      initiate_download(f, now_ns, out);
      break;
    case sdo::kCcsDownloadSegment:
      if (state_ != State::downloading) {
        abort(state_ == State::idle ? 0 : index_, state_ == State::idle ? 0 : sub_,
              AbortCode::invalid_command, out);
        break;
      }
      download_segment(f, now_ns, out);
      break;
    case sdo::kCcsInitiateUpload:
      if (state_ != State::idle) {
        abort(index_, sub_, AbortCode::invalid_command, out);
        break;
      }
      initiate_upload(f, now_ns, out);
      break;
    case sdo::kCcsUploadSegment:
      if (state_ != State::uploading) {
        abort(state_ == State::idle ? 0 : index_, state_ == State::idle ? 0 : sub_,
              AbortCode::invalid_command, out);
        break;
      }
      upload_segment(f, now_ns, out);
      break;
    default:  // 5, 6: block download / upload, 7: reserved
      abort(frame_index(f), f.data[3], AbortCode::invalid_command, out);
      break;
  }
  return RxResult::handled;
}

void SdoServer::initiate_download(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept {
  const uint16_t index = frame_index(f);
  const uint8_t sub = f.data[3];
  const SubObject* s = od_.find(index, sub);
  if (s == nullptr) {
    abort(index, sub, od_.find_object(index) ? AbortCode::no_sub : AbortCode::no_object, out);
    return;
  }
  if (!writable(s->access())) {
    abort(index, sub, AbortCode::read_only, out);
    return;
  }
  if (local_control_ && index >= 0x2000) {
    abort(index, sub, AbortCode::local_control, out);
    return;
  }
  const bool expedited = (f.data[0] & 0x02) != 0;
  const bool size_indicated = (f.data[0] & 0x01) != 0;
  const std::size_t fixed = type_size(s->type());
  if (expedited) {
    std::size_t n = 4;
    if (size_indicated) {
      n = 4u - ((f.data[0] >> 2) & 0x03u);
    } else if (fixed != 0 && fixed < 4) {
      n = fixed;
    }
    const AbortCode c =
        od_.write(index, sub, std::span<const uint8_t>(f.data + 4, n), WriteOrigin::sdo);
    if (c != AbortCode::none) {
      abort(index, sub, c, out);
      return;
    }
    can_frame r = make_frame(tx_id_, 8);
    r.data[0] = 0x60;
    put_mux(r, index, sub);
    respond(r, out);
    ++counters_.downloads;
    return;
  }
  std::size_t size = 0;
  if (size_indicated) {
    size = frame_u32(f);
    if (fixed != 0 && size != fixed) {
      abort(index, sub, AbortCode::length_mismatch, out);
      return;
    }
    if (size > s->capacity()) {
      abort(index, sub, AbortCode::length_too_high, out);
      return;
    }
  }
  state_ = State::downloading;
  index_ = index;
  sub_ = sub;
  size_indicated_ = size_indicated;
  size_ = size;
  offset_ = 0;
  toggle_ = 0;
  last_ns_ = now_ns;
  can_frame r = make_frame(tx_id_, 8);
  r.data[0] = 0x60;
  put_mux(r, index, sub);
  respond(r, out);
}

void SdoServer::download_segment(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept {
  const uint8_t t = (f.data[0] >> 4) & 1u;
  if (t != toggle_) {
    abort(index_, sub_, AbortCode::toggle_bit, out);
    return;
  }
  const std::size_t n = 7u - ((f.data[0] >> 1) & 0x07u);
  const bool last = (f.data[0] & 0x01) != 0;
  const SubObject* s = od_.find(index_, sub_);
  const std::size_t limit = size_indicated_ ? size_ : (s ? s->capacity() : buffer_.size());
  if (offset_ + n > limit || offset_ + n > buffer_.size()) {
    abort(index_, sub_, AbortCode::length_too_high, out);
    return;
  }
  std::copy(f.data + 1, f.data + 1 + n, buffer_.begin() + static_cast<std::ptrdiff_t>(offset_));
  offset_ += n;
  last_ns_ = now_ns;
  if (last) {
    if (size_indicated_ && offset_ < size_) {
      abort(index_, sub_, AbortCode::length_too_low, out);
      return;
    }
    const AbortCode c = od_.write(index_, sub_, std::span<const uint8_t>(buffer_.data(), offset_),
                                  WriteOrigin::sdo);
    if (c != AbortCode::none) {
      abort(index_, sub_, c, out);
      return;
    }
    state_ = State::idle;
    ++counters_.downloads;
  }
  can_frame r = make_frame(tx_id_, 8);
  r.data[0] = static_cast<uint8_t>(0x20 | (static_cast<unsigned>(t) << 4u));
  respond(r, out);
  toggle_ ^= 1u;
}

void SdoServer::initiate_upload(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept {
  const uint16_t index = frame_index(f);
  const uint8_t sub = f.data[3];
  const ReadResult rr = od_.read(index, sub, WriteOrigin::sdo);
  if (rr.code != AbortCode::none) {
    abort(index, sub, rr.code, out);
    return;
  }
  can_frame r = make_frame(tx_id_, 8);
  put_mux(r, index, sub);
  const std::size_t n = rr.data.size();
  if (n >= 1 && n <= 4) {
    r.data[0] = static_cast<uint8_t>(0x43 | ((4u - n) << 2));
    std::copy(rr.data.begin(), rr.data.end(), r.data + 4);
    respond(r, out);
    ++counters_.uploads;
    return;
  }
  // Segmented: snapshot the value so the client reads one consistent value.
  std::copy(rr.data.begin(), rr.data.end(), buffer_.begin());
  state_ = State::uploading;
  index_ = index;
  sub_ = sub;
  size_ = n;
  offset_ = 0;
  toggle_ = 0;
  last_ns_ = now_ns;
  r.data[0] = 0x41;
  detail::store_le(std::span<uint8_t>(r.data + 4, 4), static_cast<uint32_t>(n));
  respond(r, out);
}

void SdoServer::upload_segment(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept {
  const uint8_t t = (f.data[0] >> 4) & 1u;
  if (t != toggle_) {
    abort(index_, sub_, AbortCode::toggle_bit, out);
    return;
  }
  const std::size_t n = std::min<std::size_t>(7, size_ - offset_);
  const bool last = offset_ + n >= size_;
  can_frame r = make_frame(tx_id_, 8);
  r.data[0] =
      static_cast<uint8_t>((static_cast<unsigned>(t) << 4u) | ((7u - n) << 1) | (last ? 1u : 0u));
  std::copy(buffer_.begin() + static_cast<std::ptrdiff_t>(offset_),
            buffer_.begin() + static_cast<std::ptrdiff_t>(offset_ + n), r.data + 1);
  offset_ += n;
  toggle_ ^= 1u;
  last_ns_ = now_ns;
  respond(r, out);
  if (last) {
    state_ = State::idle;
    ++counters_.uploads;
  }
}

void SdoServer::on_tick(int64_t now_ns, FrameQueue& out) noexcept {
  if (state_ == State::idle || now_ns - last_ns_ <= timeout_ns_) return;
  ++counters_.timeouts;
  abort(index_, sub_, AbortCode::timeout, out);
}

}  // namespace hil::canopen
