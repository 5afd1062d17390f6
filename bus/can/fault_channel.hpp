#pragma once
// Frame faults on one CAN channel: a Channel that decorates another and drops, delays or
// corrupts the frames that pass through it, in both directions, by rules set at run time.
//
// Where the fault sits: at the decorated channel's end of the link. A tx rule acts on frames
// this end sends, before they reach the wire, so every other node sees the effect (a dropped
// frame is never on the bus; a corrupted one reaches every receiver corrupted). An rx rule acts
// on frames this end receives (after its receive filters), so only this end sees the effect.
// On the CAN gateway (the CANopen master) that covers both directions of master <-> device
// traffic, but not device <-> device traffic (a device's heartbeat consumed by another device).
// Because it is a decorator over the Channel interface it behaves the same on every backend
// (SocketCAN, the userspace bus).
//
// What the faults model:
//  - drop: the frame is lost (a controller that never got it onto the wire, an overrun);
//  - delay: the frame arrives `delay_ns` late (a jammed transmit queue, a congested gateway);
//    frames of one rule keep their order, other frames overtake them;
//  - corrupt: `bits` distinct payload bits are flipped. On a real wire the CRC catches bit
//    errors (error frame, retransmission), so this models corruption the CRC cannot see: a
//    faulty controller buffer, a transceiver behind the CRC check, a firmware bug. The dlc and
//    the identifier are never touched; a frame without payload passes unchanged.
//
// Determinism: whether a frame is hit, and which bits flip, is a pure function of the rule's
// seed, the direction, the frame's identifier and how many frames of that identifier the rule
// has seen (a counter-based generator, SplitMix64). Frames of other identifiers, and their
// timing, change nothing, so a lockstep run whose frame sequence per identifier repeats hits
// exactly the same frames every time. Delays are wall time (the clock given at construction).
//
// Threads: as Channel (one sender, one receiver, concurrently), plus add_rule() / remove_rule()
// from any thread. A mutex guards the rules and the delay queues; the inner channel's send() is
// only called under it (held tx frames are released by whichever thread calls send() or
// receive() first after they are due: the receiving thread polls in slices of at most 1 ms
// while frames are held). fd() is the inner channel's: it does not wake for a held frame that
// falls due, so wait with receive(out, timeout), not poll(), while delay rules are active.
//
// Real-time note: after construction nothing here allocates or throws (rules and queues are
// fixed arrays); the mutex is only ever held for a few hundred ns.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>

#include "bus/can/channel.hpp"

namespace hil::can {

enum class FrameFaultKind : std::uint8_t { drop, delay, corrupt };

/// Directions a rule acts on (bit mask).
enum FrameDirection : std::uint8_t { kTx = 1, kRx = 2, kBothDirections = 3 };

inline constexpr std::size_t kMaxFaultRuleIds = 32;
inline constexpr std::size_t kMaxFaultRules = 8;
inline constexpr std::size_t kMaxHeldFrames = 1024;  ///< per direction; beyond, a delayed frame is dropped

struct FrameFaultRule {
  FrameFaultKind kind = FrameFaultKind::drop;
  double fraction = 1.0;        ///< [0, 1] of the matching frames hit
  std::int64_t delay_ns = 0;    ///< delay: [ns] how late the frame arrives
  std::uint8_t bits = 1;        ///< corrupt: payload bits flipped (1..64, at most 8 x dlc)
  std::uint8_t directions = kBothDirections;
  std::uint64_t seed = 0;       ///< the rule's stream (e.g. a hash of the fault's name)
  /// 11- or 29-bit identifiers (CAN_EFF_FLAG ignored); none: every frame.
  std::array<std::uint32_t, kMaxFaultRuleIds> ids{};
  std::size_t id_count = 0;
  bool invert_ids = false;      ///< true: every frame whose identifier is NOT in ids
};

/// Counters of the fault channel since it was opened (all rules).
struct FaultChannelStats {
  std::uint64_t dropped;     ///< frames a drop rule removed
  std::uint64_t delayed;     ///< frames a delay rule held
  std::uint64_t corrupted;   ///< frames a corrupt rule changed
  std::uint64_t overflowed;  ///< delayed frames lost because kMaxHeldFrames were already held
};

/// Pure decision function behind the rules (exposed for tests): the n-th frame of identifier
/// `id` in direction `dir` under a rule of seed `seed`: a 64-bit pseudo-random value.
/// `draw` selects further independent values for the same frame (bit positions).
[[nodiscard]] std::uint64_t fault_draw(std::uint64_t seed, std::uint8_t dir, std::uint32_t id, std::uint64_t n,
                                       std::uint32_t draw) noexcept;

/// True when `rule` matches the identifier of `f` (ids / invert_ids; no ids: all).
[[nodiscard]] bool fault_rule_matches(const FrameFaultRule& rule, const can_frame& f) noexcept;

/// Flips `bits` distinct payload bits of `f` chosen by draws 1.. of (seed, dir, id, n). Returns
/// how many bits were flipped (min(bits, 8 x dlc)).
std::size_t corrupt_payload(can_frame& f, std::uint8_t bits, std::uint64_t seed, std::uint8_t dir,
                            std::uint64_t n) noexcept;

class FaultChannel final : public Channel {
 public:
  using Clock = std::int64_t (*)() noexcept;
  /// Takes `inner` (not null). `clock` gives the wall time of delays [ns]; default
  /// CLOCK_MONOTONIC.
  explicit FaultChannel(std::unique_ptr<Channel> inner, Clock clock = nullptr);
  ~FaultChannel() override;

  /// Activates `rule`; returns its slot (0..kMaxFaultRules-1), or -1 when all slots are taken
  /// or the rule is malformed (fraction outside [0, 1], negative delay, bits 0, no direction,
  /// id_count > kMaxFaultRuleIds).
  [[nodiscard]] int add_rule(const FrameFaultRule& rule) noexcept;
  /// Deactivates the rule in `slot` (no-op for a free or bad slot). Frames it holds (delay) are
  /// still delivered when due.
  void remove_rule(int slot) noexcept;
  [[nodiscard]] std::size_t active_rules() const noexcept;
  [[nodiscard]] FaultChannelStats fault_stats() const noexcept;
  [[nodiscard]] Channel& inner() noexcept { return *inner_; }

  [[nodiscard]] Status send(const can_frame& f) noexcept override;
  [[nodiscard]] Status receive(RxFrame& out, int timeout_ms) noexcept override;
  void set_filters(std::span<const can_filter> filters) override { inner_->set_filters(filters); }
  void set_error_filter(can_err_mask_t mask) override { inner_->set_error_filter(mask); }
  [[nodiscard]] int fd() const noexcept override { return inner_->fd(); }
  [[nodiscard]] const std::string& name() const noexcept override { return inner_->name(); }
  [[nodiscard]] ChannelStats stats() const noexcept override { return inner_->stats(); }

 private:
  struct Slot {
    bool active = false;
    FrameFaultRule rule;
    // Frames of each identifier seen, per direction (index: identifier & 0x7FF).
    std::array<std::array<std::uint32_t, 2048>, 2> seen{};
  };
  struct Held {
    RxFrame frame{};
    std::int64_t due_ns = 0;
    std::uint64_t order = 0;
    bool used = false;
  };
  struct HeldQueue {
    std::array<Held, kMaxHeldFrames> slots{};
    std::size_t count = 0;
    std::int64_t next_due_ns = 0;  // earliest due of the held frames (meaningful when count > 0)
  };
  enum class Verdict { pass, drop, hold };

  // Applies the rules of direction `dir` to `f` (may corrupt it); `due_ns` set for hold.
  Verdict judge(can_frame& f, std::uint8_t dir, std::int64_t now, std::int64_t& due_ns) noexcept;
  bool hold(HeldQueue& q, const RxFrame& f, std::int64_t due_ns) noexcept;
  // Takes the earliest held frame due at `now` (false: none).
  bool take_due(HeldQueue& q, std::int64_t now, RxFrame& out) noexcept;
  void release_tx(std::int64_t now) noexcept;  // under mu_

  std::unique_ptr<Channel> inner_;
  Clock clock_;
  mutable std::mutex mu_;
  std::array<Slot, kMaxFaultRules> rules_{};
  std::size_t active_ = 0;
  HeldQueue held_tx_{}, held_rx_{};
  std::uint64_t order_ = 0;
  FaultChannelStats stats_{};
};

}  // namespace hil::can
