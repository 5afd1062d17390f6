#include "bus/canopen/nmt.hpp"

namespace hil::canopen {

can_frame encode_nmt(NmtCommand command, uint8_t node_id) noexcept {
  can_frame f = make_frame(kNmtCobId, 2);
  f.data[0] = static_cast<uint8_t>(command);
  f.data[1] = node_id;
  return f;
}

std::optional<NmtRequest> decode_nmt(const can_frame& f) noexcept {
  if (!is_plain_frame(f) || f.can_id != kNmtCobId || f.can_dlc != 2) return std::nullopt;
  if (f.data[1] > 127) return std::nullopt;
  switch (f.data[0]) {
    case 0x01:
    case 0x02:
    case 0x80:
    case 0x81:
    case 0x82:
      return NmtRequest{static_cast<NmtCommand>(f.data[0]), f.data[1]};
    default:
      return std::nullopt;
  }
}

can_frame encode_heartbeat(uint8_t node_id, NmtState state) noexcept {
  can_frame f = make_frame(kHeartbeatBase + node_id, 1);
  f.data[0] = static_cast<uint8_t>(state);
  return f;
}

std::optional<HeartbeatMessage> decode_heartbeat(const can_frame& f) noexcept {
  if (!is_plain_frame(f) || !is_heartbeat_id(f.can_id) || f.can_dlc != 1) return std::nullopt;
  const auto id = static_cast<uint8_t>(f.can_id - kHeartbeatBase);
  switch (f.data[0]) {
    case 0x00:
    case 0x04:
    case 0x05:
    case 0x7F:
      return HeartbeatMessage{id, static_cast<NmtState>(f.data[0])};
    default:
      return std::nullopt;
  }
}

NmtAction NmtSlave::apply(const NmtRequest& r) noexcept {
  if (state_ == NmtState::initialising) return NmtAction::none;
  if (r.node_id != 0 && r.node_id != node_id_) return NmtAction::none;
  NmtState next = state_;
  switch (r.command) {
    case NmtCommand::start:
      next = NmtState::operational;
      break;
    case NmtCommand::stop:
      next = NmtState::stopped;
      break;
    case NmtCommand::enter_pre_operational:
      next = NmtState::pre_operational;
      break;
    case NmtCommand::reset_node:
      state_ = NmtState::initialising;
      return NmtAction::reset_node;
    case NmtCommand::reset_communication:
      state_ = NmtState::initialising;
      return NmtAction::reset_communication;
  }
  if (next == state_) return NmtAction::none;
  state_ = next;
  return NmtAction::state_changed;
}

void NmtSlave::booted() noexcept {
  if (state_ == NmtState::initialising) state_ = NmtState::pre_operational;
}

}  // namespace hil::canopen
