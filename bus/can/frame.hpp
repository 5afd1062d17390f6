#pragma once
// Pure helpers over classic CAN frames (Linux `struct can_frame`, payload 0..8 bytes).
//
// can_id carries the identifier and the kernel's flags: CAN_EFF_FLAG (29-bit identifier),
// CAN_RTR_FLAG (remote request), CAN_ERR_FLAG (error frame, class bits in CAN_ERR_MASK).
// Text form is the candump / cansend syntax of can-utils:
//   "123#DEADBEEF"     standard frame, 3 hex digits of identifier, data as hex pairs
//   "1ABCDE00#01.02"   extended frame, 8 hex digits ('.' between bytes is accepted on input)
//   "123#R", "123#R3"  remote request, optional dlc digit
//   "20000004#..."     error frame: 8 digits with CAN_ERR_FLAG (0x20000000) set
//
// Real-time note: frame_valid(), frame_defect() and filter_match() do not allocate or block and
// are safe on the real-time path. make_frame(), frame_to_string() and parsing allocate or may
// throw; they are for set-up, tests and command-line tools.

#include <linux/can.h>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace hil::can {

/// Largest classic CAN payload [bytes].
inline constexpr std::size_t kMaxDlc = CAN_MAX_DLEN;

/// Empty when `f` may be sent on a classic CAN bus from user space, otherwise a static text
/// naming the first defect: dlc > 8, CAN_ERR_FLAG set (applications do not send error frames),
/// or an identifier wider than 11 bits without CAN_EFF_FLAG.
[[nodiscard]] std::string_view frame_defect(const can_frame& f) noexcept;

/// frame_defect(f).empty().
[[nodiscard]] bool frame_valid(const can_frame& f) noexcept;

/// Builds a zero-initialised frame with can_id = `id` (flags included as given) and the payload
/// `bytes` (can_dlc = bytes.size()). The identifier is not checked, so invalid frames can be built
/// on purpose; see frame_valid(). Throws std::invalid_argument if bytes.size() > 8.
[[nodiscard]] can_frame make_frame(canid_t id, std::span<const std::uint8_t> bytes);
[[nodiscard]] can_frame make_frame(canid_t id, std::initializer_list<std::uint8_t> bytes);

/// candump-style text of `f` (upper-case hex, see the syntax above). Data bytes beyond
/// min(can_dlc, 8) are not printed.
[[nodiscard]] std::string frame_to_string(const can_frame& f);

/// Parses cansend syntax. Returns std::nullopt on malformed text and, if `reason` is not null,
/// stores why (e.g. "standard identifier 0x800 exceeds 0x7FF").
[[nodiscard]] std::optional<can_frame> try_parse_frame(std::string_view text,
                                                       std::string* reason = nullptr);

/// As try_parse_frame(), but throws std::invalid_argument("invalid CAN frame 'TEXT': REASON").
[[nodiscard]] can_frame parse_frame(std::string_view text);

/// CAN_RAW_FILTER semantics of the Linux kernel (net/can/af_can.c): true when at least one of
/// `filters` accepts `f`. A filter accepts a data/RTR frame when
///   (f.can_id & can_mask) == (filter.can_id & can_mask)
/// or, with CAN_INV_FILTER set in filter.can_id, when they differ. CAN_EFF_FLAG and CAN_RTR_FLAG
/// take part in the comparison like identifier bits, so a mask without CAN_EFF_FLAG matches
/// standard and extended frames alike. If the mask has CAN_EFF_FLAG but the filter id does not
/// (an "SFF only" filter), mask &= CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG first.
/// A filter whose mask has CAN_ERR_FLAG is an error-frame filter: it accepts only error frames
/// with (f.can_id & can_mask & CAN_ERR_MASK) != 0. Other filters never accept error frames.
/// An empty span accepts nothing; the kernel's default filter is {0, 0} (accepts every data frame).
[[nodiscard]] bool filter_match(const can_frame& f, std::span<const can_filter> filters) noexcept;

/// CAN_RAW_ERR_FILTER semantics: true when `f` is an error frame whose class bits intersect
/// `err_mask` (a CAN_ERR_* class mask, e.g. CAN_ERR_BUSOFF | CAN_ERR_CRTL).
[[nodiscard]] bool error_mask_match(const can_frame& f, can_err_mask_t err_mask) noexcept;

}  // namespace hil::can
