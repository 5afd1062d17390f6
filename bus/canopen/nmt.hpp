#pragma once
/// @file nmt.hpp
/// Network management (CiA 301 §7.2.8, §7.3.2): the NMT command frame, the heartbeat / boot-up
/// frame, and the slave state machine with the services each state allows.
///
///   NMT command  COB-ID 0x000, dlc 2: [command specifier, node id (0 = all nodes)]
///   boot-up      COB-ID 0x700 + id, dlc 1: [0x00]
///   heartbeat    COB-ID 0x700 + id, dlc 1: [state: 0x04 stopped, 0x05 operational,
///                                           0x7F pre-operational]
///
/// Slave states and allowed services (CiA 301 Table 53):
///
/// | state           | NMT | heartbeat | SDO | SYNC | EMCY | PDO |
/// |-----------------|-----|-----------|-----|------|------|-----|
/// | initialising    |     | (boot-up) |     |      |      |     |
/// | pre-operational |  x  |     x     |  x  |  x   |  x   |     |
/// | operational     |  x  |     x     |  x  |  x   |  x   |  x  |
/// | stopped         |  x  |     x     |     |      |      |     |
///
/// Decoders return std::nullopt for a frame that is not theirs or is malformed; the caller
/// tells the two apart by COB-ID, counts the malformed ones and keeps running.
/// Real-time note: pure functions and a small state machine; no allocation, no blocking.

#include <linux/can.h>

#include <cstdint>
#include <optional>

#include "bus/canopen/types.hpp"

namespace hil::canopen {

/// A decoded NMT command.
struct NmtRequest {
  NmtCommand command;
  uint8_t node_id;  ///< 0 = all nodes
};

/// The NMT command frame for `node_id` (0 = all nodes).
[[nodiscard]] can_frame encode_nmt(NmtCommand command, uint8_t node_id) noexcept;
/// nullopt unless COB-ID 0x000, dlc 2, a known command specifier and node id <= 127.
[[nodiscard]] std::optional<NmtRequest> decode_nmt(const can_frame& f) noexcept;

/// A decoded heartbeat or boot-up message (state initialising = boot-up).
struct HeartbeatMessage {
  uint8_t node_id;
  NmtState state;
};
/// Heartbeat of `node_id` in `state`; state initialising gives the boot-up message.
[[nodiscard]] can_frame encode_heartbeat(uint8_t node_id, NmtState state) noexcept;
/// nullopt unless COB-ID 0x701..0x77F, dlc 1, and a state byte 0x00/0x04/0x05/0x7F.
[[nodiscard]] std::optional<HeartbeatMessage> decode_heartbeat(const can_frame& f) noexcept;
/// True for COB-IDs 0x701..0x77F (the heartbeat range), whatever the payload.
[[nodiscard]] constexpr bool is_heartbeat_id(uint32_t can_id) noexcept {
  return can_id > kHeartbeatBase && can_id <= kHeartbeatBase + 127;
}

/// Communication services of a slave, for service_allowed().
enum class Service : uint8_t { nmt, heartbeat, sdo, sync, emcy, pdo };

/// The table in the file comment.
[[nodiscard]] constexpr bool service_allowed(NmtState s, Service svc) noexcept {
  switch (s) {
    case NmtState::initialising:
      return false;
    case NmtState::pre_operational:
      return svc != Service::pdo;
    case NmtState::operational:
      return true;
    case NmtState::stopped:
      return svc == Service::nmt || svc == Service::heartbeat;
  }
  return false;
}

/// What the node must do after an NMT command.
enum class NmtAction : uint8_t {
  none,                 ///< not addressed to this node, or no state change
  state_changed,        ///< state() changed (start / stop / enter pre-operational)
  reset_node,           ///< restore all defaults, then boot up again
  reset_communication,  ///< restore 0x1000..0x1FFF defaults, then boot up again
};

/// The slave's NMT state machine. Starts in initialising; the node calls booted() after it has
/// sent its boot-up message, which enters pre-operational.
class NmtSlave {
 public:
  explicit NmtSlave(uint8_t node_id) noexcept : node_id_(node_id) {}

  [[nodiscard]] NmtState state() const noexcept { return state_; }
  [[nodiscard]] uint8_t node_id() const noexcept { return node_id_; }

  /// Applies `r` if addressed to this node (its id or 0). In initialising nothing is applied.
  /// Reset commands put the machine back to initialising and return the reset action.
  [[nodiscard]] NmtAction apply(const NmtRequest& r) noexcept;

  /// Boot-up sent: initialising -> pre-operational.
  void booted() noexcept;

 private:
  uint8_t node_id_;
  NmtState state_ = NmtState::initialising;
};

}  // namespace hil::canopen
