#include "bus/can/sim_bus.hpp"

#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/timerfd.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "bus/can/frame.hpp"

namespace hil::can {
namespace {

constexpr std::size_t kMaxNameLength = 64;
constexpr int kReadBatch = 64;  // messages read from one client before serving others
constexpr std::int64_t kLogEveryNs = 1'000'000'000;  // fault log throttle [ns]
constexpr unsigned long kSoAcceptCon = 0x10000;      // __SO_ACCEPTCON in /proc/net/unix Flags

std::int64_t clock_ns(clockid_t clock) noexcept {
  timespec ts{};
  ::clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void store_le(std::uint8_t* p, std::uint64_t v, int bytes) noexcept {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::uint64_t load_le(const std::uint8_t* p, int bytes) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

socklen_t make_address(std::string_view name, sockaddr_un& addr) {
  const std::string path = sim_bus_address(name);
  addr = sockaddr_un{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.data(), path.size());  // abstract: no terminating NUL
  return static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size());
}

// True once the peer of a connected SEQPACKET socket has closed; tells an EOF from an empty
// message, both of which read as 0 bytes.
bool peer_closed(int fd) noexcept {
  pollfd p{fd, POLLRDHUP, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR)) != 0;
}

// Throttled fault logging: the first fault is logged, then at most one line per kLogEveryNs.
bool log_allowed(std::int64_t& after_ns, std::uint64_t& unlogged) noexcept {
  const std::int64_t now = clock_ns(CLOCK_MONOTONIC);
  if (now < after_ns) {
    ++unlogged;
    return false;
  }
  after_ns = now + kLogEveryNs;
  return true;
}

}  // namespace

namespace wire {

void encode(const Message& m, std::span<std::uint8_t, kMessageSize> out) noexcept {
  std::uint8_t* p = out.data();
  store_le(p + 0, static_cast<std::uint64_t>(m.t_ns), 8);
  store_le(p + 8, m.can_id, 4);
  p[12] = m.dlc;
  p[13] = p[14] = p[15] = 0;
  std::copy(m.data.begin(), m.data.end(), p + 16);
  store_le(p + 24, m.rx_dropped, 4);
}

std::optional<Message> decode(std::span<const std::uint8_t> in) noexcept {
  if (in.size() != kMessageSize) return std::nullopt;
  const std::uint8_t* p = in.data();
  if (p[13] != 0 || p[14] != 0 || p[15] != 0) return std::nullopt;
  Message m;
  m.t_ns = static_cast<std::int64_t>(load_le(p + 0, 8));
  m.can_id = static_cast<std::uint32_t>(load_le(p + 8, 4));
  m.dlc = p[12];
  std::copy(p + 16, p + 24, m.data.begin());
  m.rx_dropped = static_cast<std::uint32_t>(load_le(p + 24, 4));
  return m;
}

Message from_frame(const can_frame& f, std::int64_t t_ns, std::uint32_t rx_dropped) noexcept {
  Message m;
  m.t_ns = t_ns;
  m.can_id = f.can_id;
  m.dlc = f.can_dlc;
  std::copy(std::begin(f.data), std::end(f.data), m.data.begin());
  m.rx_dropped = rx_dropped;
  return m;
}

can_frame to_frame(const Message& m) noexcept {
  can_frame f{};
  f.can_id = m.can_id;
  f.can_dlc = m.dlc;
  std::copy(m.data.begin(), m.data.end(), std::begin(f.data));
  return f;
}

}  // namespace wire

bool sim_bus_name_valid(std::string_view name) noexcept {
  if (name.empty() || name.size() > kMaxNameLength) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

std::string sim_bus_address(std::string_view name) {
  std::string path(1, '\0');
  path += "hil-can/";
  path += name;
  return path;
}

bool sim_bus_running(std::string_view name) noexcept {
  try {
    if (!sim_bus_name_valid(name)) return false;
    std::ifstream table("/proc/net/unix");
    if (table) {
      // Columns: Num RefCount Protocol Flags Type St Inode Path; abstract names start with '@'.
      const std::string want = "@hil-can/" + std::string(name);
      std::string line;
      std::getline(table, line);
      while (std::getline(table, line)) {
        std::istringstream row(line);
        std::string num, refs, proto, flags, type, state, inode, path;
        if (!(row >> num >> refs >> proto >> flags >> type >> state >> inode >> path)) continue;
        if (path == want && (std::stoul(flags, nullptr, 16) & kSoAcceptCon) != 0) return true;
      }
      return false;
    }
    sockaddr_un addr{};
    const socklen_t len = make_address(name, addr);
    const UniqueFd probe(::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0));
    return probe.valid() &&
           ::connect(probe.get(), reinterpret_cast<const sockaddr*>(&addr), len) == 0;
  } catch (...) {
    return false;
  }
}

// ---------------------------------------------------------------------------------------------
// SimBusServer

SimBusServer::SimBusServer(std::string name, SimBusOptions options)
    : name_(std::move(name)),
      options_(options),
      load_(options.bitrate_bps == 0 ? kDefaultBitrate : options.bitrate_bps,
            options.load_window_ns) {
  if (!sim_bus_name_valid(name_)) {
    throw std::invalid_argument("invalid userspace CAN bus name '" + name_ +
                                "': expected 1..64 characters of [A-Za-z0-9._-]");
  }
  if (options_.bitrate_bps == 0) {
    throw std::invalid_argument("userspace CAN bus '" + name_ + "': bit rate must be > 0");
  }
  if (options_.tx_queue_frames == 0) {
    throw std::invalid_argument("userspace CAN bus '" + name_ +
                                "': transmit queue must hold at least 1 frame");
  }
  if (options_.load_window_ns <= 0) {
    throw std::invalid_argument("userspace CAN bus '" + name_ + "': load window must be > 0");
  }
  listener_.reset(::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!listener_.valid()) {
    throw std::system_error(errno, std::generic_category(), "sim:" + name_ + ": socket(AF_UNIX)");
  }
  sockaddr_un addr{};
  const socklen_t len = make_address(name_, addr);
  if (::bind(listener_.get(), reinterpret_cast<const sockaddr*>(&addr), len) != 0) {
    if (errno == EADDRINUSE) {
      throw std::runtime_error("userspace CAN bus '" + name_ + "' is already running");
    }
    throw std::system_error(errno, std::generic_category(), "sim:" + name_ + ": bind");
  }
  if (::listen(listener_.get(), 64) != 0) {
    throw std::system_error(errno, std::generic_category(), "sim:" + name_ + ": listen");
  }
  epoll_.reset(::epoll_create1(EPOLL_CLOEXEC));
  if (!epoll_.valid()) {
    throw std::system_error(errno, std::generic_category(), "sim:" + name_ + ": epoll_create1");
  }
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = listener_.get();
  if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, listener_.get(), &ev) != 0) {
    throw std::system_error(errno, std::generic_category(), "sim:" + name_ + ": epoll_ctl");
  }
  if (options_.wire_timing) {
    wire_timer_.reset(::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC));
    if (!wire_timer_.valid()) {
      throw std::system_error(errno, std::generic_category(), "sim:" + name_ + ": timerfd_create");
    }
    ev.data.fd = wire_timer_.get();
    if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, wire_timer_.get(), &ev) != 0) {
      throw std::system_error(errno, std::generic_category(), "sim:" + name_ + ": epoll_ctl");
    }
  }
  spdlog::debug("userspace CAN bus '{}' listening on @hil-can/{}", name_, name_);
}

SimBusServer::~SimBusServer() = default;

void SimBusServer::run(const std::atomic<bool>& stop) noexcept {
  while (!stop.load(std::memory_order_relaxed)) run_once(100);
}

void SimBusServer::run_once(int timeout_ms) noexcept {
  std::array<epoll_event, 16> events{};
  const int n =
      ::epoll_wait(epoll_.get(), events.data(), static_cast<int>(events.size()), timeout_ms);
  if (n < 0) {
    if (errno != EINTR) spdlog::error("sim:{}: epoll_wait: {}", name_, std::strerror(errno));
    return;
  }
  for (const epoll_event& ev : std::span(events.data(), static_cast<std::size_t>(n))) {
    if (ev.data.fd == listener_.get()) {
      accept_clients();
      continue;
    }
    if (wire_timer_.valid() && ev.data.fd == wire_timer_.get()) {
      std::uint64_t expirations = 0;
      (void)!::read(wire_timer_.get(), &expirations, sizeof(expirations));
      continue;  // advance_wire() below delivers what is due
    }
    const auto it = std::find_if(clients_.begin(), clients_.end(),
                                 [&](const Client& c) { return c.fd.get() == ev.data.fd; });
    if (it != clients_.end()) {
      service_client(static_cast<std::size_t>(it - clients_.begin()), ev.events);
    }
  }
  if (options_.wire_timing) advance_wire();
  sweep_dead_clients();
}

void SimBusServer::accept_clients() noexcept {
  for (;;) {
    UniqueFd fd(::accept4(listener_.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
    if (!fd.valid()) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        spdlog::error("sim:{}: accept: {}", name_, std::strerror(errno));
      }
      return;
    }
    if (const int sz = options_.client_sndbuf_bytes; sz > 0) {
      // Beyond wmem_max with CAP_NET_ADMIN; else as far as the kernel allows.
      if (::setsockopt(fd.get(), SOL_SOCKET, SO_SNDBUFFORCE, &sz, sizeof sz) != 0) {
        (void)::setsockopt(fd.get(), SOL_SOCKET, SO_SNDBUF, &sz, sizeof sz);
      }
    }
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = fd.get();
    if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd.get(), &ev) != 0) {
      spdlog::error("sim:{}: epoll_ctl: {}", name_, std::strerror(errno));
      continue;
    }
    try {
      Client c;
      c.fd = std::move(fd);
      c.number = next_client_number_;
      if (options_.wire_timing) c.fifo.resize(options_.tx_queue_frames);
      clients_.push_back(std::move(c));
    } catch (const std::bad_alloc&) {
      continue;  // fd closes; the client sees its connection drop
    }
    spdlog::debug("sim:{}: client #{} connected", name_, next_client_number_);
    ++next_client_number_;
    clients_connected_.fetch_add(1, std::memory_order_relaxed);
    clients_now_.store(clients_.size(), std::memory_order_relaxed);
  }
}

void SimBusServer::service_client(std::size_t index, std::uint32_t events) noexcept {
  if (clients_[index].dead) return;
  if ((events & EPOLLIN) == 0) {
    clients_[index].dead = (events & (EPOLLHUP | EPOLLERR)) != 0;
    return;
  }
  const int fd = clients_[index].fd.get();
  // Room for one byte more than a message: longer messages arrive truncated (SEQPACKET) and are
  // rejected by size.
  std::array<std::uint8_t, wire::kMessageSize + 1> buf{};
  for (int k = 0; k < kReadBatch; ++k) {
    if (options_.wire_timing && clients_[index].fifo_count == clients_[index].fifo.size()) {
      set_reading(clients_[index], false);  // its FIFO is full: let its socket fill up
      return;
    }
    const ssize_t r = ::recv(fd, buf.data(), buf.size(), MSG_DONTWAIT);
    if (r < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) clients_[index].dead = true;
      return;
    }
    if (r == 0 && peer_closed(fd)) {
      clients_[index].dead = true;
      return;
    }
    handle_message(index, std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(r)));
  }
}

void SimBusServer::handle_message(std::size_t index, std::span<const std::uint8_t> bytes) noexcept {
  const std::optional<wire::Message> msg = wire::decode(bytes);
  if (!msg) {
    reject(index,
           bytes.size() != wire::kMessageSize ? "wrong message size" : "reserved bytes not zero");
    return;
  }
  const can_frame frame = wire::to_frame(*msg);
  const std::string_view defect = frame_defect(frame);
  if (!defect.empty()) {
    reject(index, defect);
    return;
  }
  if (medium_down_.load(std::memory_order_relaxed)) {
    lost_medium_down_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const std::int64_t now = clock_ns(CLOCK_MONOTONIC);
  if (options_.wire_timing) {
    Client& c = clients_[index];
    c.fifo[(c.fifo_head + c.fifo_count) % c.fifo.size()] = Pending{frame, now, next_seq_++};
    ++c.fifo_count;
    if (!on_wire_) (void)start_next_frame(now);
    return;
  }
  // Accounting only: lay the frame on the virtual wire, forward it at once.
  const std::int64_t start = std::max(now, wire_free_ns_);
  account(frame, start, start - now);
  forward(frame, clients_[index].number, clock_ns(CLOCK_REALTIME));
}

void SimBusServer::account(const can_frame& frame, std::int64_t start_ns,
                           std::int64_t wait_ns) noexcept {
  const std::int64_t dt = load_.add(frame, start_ns);
  wire_free_ns_ = start_ns + dt;
  frames_.fetch_add(1, std::memory_order_relaxed);
  if ((frame.can_id & CAN_EFF_FLAG) == 0) ++frames_by_id_[frame.can_id & CAN_SFF_MASK];
  bits_.store(load_.bits(), std::memory_order_relaxed);
  busy_ns_.store(load_.busy_ns(), std::memory_order_relaxed);
  span_ns_.store(load_.span_ns(), std::memory_order_relaxed);
  peak_load_.store(load_.peak_window_load(), std::memory_order_relaxed);
  if (wait_ns > max_wait_ns_.load(std::memory_order_relaxed)) {
    max_wait_ns_.store(wait_ns, std::memory_order_relaxed);
  }
}

void SimBusServer::forward(const can_frame& frame, std::uint64_t sender,
                           std::int64_t t_ns) noexcept {
  std::array<std::uint8_t, wire::kMessageSize> out{};
  for (Client& c : clients_) {
    if (c.number == sender || c.dead) continue;
    wire::encode(wire::from_frame(frame, t_ns, c.dropped), out);
    if (::send(c.fd.get(), out.data(), out.size(), MSG_DONTWAIT | MSG_NOSIGNAL) ==
        static_cast<ssize_t>(out.size())) {
      continue;
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS) {
      ++c.dropped;
      dropped_.fetch_add(1, std::memory_order_relaxed);
      if (log_allowed(drop_log_after_ns_, drops_unlogged_)) {
        spdlog::warn(
            "sim:{}: client #{} receive queue full, frame dropped ({} drops for it, {} "
            "similar messages suppressed)",
            name_, c.number, c.dropped, std::exchange(drops_unlogged_, 0));
      }
    } else {
      c.dead = true;  // EPIPE / ECONNRESET: it is gone
    }
  }
}

// Wire timing: delivers every frame whose last bit has passed and puts the next one on the wire,
// then arms the timer for the one on the wire.
void SimBusServer::advance_wire() noexcept {
  std::int64_t now = clock_ns(CLOCK_MONOTONIC);
  while (on_wire_ && on_wire_->end_ns <= now) {
    const OnWire done = *on_wire_;
    on_wire_.reset();
    forward(done.frame, done.sender, clock_ns(CLOCK_REALTIME));
    if (!start_next_frame(now)) break;
    now = clock_ns(CLOCK_MONOTONIC);
  }
  itimerspec its{};  // all zero: disarm
  if (on_wire_) {
    its.it_value.tv_sec = static_cast<time_t>(on_wire_->end_ns / 1'000'000'000);
    its.it_value.tv_nsec = static_cast<long>(on_wire_->end_ns % 1'000'000'000);
  }
  if (::timerfd_settime(wire_timer_.get(), TFD_TIMER_ABSTIME, &its, nullptr) != 0) {
    spdlog::error("sim:{}: timerfd_settime: {}", name_, std::strerror(errno));
  }
}

// Arbitration among the head frames of the clients' FIFOs. Returns false when none is waiting.
bool SimBusServer::start_next_frame(std::int64_t now_ns) noexcept {
  Client* winner = nullptr;
  std::uint32_t best_key = 0;
  std::uint64_t best_seq = 0;
  for (Client& c : clients_) {
    if (c.fifo_count == 0) continue;
    const Pending& head = c.fifo[c.fifo_head];
    const std::uint32_t key = arbitration_key(head.frame);
    if (winner == nullptr || key < best_key || (key == best_key && head.seq < best_seq)) {
      winner = &c;
      best_key = key;
      best_seq = head.seq;
    }
  }
  if (winner == nullptr) return false;
  const Pending p = winner->fifo[winner->fifo_head];
  winner->fifo_head = (winner->fifo_head + 1) % winner->fifo.size();
  --winner->fifo_count;
  if (winner->paused && !winner->dead) set_reading(*winner, true);
  // The wire frees at the scheduled end of the previous frame even when this thread gets to it
  // late, so late wake-ups do not stretch the modelled timeline; after a stall longer than
  // 1 ms the timeline restarts near now instead of bursting out the backlog.
  const std::int64_t start = std::max({p.arrival_ns, wire_free_ns_, now_ns - 1'000'000});
  account(p.frame, start, start - p.arrival_ns);
  on_wire_ = OnWire{p.frame, winner->number, wire_free_ns_};
  return true;
}

void SimBusServer::set_reading(Client& c, bool on) noexcept {
  epoll_event ev{};
  ev.events = on ? EPOLLIN : 0U;  // EPOLLHUP / EPOLLERR are reported regardless
  ev.data.fd = c.fd.get();
  if (::epoll_ctl(epoll_.get(), EPOLL_CTL_MOD, c.fd.get(), &ev) != 0) {
    spdlog::error("sim:{}: epoll_ctl: {}", name_, std::strerror(errno));
    return;
  }
  c.paused = !on;
}

void SimBusServer::reject(std::size_t index, std::string_view why) noexcept {
  rejected_.fetch_add(1, std::memory_order_relaxed);
  if (log_allowed(reject_log_after_ns_, rejects_unlogged_)) {
    spdlog::warn("sim:{}: rejected message from client #{}: {} ({} similar messages suppressed)",
                 name_, clients_[index].number, why, std::exchange(rejects_unlogged_, 0));
  }
}

void SimBusServer::sweep_dead_clients() noexcept {
  const auto dead = std::remove_if(clients_.begin(), clients_.end(), [&](const Client& c) {
    if (!c.dead) return false;
    ::epoll_ctl(epoll_.get(), EPOLL_CTL_DEL, c.fd.get(), nullptr);
    spdlog::debug("sim:{}: client #{} disconnected", name_, c.number);
    return true;
  });
  clients_.erase(dead, clients_.end());
  clients_now_.store(clients_.size(), std::memory_order_relaxed);
}

SimBusServer::Stats SimBusServer::stats() const noexcept {
  Stats s{};
  s.frames = frames_.load(std::memory_order_relaxed);
  s.rejected = rejected_.load(std::memory_order_relaxed);
  s.dropped = dropped_.load(std::memory_order_relaxed);
  s.clients_connected = clients_connected_.load(std::memory_order_relaxed);
  s.clients_now = clients_now_.load(std::memory_order_relaxed);
  s.bits = bits_.load(std::memory_order_relaxed);
  s.busy_ns = busy_ns_.load(std::memory_order_relaxed);
  s.span_ns = span_ns_.load(std::memory_order_relaxed);
  s.average_load =
      s.span_ns > 0 ? static_cast<double>(s.busy_ns) / static_cast<double>(s.span_ns) : 0.0;
  s.peak_load = peak_load_.load(std::memory_order_relaxed);
  s.lost_medium_down = lost_medium_down_.load(std::memory_order_relaxed);
  s.max_wait_ns = max_wait_ns_.load(std::memory_order_relaxed);
  return s;
}

// ---------------------------------------------------------------------------------------------
// SimChannel

SimChannel::SimChannel(std::string bus) : name_("sim:" + bus) {
  if (!sim_bus_name_valid(bus)) {
    throw std::invalid_argument("invalid userspace CAN bus name '" + bus +
                                "': expected 1..64 characters of [A-Za-z0-9._-]");
  }
  // Blocking socket; every call passes MSG_DONTWAIT, so connect() completes synchronously.
  fd_.reset(::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0));
  if (!fd_.valid()) throw std::system_error(errno, std::generic_category(), name_ + ": socket");
  sockaddr_un addr{};
  const socklen_t len = make_address(bus, addr);
  if (::connect(fd_.get(), reinterpret_cast<const sockaddr*>(&addr), len) != 0) {
    if (errno == ECONNREFUSED || errno == ENOENT) {
      throw std::runtime_error("userspace CAN bus '" + bus +
                               "' is not running: start `hil-canbus --bus " + bus +
                               "` (hil run starts it for you)");
    }
    throw std::system_error(errno, std::generic_category(), name_ + ": connect");
  }
}

Status SimChannel::send(const can_frame& f) noexcept {
  if (!frame_valid(f)) return Status::invalid;
  if (closed_.load(std::memory_order_relaxed)) return Status::closed;
  std::array<std::uint8_t, wire::kMessageSize> buf{};
  wire::encode(wire::from_frame(f, 0, 0), buf);
  if (::send(fd_.get(), buf.data(), buf.size(), MSG_DONTWAIT | MSG_NOSIGNAL) ==
      static_cast<ssize_t>(buf.size())) {
    tx_frames_.fetch_add(1, std::memory_order_relaxed);
    return Status::ok;
  }
  const int err = errno;
  tx_errors_.fetch_add(1, std::memory_order_relaxed);
  if (err == EPIPE || err == ECONNRESET || err == ECONNREFUSED || err == ENOTCONN) {
    closed_.store(true, std::memory_order_relaxed);
    return Status::closed;
  }
  return Status::error;
}

Status SimChannel::receive(RxFrame& out, int timeout_ms) noexcept {
  const std::int64_t deadline_ns =
      clock_ns(CLOCK_MONOTONIC) + static_cast<std::int64_t>(std::max(timeout_ms, 0)) * 1'000'000;
  std::array<std::uint8_t, wire::kMessageSize + 1> buf{};
  for (;;) {
    if (closed_.load(std::memory_order_relaxed)) return Status::closed;
    const ssize_t r = ::recv(fd_.get(), buf.data(), buf.size(), MSG_DONTWAIT);
    if (r > 0) {
      const auto msg =
          wire::decode(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(r)));
      if (!msg) {
        rx_errors_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      rx_dropped_.store(msg->rx_dropped, std::memory_order_relaxed);
      const can_frame f = wire::to_frame(*msg);
      if (!filter_match(f, filters_) && !error_mask_match(f, err_mask_)) continue;
      out.frame = f;
      out.t_ns = msg->t_ns;
      rx_frames_.fetch_add(1, std::memory_order_relaxed);
      return Status::ok;
    }
    if (r == 0) {
      closed_.store(true, std::memory_order_relaxed);  // the server closed the connection
      return Status::closed;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      if (errno == ECONNRESET) {
        closed_.store(true, std::memory_order_relaxed);
        return Status::closed;
      }
      rx_errors_.fetch_add(1, std::memory_order_relaxed);
      return Status::error;
    }
    int wait_ms = -1;
    if (timeout_ms >= 0) {
      const std::int64_t left_ns = deadline_ns - clock_ns(CLOCK_MONOTONIC);
      if (left_ns <= 0) return Status::timeout;
      wait_ms = static_cast<int>((left_ns + 999'999) / 1'000'000);
    }
    pollfd p{fd_.get(), POLLIN, 0};
    const int pr = ::poll(&p, 1, wait_ms);
    if (pr == 0) return Status::timeout;
    if (pr < 0) {
      if (errno == EINTR) return Status::timeout;
      rx_errors_.fetch_add(1, std::memory_order_relaxed);
      return Status::error;
    }
  }
}

void SimChannel::set_filters(std::span<const can_filter> filters) {
  if (filters.size() > kMaxFilters) {
    throw std::invalid_argument(name_ + ": " + std::to_string(filters.size()) +
                                " filters, at most 512");
  }
  filters_.assign(filters.begin(), filters.end());
}

void SimChannel::set_error_filter(can_err_mask_t mask) { err_mask_ = mask & CAN_ERR_MASK; }

ChannelStats SimChannel::stats() const noexcept {
  return {tx_frames_.load(std::memory_order_relaxed), rx_frames_.load(std::memory_order_relaxed),
          tx_errors_.load(std::memory_order_relaxed), rx_errors_.load(std::memory_order_relaxed),
          rx_dropped_.load(std::memory_order_relaxed)};
}

}  // namespace hil::can
