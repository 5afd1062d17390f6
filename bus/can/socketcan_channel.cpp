#include "bus/can/socketcan_channel.hpp"

#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/uio.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <system_error>

#include "bus/can/frame.hpp"

namespace hil::can {
namespace {

std::int64_t realtime_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

[[noreturn]] void throw_errno(const std::string& name, const char* step) {
  throw std::system_error(errno, std::generic_category(), name + ": " + step);
}

bool is_gone(int err) noexcept { return err == ENODEV || err == ENXIO; }

}  // namespace

SocketCanChannel::SocketCanChannel(std::string iface) : name_("socketcan:" + iface) {
  fd_.reset(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
  if (!fd_.valid()) throw_errno(name_, "socket(AF_CAN)");
  if (iface.empty() || iface.size() >= IFNAMSIZ) {
    throw std::invalid_argument(name_ + ": interface name must be 1..15 characters");
  }
  const unsigned index = ::if_nametoindex(iface.c_str());
  if (index == 0) throw_errno(name_, "if_nametoindex");

  const int on = 1;
  if (::setsockopt(fd_.get(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on)) != 0) {
    throw_errno(name_, "setsockopt(SO_TIMESTAMPNS)");
  }
  if (::setsockopt(fd_.get(), SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on)) != 0) {
    spdlog::debug("{}: SO_RXQ_OVFL unavailable ({}); rx_dropped stays 0", name_,
                  std::strerror(errno));
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    throw_errno(name_, "bind");
  }
}

Status SocketCanChannel::send(const can_frame& f) noexcept {
  if (!frame_valid(f)) return Status::invalid;
  const ssize_t n = ::send(fd_.get(), &f, sizeof(f), MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(sizeof(f))) {
    tx_frames_.fetch_add(1, std::memory_order_relaxed);
    return Status::ok;
  }
  const int err = n < 0 ? errno : EIO;
  tx_errors_.fetch_add(1, std::memory_order_relaxed);
  return is_gone(err) ? Status::closed : Status::error;
}

Status SocketCanChannel::receive(RxFrame& out, int timeout_ms) noexcept {
  pollfd p{fd_.get(), POLLIN, 0};
  const int pr = ::poll(&p, 1, timeout_ms < 0 ? -1 : timeout_ms);
  if (pr == 0) return Status::timeout;
  if (pr < 0) {
    if (errno == EINTR) return Status::timeout;
    rx_errors_.fetch_add(1, std::memory_order_relaxed);
    return Status::error;
  }

  can_frame frame{};
  iovec iov{&frame, sizeof(frame)};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof(control);
  const ssize_t n = ::recvmsg(fd_.get(), &msg, MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return Status::timeout;
    const int err = errno;
    rx_errors_.fetch_add(1, std::memory_order_relaxed);
    return is_gone(err) ? Status::closed : Status::error;
  }
  if (n != static_cast<ssize_t>(sizeof(frame)) || (msg.msg_flags & MSG_TRUNC) != 0) {
    rx_errors_.fetch_add(1, std::memory_order_relaxed);  // CAN FD or truncated: not ours
    return Status::error;
  }

  out.t_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
      out.t_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
      rx_dropped_.store(drops, std::memory_order_relaxed);
    }
  }
  if (out.t_ns == 0) out.t_ns = realtime_ns();
  out.frame = frame;
  rx_frames_.fetch_add(1, std::memory_order_relaxed);
  return Status::ok;
}

void SocketCanChannel::set_filters(std::span<const can_filter> filters) {
  if (filters.size() > kMaxFilters) {
    throw std::invalid_argument(name_ + ": " + std::to_string(filters.size()) +
                                " filters, at most 512");
  }
  const auto len = static_cast<socklen_t>(filters.size_bytes());
  if (::setsockopt(fd_.get(), SOL_CAN_RAW, CAN_RAW_FILTER,
                   filters.empty() ? nullptr : filters.data(), len) != 0) {
    throw_errno(name_, "setsockopt(CAN_RAW_FILTER)");
  }
}

void SocketCanChannel::set_error_filter(can_err_mask_t mask) {
  if (::setsockopt(fd_.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof(mask)) != 0) {
    throw_errno(name_, "setsockopt(CAN_RAW_ERR_FILTER)");
  }
}

ChannelStats SocketCanChannel::stats() const noexcept {
  return {tx_frames_.load(std::memory_order_relaxed), rx_frames_.load(std::memory_order_relaxed),
          tx_errors_.load(std::memory_order_relaxed), rx_errors_.load(std::memory_order_relaxed),
          rx_dropped_.load(std::memory_order_relaxed)};
}

}  // namespace hil::can
