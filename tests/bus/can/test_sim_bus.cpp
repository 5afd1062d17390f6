// The userspace CAN bus: wire format, delivery semantics (vcan's), filters, malformed input,
// overflow, server lifetime, and the modelled wire (load accounting, wire timing with
// arbitration and back-pressure). The server runs on a std::thread; bus names are unique per
// process so parallel ctest runs do not collide.

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <ctime>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bus/can/bus_load.hpp"
#include "bus/can/frame.hpp"
#include "bus/can/sim_bus.hpp"

namespace hil::can {
namespace {

using namespace std::chrono_literals;

std::string unique_bus() {
  static int counter = 0;
  return "t" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

class ServerThread {
 public:
  explicit ServerThread(const std::string& name, SimBusOptions options = {})
      : server_(std::make_unique<SimBusServer>(name, options)),
        thread_([this] { server_->run(stop_); }) {}
  ~ServerThread() { stop(); }
  ServerThread(const ServerThread&) = delete;
  ServerThread& operator=(const ServerThread&) = delete;

  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  void destroy() {
    stop();
    server_.reset();
  }
  [[nodiscard]] SimBusServer::Stats stats() const { return server_->stats(); }

 private:
  std::atomic<bool> stop_{false};
  std::unique_ptr<SimBusServer> server_;
  std::thread thread_;
};

bool wait_for(const std::function<bool()>& done, std::chrono::milliseconds limit = 10s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

// The bus is non-blocking: a full transmit queue is Status::error, retried here.
Status send_retry(Channel& ch, const can_frame& f) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  Status s = ch.send(f);
  while (s == Status::error && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(1ms);
    s = ch.send(f);
  }
  return s;
}

can_frame seq_frame(canid_t id, std::uint32_t seq) {
  return make_frame(id,
                    {static_cast<std::uint8_t>(seq), static_cast<std::uint8_t>(seq >> 8),
                     static_cast<std::uint8_t>(seq >> 16), static_cast<std::uint8_t>(seq >> 24)});
}

std::uint32_t seq_of(const can_frame& f) {
  return static_cast<std::uint32_t>(f.data[0]) | static_cast<std::uint32_t>(f.data[1]) << 8 |
         static_cast<std::uint32_t>(f.data[2]) << 16 | static_cast<std::uint32_t>(f.data[3]) << 24;
}

UniqueFd connect_raw(const std::string& bus) {
  UniqueFd fd(::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0));
  const std::string path = sim_bus_address(bus);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.data(), path.size());
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size());
  EXPECT_EQ(::connect(fd.get(), reinterpret_cast<const sockaddr*>(&addr), len), 0)
      << std::strerror(errno);
  return fd;
}

// --- wire ------------------------------------------------------------------------------------

TEST(SimWire, LittleEndianLayout) {
  wire::Message m;
  m.t_ns = 0x0102030405060708;
  m.can_id = 0x80000123;
  m.dlc = 3;
  m.data = {0xA0, 0xA1, 0xA2, 0xA3, 0xA4, 0xA5, 0xA6, 0xA7};
  m.rx_dropped = 0x0A0B0C0D;
  std::array<std::uint8_t, wire::kMessageSize> b{};
  wire::encode(m, b);
  const std::array<std::uint8_t, wire::kMessageSize> expected = {
      0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01, 0x23, 0x01, 0x00, 0x80, 3,    0,
      0,    0,    0xA0, 0xA1, 0xA2, 0xA3, 0xA4, 0xA5, 0xA6, 0xA7, 0x0D, 0x0C, 0x0B, 0x0A};
  EXPECT_EQ(b, expected);
  const auto d = wire::decode(b);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->t_ns, m.t_ns);
  EXPECT_EQ(d->can_id, m.can_id);
  EXPECT_EQ(d->dlc, m.dlc);
  EXPECT_EQ(d->data, m.data);
  EXPECT_EQ(d->rx_dropped, m.rx_dropped);
}

TEST(SimWire, DecodeRejectsWrongSizeAndReservedBytes) {
  std::array<std::uint8_t, wire::kMessageSize + 1> b{};
  EXPECT_FALSE(wire::decode(std::span(b.data(), wire::kMessageSize - 1)).has_value());
  EXPECT_FALSE(wire::decode(std::span(b.data(), wire::kMessageSize + 1)).has_value());
  EXPECT_TRUE(wire::decode(std::span(b.data(), wire::kMessageSize)).has_value());
  b[14] = 1;
  EXPECT_FALSE(wire::decode(std::span(b.data(), wire::kMessageSize)).has_value());
}

// --- bus semantics ---------------------------------------------------------------------------

TEST(SimBus, ThreeClientsEachFrameReachesTheOtherTwoInOneOrder) {
  const std::string bus = unique_bus();
  ServerThread server(bus);
  std::vector<std::unique_ptr<Channel>> ch;
  for (int k = 0; k < 3; ++k) ch.push_back(open_channel("sim:" + bus));
  constexpr std::uint32_t kEach = 10;
  for (std::uint32_t i = 0; i < kEach; ++i) {
    for (std::uint32_t k = 0; k < 3; ++k) {
      ASSERT_EQ(send_retry(*ch[k], seq_frame(0x100 * (k + 1), i)), Status::ok);
    }
  }
  std::vector<std::vector<RxFrame>> got(3);
  for (std::size_t k = 0; k < 3; ++k) {
    for (std::uint32_t n = 0; n < 2 * kEach; ++n) {
      RxFrame rx{};
      ASSERT_EQ(ch[k]->receive(rx, 5000), Status::ok) << "client " << k << " frame " << n;
      got[k].push_back(rx);
    }
    RxFrame extra{};
    EXPECT_EQ(ch[k]->receive(extra, 100), Status::timeout) << "client " << k;
  }
  for (std::size_t k = 0; k < 3; ++k) {
    std::array<std::uint32_t, 3> next{};
    for (const RxFrame& rx : got[k]) {
      const std::size_t sender = rx.frame.can_id / 0x100 - 1;
      ASSERT_LT(sender, 3u);
      EXPECT_NE(sender, k) << "frame echoed to its sender";
      EXPECT_EQ(seq_of(rx.frame), next[sender]++) << "per-sender order";
    }
    // One global order: the server's stamps never go backwards along any client's stream.
    for (std::size_t n = 1; n < got[k].size(); ++n) EXPECT_LE(got[k][n - 1].t_ns, got[k][n].t_ns);
  }
  // A frame seen by two clients carries the same server stamp at both (client 2's frames).
  for (std::size_t n = 0, a = 0, b = 0; n < kEach; ++n) {
    while (got[0][a].frame.can_id != 0x300) ++a;
    while (got[1][b].frame.can_id != 0x300) ++b;
    EXPECT_EQ(got[0][a++].t_ns, got[1][b++].t_ns);
  }
  EXPECT_EQ(server.stats().frames, 3 * kEach);
  EXPECT_EQ(server.stats().clients_now, 3u);
}

TEST(SimBus, TenThousandFramesArriveInOrder) {
  const std::string bus = unique_bus();
  ServerThread server(bus);
  auto tx = open_channel("sim:" + bus);
  auto rx1 = open_channel("sim:" + bus);
  auto rx2 = open_channel("sim:" + bus);
  constexpr std::uint32_t kFrames = 10000;
  constexpr std::uint32_t kWindow = 100;  // well below one socket buffer: no drops by design
  for (std::uint32_t base = 0; base < kFrames; base += kWindow) {
    for (std::uint32_t seq = base; seq < base + kWindow; ++seq) {
      ASSERT_EQ(send_retry(*tx, seq_frame(seq % 0x800, seq)), Status::ok);
    }
    for (Channel* rx : {rx1.get(), rx2.get()}) {
      for (std::uint32_t seq = base; seq < base + kWindow; ++seq) {
        RxFrame f{};
        ASSERT_EQ(rx->receive(f, 5000), Status::ok) << rx->name() << " seq " << seq;
        ASSERT_EQ(seq_of(f.frame), seq);
        ASSERT_EQ(f.frame.can_id, seq % 0x800);
      }
    }
  }
  EXPECT_EQ(server.stats().frames, kFrames);
  EXPECT_EQ(server.stats().dropped, 0u);
  EXPECT_EQ(tx->stats().tx_frames, kFrames);
  EXPECT_EQ(rx1->stats().rx_frames, kFrames);
  EXPECT_EQ(rx2->stats().rx_dropped, 0u);
}

TEST(SimBus, FiltersAreAppliedPerClient) {
  const std::string bus = unique_bus();
  ServerThread server(bus);
  auto tx = open_channel("sim:" + bus);
  auto range = open_channel("sim:" + bus);
  auto none = open_channel("sim:" + bus);
  auto inverted = open_channel("sim:" + bus);
  const std::vector<can_filter> range_f = {{0x100, 0x700}};
  const std::vector<can_filter> inv_f = {{0x123 | CAN_INV_FILTER, CAN_SFF_MASK | CAN_EFF_FLAG}};
  range->set_filters(range_f);
  none->set_filters({});
  inverted->set_filters(inv_f);

  const std::vector<can_frame> sent = {make_frame(0x123, {1}), make_frame(0x223, {2}),
                                       make_frame(0x1FF, {3}),
                                       make_frame(0x100 | CAN_EFF_FLAG, {4})};
  for (const can_frame& f : sent) ASSERT_EQ(send_retry(*tx, f), Status::ok);

  auto collect = [](Channel& ch) {
    std::vector<canid_t> ids;
    RxFrame rx{};
    while (ch.receive(rx, 300) == Status::ok) ids.push_back(rx.frame.can_id);
    return ids;
  };
  EXPECT_EQ(collect(*range), (std::vector<canid_t>{0x123, 0x1FF, 0x100 | CAN_EFF_FLAG}));
  EXPECT_EQ(collect(*inverted), (std::vector<canid_t>{0x223, 0x1FF, 0x100 | CAN_EFF_FLAG}));
  EXPECT_TRUE(collect(*none).empty());
  EXPECT_EQ(none->stats().rx_frames, 0u);
}

TEST(SimBus, MalformedWireMessagesAreRejectedAndCountedBusKeepsWorking) {
  const std::string bus = unique_bus();
  ServerThread server(bus);
  auto rx = open_channel("sim:" + bus);
  const UniqueFd raw = connect_raw(bus);

  auto encoded = [](const can_frame& f) {
    std::array<std::uint8_t, wire::kMessageSize> b{};
    wire::encode(wire::from_frame(f, 0, 0), b);
    return std::vector<std::uint8_t>(b.begin(), b.end());
  };
  std::vector<std::vector<std::uint8_t>> bad;
  bad.emplace_back(5, 0xFF);    // too short
  bad.emplace_back(100, 0x00);  // too long
  bad.emplace_back();           // empty message
  bad.push_back(encoded(make_frame(0x123, {})));
  bad.back()[12] = 9;                              // dlc 9
  bad.push_back(encoded(make_frame(0x800, {1})));  // 12-bit id without EFF
  bad.push_back(encoded(make_frame(0x123, {1})));
  bad.back()[13] = 0x5A;                                        // reserved byte set
  bad.push_back(encoded(make_frame(CAN_ERR_FLAG | 0x40, {})));  // error frame from a client
  for (const auto& m : bad) {
    ASSERT_EQ(::send(raw.get(), m.data(), m.size(), MSG_NOSIGNAL), static_cast<ssize_t>(m.size()))
        << std::strerror(errno);
  }
  const auto good = encoded(make_frame(0x321, {7}));
  ASSERT_EQ(::send(raw.get(), good.data(), good.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(good.size()));

  RxFrame f{};
  ASSERT_EQ(rx->receive(f, 5000), Status::ok);
  EXPECT_EQ(frame_to_string(f.frame), "321#07");  // first frame through is the good one
  EXPECT_TRUE(wait_for([&] { return server.stats().rejected == bad.size(); }));
  EXPECT_EQ(server.stats().frames, 1u);

  auto tx = open_channel("sim:" + bus);
  ASSERT_EQ(send_retry(*tx, make_frame(0x322, {8})), Status::ok);
  ASSERT_EQ(rx->receive(f, 5000), Status::ok);
  EXPECT_EQ(frame_to_string(f.frame), "322#08");
  EXPECT_EQ(server.stats().rejected, bad.size());
  EXPECT_EQ(server.stats().clients_now, 3u);  // the misbehaving client stays connected
}

TEST(SimBus, AClientThatFallsBehindForABurstLosesNothing) {
  if (geteuid() != 0) GTEST_SKIP() << "needs CAP_NET_ADMIN for a send buffer past net.core.wmem_max (run as root)";
  const std::string bus = unique_bus();
  ServerThread server(bus);  // default: 4 MiB per client
  auto tx = open_channel("sim:" + bus);
  auto slow = open_channel("sim:" + bus);  // reads only after the burst
  constexpr std::uint32_t kFrames = 3000;  // ten times what the system's default queue holds
  for (std::uint32_t seq = 0; seq < kFrames; ++seq) ASSERT_EQ(send_retry(*tx, seq_frame(0x10, seq)), Status::ok);
  ASSERT_TRUE(wait_for([&] { return server.stats().frames == kFrames; }));
  EXPECT_EQ(server.stats().dropped, 0u);
  for (std::uint32_t seq = 0; seq < kFrames; ++seq) {
    RxFrame f{};
    ASSERT_EQ(slow->receive(f, 5000), Status::ok) << "seq " << seq;
    ASSERT_EQ(seq_of(f.frame), seq);
  }
  EXPECT_EQ(slow->stats().rx_dropped, 0u);
}

TEST(SimBus, FullClientQueueDropsAndCountsWithoutStallingTheBus) {
  const std::string bus = unique_bus();
  SimBusOptions small;
  small.client_sndbuf_bytes = 0;  // the system's default queue: 3000 frames overflow it
  ServerThread server(bus, small);
  auto tx = open_channel("sim:" + bus);
  auto fast = open_channel("sim:" + bus);
  auto slow = open_channel("sim:" + bus);  // does not read until the end
  constexpr std::uint32_t kFrames = 3000;
  constexpr std::uint32_t kWindow = 100;
  for (std::uint32_t base = 0; base < kFrames; base += kWindow) {
    for (std::uint32_t seq = base; seq < base + kWindow; ++seq) {
      ASSERT_EQ(send_retry(*tx, seq_frame(0x10, seq)), Status::ok);
    }
    for (std::uint32_t seq = base; seq < base + kWindow; ++seq) {
      RxFrame f{};
      ASSERT_EQ(fast->receive(f, 5000), Status::ok) << "seq " << seq;
      ASSERT_EQ(seq_of(f.frame), seq);
    }
  }
  ASSERT_TRUE(wait_for([&] { return server.stats().frames == kFrames; }));
  EXPECT_GT(server.stats().dropped, 0u);

  std::uint32_t slow_got = 0;
  std::uint32_t last = 0;
  RxFrame f{};
  while (slow->receive(f, 1000) == Status::ok) {
    EXPECT_TRUE(slow_got == 0 || seq_of(f.frame) > last) << "order kept across drops";
    last = seq_of(f.frame);
    ++slow_got;
  }
  // A marker after the drain carries the final drop count for the slow client.
  ASSERT_EQ(send_retry(*tx, make_frame(0x7FF, {})), Status::ok);
  while (true) {
    ASSERT_EQ(slow->receive(f, 5000), Status::ok);
    if (f.frame.can_id == 0x7FF) break;
    ++slow_got;
  }
  EXPECT_EQ(slow_got + slow->stats().rx_dropped, kFrames);
  EXPECT_EQ(slow->stats().rx_dropped, server.stats().dropped);
  EXPECT_EQ(fast->stats().rx_dropped, 0u);
}

TEST(SimBus, ServerGoneMeansClosed) {
  const std::string bus = unique_bus();
  ServerThread server(bus);
  auto a = open_channel("sim:" + bus);
  auto b = open_channel("sim:" + bus);
  ASSERT_TRUE(wait_for([&] { return server.stats().clients_now == 2; }));
  server.destroy();
  EXPECT_FALSE(sim_bus_running(bus));
  RxFrame f{};
  EXPECT_EQ(a->receive(f, 5000), Status::closed);
  EXPECT_EQ(a->send(make_frame(0x1, {})), Status::closed);
  EXPECT_EQ(b->send(make_frame(0x1, {})), Status::closed);
  EXPECT_EQ(b->receive(f, 0), Status::closed);
}

TEST(SimBus, SecondServerWithTheSameNameIsAnError) {
  const std::string bus = unique_bus();
  EXPECT_FALSE(sim_bus_running(bus));
  {
    const SimBusServer first(bus);
    EXPECT_TRUE(sim_bus_running(bus));
    try {
      const SimBusServer second(bus);
      ADD_FAILURE() << "second server started";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "userspace CAN bus '" + bus + "' is already running");
    }
    EXPECT_EQ(first.stats().clients_connected, 0u);  // sim_bus_running() does not connect
  }
  EXPECT_FALSE(sim_bus_running(bus));
  const SimBusServer again(bus);
  EXPECT_EQ(again.name(), bus);
  EXPECT_THROW(SimBusServer("bad name"), std::invalid_argument);
  EXPECT_THROW(SimBusServer(""), std::invalid_argument);
}

// --- the modelled wire -----------------------------------------------------------------------

TEST(SimBusWire, AccountingOnlyCountsWireTimeAndForwardsAtOnce) {
  const std::string bus = unique_bus();
  ServerThread server(bus);  // default: 1 Mbit/s, accounting only
  auto tx = open_channel("sim:" + bus);
  auto rx = open_channel("sim:" + bus);
  const std::vector<can_frame> sent = {make_frame(0x080, {1}),
                                       make_frame(0x211, {1, 2, 3, 4, 5, 6, 7, 8}),
                                       make_frame(CAN_EFF_FLAG | 0x1234, {1, 2})};
  std::uint64_t bits = 0;
  std::int64_t busy = 0;
  for (const can_frame& f : sent) {
    ASSERT_EQ(send_retry(*tx, f), Status::ok);
    bits += frame_bits(f);
    busy += frame_time_ns(f, kDefaultBitrate);
  }
  for (std::size_t i = 0; i < sent.size(); ++i) {
    RxFrame f{};
    ASSERT_EQ(rx->receive(f, 5000), Status::ok);
    EXPECT_EQ(f.frame.can_id, sent[i].can_id);  // arrival order: no arbitration without timing
  }
  ASSERT_TRUE(wait_for([&] { return server.stats().frames == sent.size(); }));
  const SimBusServer::Stats st = server.stats();
  EXPECT_EQ(st.bits, bits);
  EXPECT_EQ(bits, 65u + 135u + 100u);
  EXPECT_EQ(st.busy_ns, busy);
  EXPECT_GE(st.span_ns, st.busy_ns);  // frames do not overlap on the wire timeline
  EXPECT_GT(st.average_load, 0.0);
  EXPECT_LE(st.average_load, 1.0);
  EXPECT_GT(st.peak_load, 0.0);
  EXPECT_GE(st.max_wait_ns, 0);
}

TEST(SimBusWire, OptionsAreChecked) {
  EXPECT_THROW(SimBusServer(unique_bus(), SimBusOptions{0, false, 64, 100'000'000}),
               std::invalid_argument);
  EXPECT_THROW(SimBusServer(unique_bus(), SimBusOptions{kDefaultBitrate, true, 0, 100'000'000}),
               std::invalid_argument);
  EXPECT_THROW(SimBusServer(unique_bus(), SimBusOptions{kDefaultBitrate, false, 64, 0}),
               std::invalid_argument);
  const SimBusServer ok(unique_bus(), SimBusOptions{250'000, true, 8, 1'000'000});
  EXPECT_EQ(ok.options().bitrate_bps, 250'000u);
  EXPECT_TRUE(ok.options().wire_timing);
}

// While one long frame is on a slow wire, four frames wait: the head frames of the waiting
// clients arbitrate by identifier each time the wire frees, and a client's own frames keep the
// order it sent them in (B sends 0x300 before 0x050, so 0x050 waits behind its own 0x300).
TEST(SimBusWire, ArbitrationUnderContentionKeepsEachSendersOrder) {
  constexpr std::uint32_t kBitrate = 250;  // 8-byte frame 540 ms, 0-byte frame 220 ms
  const std::string bus = unique_bus();
  ServerThread server(bus, SimBusOptions{kBitrate, true, 64, 100'000'000});
  auto a = open_channel("sim:" + bus);
  auto b = open_channel("sim:" + bus);
  auto c = open_channel("sim:" + bus);
  auto d = open_channel("sim:" + bus);
  auto observer = open_channel("sim:" + bus);
  ASSERT_TRUE(wait_for([&] { return server.stats().clients_now == 5; }));

  const std::int64_t t0 = monotonic_ns();
  ASSERT_EQ(a->send(make_frame(0x700, {1, 2, 3, 4, 5, 6, 7, 8})), Status::ok);
  ASSERT_TRUE(wait_for([&] { return server.stats().frames == 1; }));  // 0x700 is on the wire
  ASSERT_EQ(b->send(make_frame(0x300, {})), Status::ok);
  ASSERT_EQ(b->send(make_frame(0x050, {})), Status::ok);
  ASSERT_EQ(c->send(make_frame(0x100, {})), Status::ok);
  ASSERT_EQ(d->send(make_frame(0x200, {})), Status::ok);

  std::vector<canid_t> order;
  for (int i = 0; i < 5; ++i) {
    RxFrame f{};
    ASSERT_EQ(observer->receive(f, 10000), Status::ok) << "frame " << i;
    order.push_back(f.frame.can_id);
  }
  const std::int64_t elapsed = monotonic_ns() - t0;
  EXPECT_EQ(order, (std::vector<canid_t>{0x700, 0x100, 0x200, 0x300, 0x050}));
  // Causality, not timing: nothing is delivered before its last bit has passed, so the five
  // frames took at least their wire time.
  const std::int64_t wire = bits_time_ns(135 + 4 * 55, kBitrate);
  EXPECT_GE(elapsed, wire);
  const SimBusServer::Stats st = server.stats();
  EXPECT_EQ(st.frames, 5u);
  EXPECT_EQ(st.busy_ns, wire);
  EXPECT_GE(st.max_wait_ns, bits_time_ns(135 + 3 * 55, kBitrate) - 50'000'000);  // 0x050 waited

  // Every other client saw the wire's order too; the sender of each frame did not see it.
  auto drain = [](Channel& ch) {
    std::vector<canid_t> ids;
    RxFrame f{};
    while (ch.receive(f, 200) == Status::ok) ids.push_back(f.frame.can_id);
    return ids;
  };
  EXPECT_EQ(drain(*a), (std::vector<canid_t>{0x100, 0x200, 0x300, 0x050}));
  EXPECT_EQ(drain(*b), (std::vector<canid_t>{0x700, 0x100, 0x200}));
  EXPECT_EQ(drain(*c), (std::vector<canid_t>{0x700, 0x200, 0x300, 0x050}));
}

// A client whose transmit FIFO is full is not read: its socket fills and send() reports
// Status::error, as a full kernel queue would; the frames already queued still go out in order.
TEST(SimBusWire, FullTransmitQueueBacksUpIntoTheSender) {
  constexpr std::uint32_t kBitrate = 1000;  // 0-byte frame 55 ms: the wire drains slowly
  const std::string bus = unique_bus();
  ServerThread server(bus, SimBusOptions{kBitrate, true, 4, 100'000'000});
  auto tx = open_channel("sim:" + bus);
  auto rx = open_channel("sim:" + bus);
  std::uint32_t accepted = 0;
  Status s = Status::ok;
  for (std::uint32_t i = 0; i < 100000 && s == Status::ok; ++i) {
    s = tx->send(seq_frame(0x10, i));
    if (s == Status::ok) ++accepted;
  }
  EXPECT_EQ(s, Status::error);
  EXPECT_GT(accepted, 4u);
  EXPECT_EQ(tx->stats().tx_errors, 1u);
  // The first frames arrive in order; the bus keeps working.
  for (std::uint32_t i = 0; i < 3; ++i) {
    RxFrame f{};
    ASSERT_EQ(rx->receive(f, 5000), Status::ok);
    EXPECT_EQ(seq_of(f.frame), i);
  }
  EXPECT_EQ(server.stats().dropped, 0u);
}

TEST(SimChannel, NameFdStatsTimestampsAndInvalidFrames) {
  const std::string bus = unique_bus();
  ServerThread server(bus);
  auto tx = open_channel("sim:" + bus);
  auto rx = open_channel("sim:" + bus);
  EXPECT_EQ(tx->name(), "sim:" + bus);

  RxFrame f{};
  EXPECT_EQ(rx->receive(f, 0), Status::timeout);
  EXPECT_EQ(rx->receive(f, 20), Status::timeout);

  can_frame bad = make_frame(0x1, {});
  bad.can_dlc = 9;
  EXPECT_EQ(tx->send(bad), Status::invalid);
  EXPECT_EQ(tx->send(make_frame(0x800, {})), Status::invalid);
  EXPECT_EQ(tx->send(make_frame(CAN_ERR_FLAG | 0x40, {})), Status::invalid);

  rx->set_error_filter(CAN_ERR_MASK);  // accepted; the sim bus has no error frames
  const std::int64_t before = realtime_ns();
  ASSERT_EQ(send_retry(*tx, make_frame(0x1ABCDEF0 | CAN_EFF_FLAG, {1, 2})), Status::ok);
  pollfd p{rx->fd(), POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 5000), 1);
  ASSERT_EQ(rx->receive(f, 0), Status::ok);
  const std::int64_t after = realtime_ns();
  EXPECT_EQ(frame_to_string(f.frame), "1ABCDEF0#0102");
  EXPECT_GE(f.t_ns, before - 1'000'000'000);  // generous: the server stamps on receipt
  EXPECT_LE(f.t_ns, after + 1'000'000'000);

  EXPECT_EQ(tx->stats().tx_frames, 1u);
  EXPECT_EQ(tx->stats().tx_errors, 0u);
  EXPECT_EQ(rx->stats().rx_frames, 1u);
  EXPECT_EQ(rx->stats().rx_errors, 0u);
  EXPECT_EQ(tx->stats().rx_frames, 0u);  // not echoed

  const std::vector<can_filter> too_many(kMaxFilters + 1, can_filter{0, 0});
  EXPECT_THROW(rx->set_filters(too_many), std::invalid_argument);
}

}  // namespace
}  // namespace hil::can
