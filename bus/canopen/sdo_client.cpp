#include <algorithm>

#include "bus/canopen/sdo.hpp"

namespace hil::canopen {

using sdo::frame_index;
using sdo::frame_u32;
using sdo::put_mux;

SdoClient::SdoClient(uint8_t server_node_id, std::size_t buffer_bytes, int64_t timeout_ns)
    : node_id_(server_node_id),
      tx_id_(kSdoRxBase + server_node_id),
      rx_id_(kSdoTxBase + server_node_id),
      timeout_ns_(timeout_ns),
      buffer_(std::max<std::size_t>(buffer_bytes, 4)) {}

void SdoClient::send(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept {
  out.push(f);
  last_ns_ = now_ns;
}

void SdoClient::finish(SdoOutcome outcome, AbortCode code) noexcept {
  result_.outcome = outcome;
  result_.code = code;
  result_.index = index_;
  result_.sub = sub_;
  result_.upload = state_ == State::upload_initiate || state_ == State::upload_segment;
  result_.size = outcome == SdoOutcome::success ? offset_ : 0;
  ++result_.sequence;
  state_ = State::idle;
}

void SdoClient::local_abort(AbortCode code, FrameQueue& out) noexcept {
  out.push(encode_sdo_abort(tx_id_, index_, sub_, code));
  finish(SdoOutcome::client_abort, code);
}

void SdoClient::abort(AbortCode code, FrameQueue& out) noexcept {
  if (state_ != State::idle) local_abort(code, out);
}

bool SdoClient::start_download(uint16_t index, uint8_t sub, std::span<const uint8_t> data,
                               int64_t now_ns, FrameQueue& out, bool force_segmented) noexcept {
  if (state_ != State::idle || data.empty() || data.size() > buffer_.size()) return false;
  index_ = index;
  sub_ = sub;
  size_ = data.size();
  offset_ = 0;
  toggle_ = 0;
  last_segment_sent_ = false;
  can_frame f = make_frame(tx_id_, 8);
  put_mux(f, index, sub);
  if (data.size() <= 4 && !force_segmented) {
    f.data[0] = static_cast<uint8_t>(0x23 | ((4u - data.size()) << 2));
    std::copy(data.begin(), data.end(), f.data + 4);
    offset_ = data.size();
    last_segment_sent_ = true;
  } else {
    std::copy(data.begin(), data.end(), buffer_.begin());
    f.data[0] = 0x21;
    detail::store_le(std::span<uint8_t>(f.data + 4, 4), static_cast<uint32_t>(data.size()));
  }
  state_ = State::download_initiate;
  send(f, now_ns, out);
  return true;
}

bool SdoClient::start_upload(uint16_t index, uint8_t sub, int64_t now_ns,
                             FrameQueue& out) noexcept {
  if (state_ != State::idle) return false;
  index_ = index;
  sub_ = sub;
  size_ = 0;
  size_indicated_ = false;
  offset_ = 0;
  toggle_ = 0;
  can_frame f = make_frame(tx_id_, 8);
  f.data[0] = 0x40;
  put_mux(f, index, sub);
  state_ = State::upload_initiate;
  send(f, now_ns, out);
  return true;
}

void SdoClient::send_download_segment(FrameQueue& out) noexcept {
  const std::size_t n = std::min<std::size_t>(7, size_ - offset_);
  const bool last = offset_ + n >= size_;
  can_frame f = make_frame(tx_id_, 8);
  f.data[0] = static_cast<uint8_t>((static_cast<unsigned>(toggle_) << 4u) | ((7u - n) << 1) |
                                   (last ? 1u : 0u));
  std::copy(buffer_.begin() + static_cast<std::ptrdiff_t>(offset_),
            buffer_.begin() + static_cast<std::ptrdiff_t>(offset_ + n), f.data + 1);
  offset_ += n;
  last_segment_sent_ = last;
  out.push(f);
}

RxResult SdoClient::on_frame(const can_frame& f, int64_t now_ns, FrameQueue& out) noexcept {
  if ((f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) != 0 || (f.can_id & CAN_SFF_MASK) != rx_id_) {
    return RxResult::ignored;
  }
  if ((f.can_id & CAN_RTR_FLAG) != 0 || f.can_dlc != 8) {
    ++rejected_;
    return RxResult::rejected;
  }
  if (state_ == State::idle) {
    ++rejected_;  // a response nobody asked for
    return RxResult::rejected;
  }
  last_ns_ = now_ns;
  const uint8_t cs = static_cast<uint8_t>(f.data[0] >> 5);
  if (cs == sdo::kCsAbort) {
    const bool upload = state_ == State::upload_initiate || state_ == State::upload_segment;
    offset_ = 0;
    finish(SdoOutcome::server_abort, static_cast<AbortCode>(frame_u32(f)));
    result_.upload = upload;
    return RxResult::handled;
  }
  switch (state_) {
    case State::download_initiate:
      if (cs != sdo::kScsInitiateDownload) {
        local_abort(AbortCode::invalid_command, out);
      } else if (frame_index(f) != index_ || f.data[3] != sub_) {
        local_abort(AbortCode::general, out);
      } else if (last_segment_sent_) {
        finish(SdoOutcome::success, AbortCode::none);
      } else {
        state_ = State::download_segment;
        send_download_segment(out);
      }
      break;
    case State::download_segment: {
      const uint8_t t = (f.data[0] >> 4) & 1u;
      if (cs != sdo::kScsDownloadSegment) {
        local_abort(AbortCode::invalid_command, out);
      } else if (t != toggle_) {
        local_abort(AbortCode::toggle_bit, out);
      } else if (last_segment_sent_) {
        finish(SdoOutcome::success, AbortCode::none);
      } else {
        toggle_ ^= 1u;
        send_download_segment(out);
      }
      break;
    }
    case State::upload_initiate: {
      if (cs != sdo::kScsInitiateUpload) {
        local_abort(AbortCode::invalid_command, out);
        break;
      }
      if (frame_index(f) != index_ || f.data[3] != sub_) {
        local_abort(AbortCode::general, out);
        break;
      }
      const bool expedited = (f.data[0] & 0x02) != 0;
      const bool indicated = (f.data[0] & 0x01) != 0;
      if (expedited) {
        const std::size_t n = indicated ? 4u - ((f.data[0] >> 2) & 0x03u) : 4u;
        std::copy(f.data + 4, f.data + 4 + n, buffer_.begin());
        offset_ = n;
        finish(SdoOutcome::success, AbortCode::none);
        break;
      }
      size_indicated_ = indicated;
      size_ = indicated ? frame_u32(f) : 0;
      if (indicated && size_ > buffer_.size()) {
        local_abort(AbortCode::length_too_high, out);
        break;
      }
      state_ = State::upload_segment;
      can_frame r = make_frame(tx_id_, 8);
      r.data[0] = 0x60;
      out.push(r);
      break;
    }
    case State::upload_segment: {
      const uint8_t t = (f.data[0] >> 4) & 1u;
      if (cs != sdo::kScsUploadSegment) {
        local_abort(AbortCode::invalid_command, out);
        break;
      }
      if (t != toggle_) {
        local_abort(AbortCode::toggle_bit, out);
        break;
      }
      const std::size_t n = 7u - ((f.data[0] >> 1) & 0x07u);
      const bool last = (f.data[0] & 0x01) != 0;
      if (offset_ + n > buffer_.size() || (size_indicated_ && offset_ + n > size_)) {
        local_abort(AbortCode::length_too_high, out);
        break;
      }
      std::copy(f.data + 1, f.data + 1 + n, buffer_.begin() + static_cast<std::ptrdiff_t>(offset_));
      offset_ += n;
      toggle_ ^= 1u;
      if (last) {
        if (size_indicated_ && offset_ < size_) {
          local_abort(AbortCode::length_too_low, out);
        } else {
          finish(SdoOutcome::success, AbortCode::none);
        }
      } else {
        can_frame r = make_frame(tx_id_, 8);
        r.data[0] = static_cast<uint8_t>(0x60 | (static_cast<unsigned>(toggle_) << 4u));
        out.push(r);
      }
      break;
    }
    case State::idle:
      break;
  }
  return RxResult::handled;
}

void SdoClient::on_tick(int64_t now_ns, FrameQueue& out) noexcept {
  if (state_ == State::idle || now_ns - last_ns_ <= timeout_ns_) return;
  out.push(encode_sdo_abort(tx_id_, index_, sub_, AbortCode::timeout));
  finish(SdoOutcome::timeout, AbortCode::timeout);
}

}  // namespace hil::canopen
