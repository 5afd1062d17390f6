#pragma once
/// @file dashboard.hpp
/// `hil monitor web`: a live web dashboard of a running bench, over DDS only (like the other
/// `hil monitor` subcommands). One process reads every testbed topic and serves
///  - `GET /`             the page (nodes/hil/dashboard_page.html, embedded at build time; no
///                        external script: plain JS drawing on <canvas>);
///  - `GET /events`       a server-sent event stream (`text/event-stream`), one JSON update per
///                        push (at most --rate per second), the first one with the history;
///  - `GET /api/snapshot` the latest values as one JSON object (for curl); 404 otherwise.
///
/// Decimation: the server keeps the latest value of every signal and, once per push, appends it
/// to that signal's bounded ring (window_s x rate_hz points); a 1 kHz topic therefore costs the
/// browser rate_hz points per second. Signals that must not lose a short event between pushes
/// (thruster on-times) keep the largest magnitude seen since the last push instead of the latest.

#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <iosfwd>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bus/dds/messages.hpp"

namespace hil::launcher {

struct DashboardOptions {
  unsigned domain = 0;
  std::string listen = "127.0.0.1:8080";  ///< ADDR:PORT ([v6]:PORT); port 0 = any free port
  double rate_hz = 10.0;                  ///< pushes per second to each browser, at most
  double duration_s = 0.0;                ///< stop after this long (0: until SIGINT/SIGTERM)
  double window_s = 60.0;                 ///< wall seconds of history kept per plotted signal
};

/// An address to listen on, from `--listen`.
struct ListenAddress {
  std::string host;  ///< as given, without IPv6 brackets
  int port = 0;      ///< 0: any free port
  /// "host:port", with brackets around an IPv6 host.
  [[nodiscard]] std::string url_authority(int bound_port) const;
};

/// Parses "ADDR:PORT" or "[V6ADDR]:PORT" (port 0..65535). nullopt and `error` set otherwise.
std::optional<ListenAddress> parse_listen(const std::string& text, std::string& error);

/// One plotted point: the push it was taken at, sim time and value.
struct DashboardPoint {
  uint64_t seq = 0;
  double t_s = 0.0;
  double v = 0.0;
};

/// Bounded ring of the last `capacity` points of one signal (the oldest dropped first).
class SeriesRing {
 public:
  explicit SeriesRing(std::size_t capacity);
  void push(const DashboardPoint& p);
  /// The points with seq > `after`, oldest first.
  [[nodiscard]] std::vector<DashboardPoint> after(uint64_t after) const;
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return buf_.size(); }
  void clear() noexcept { size_ = head_ = 0; }

 private:
  std::vector<DashboardPoint> buf_;
  std::size_t head_ = 0;  // next slot to write
  std::size_t size_ = 0;
};

/// Everything the page shows, fed with bus messages (any thread, under its own lock) and read
/// as JSON by the HTTP threads. Holds no DDS or HTTP: unit-testable alone.
class DashboardState {
 public:
  using Clock = std::chrono::steady_clock;
  DashboardState(double window_s, double rate_hz);

  /// Feeds one sample of a testbed topic (also counted in that topic's traffic).
  void on(const msg::SimClock& m);
  void on(const msg::TruthState& m);
  void on(const msg::GyroSample& m);
  void on(const msg::AttitudeSample& m);
  void on(const msg::EncoderSample& m);
  void on(const msg::WheelCommand& m);
  void on(const msg::WheelTelemetry& m);
  void on(const msg::WheelEffect& m);
  void on(const msg::ThrusterCommand& m);
  void on(const msg::ThrusterEffect& m);
  void on(const msg::ThrusterTelemetry& m);
  void on(const msg::GimbalCommand& m);
  void on(const msg::GimbalEffect& m);
  void on(const msg::GimbalTelemetry& m);
  void on(const msg::DeviceHealth& m);
  void on(const msg::BusStats& m);
  void on(const msg::TimingStats& m);
  void on(const msg::FaultEvent& m);
  void on(const msg::FaultCommand& m);
  void on(const msg::NodeHealth& m);

  /// One push: appends every signal's value since the last push to its ring, measures the DDS
  /// traffic per topic over the interval, and wakes the streams waiting in wait_after().
  void sample(Clock::time_point now = Clock::now());

  /// The update for a browser that has everything up to push `after` (0: nothing yet, so the
  /// whole history): latest values, the points pushed since, health, timing, faults, counts.
  [[nodiscard]] nlohmann::json update(uint64_t after) const;
  /// The latest values without history (GET /api/snapshot).
  [[nodiscard]] nlohmann::json snapshot() const { return update(UINT64_MAX); }

  /// Blocks until a push after `after` exists, `timeout` passes or stop() is called.
  /// Returns the current push number (== `after` when nothing new).
  uint64_t wait_after(uint64_t after, std::chrono::milliseconds timeout) const;
  void stop();
  [[nodiscard]] bool stopped() const;
  [[nodiscard]] uint64_t seq() const;
  /// Samples of any testbed topic received so far.
  [[nodiscard]] uint64_t samples() const;

 private:
  struct Signal {
    std::string group, label, unit;
    bool peak = false;  // aggregate: largest magnitude since the last push, not the latest
    bool fresh = false;
    double v = 0.0, agg = 0.0, t_s = 0.0;
    uint64_t tick = 0;
    uint64_t received = 0;
    SeriesRing ring;
    explicit Signal(std::size_t cap) : ring(cap) {}
  };
  // Sets a signal's latest value (creating it on first use). Caller holds mu_.
  void set(const std::string& name, const char* group, const std::string& label, const char* unit, double v,
           int64_t t_ns, uint64_t tick, bool peak = false);
  void count(const char* topic);

  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  std::size_t capacity_;
  double rate_hz_;
  bool stop_ = false;
  uint64_t seq_ = 0;
  uint64_t run_ = 0;  // new runs seen on the domain (the sim clock went back)
  std::map<std::string, Signal> signals_;
  // Sim clock as SimClock says it.
  int64_t sim_t_ns_ = 0;
  uint64_t sim_tick_ = 0;
  bool sim_end_ = false;
  bool sim_seen_ = false;
  // DDS traffic: samples per topic, total and since the last push; rate over the last push.
  struct Traffic {
    uint64_t total = 0, interval = 0;
    double rate_hz = 0.0;
  };
  std::map<std::string, Traffic> traffic_;
  uint64_t samples_ = 0;
  uint64_t values_ = 0;  // signal values received
  uint64_t points_ = 0;  // points appended to rings
  std::optional<Clock::time_point> last_sample_;
  struct Seen {
    nlohmann::json j;
    Clock::time_point at;
  };
  std::map<std::string, Seen> nodes_, devices_, timing_;
  std::map<int, std::string> wheel_names_;  // model wheel index -> its device (DeviceHealth.wheel)
  std::string wheel_label(std::size_t i) const;
  std::deque<nlohmann::json> faults_;  // the last kMaxFaults
  uint64_t fault_count_ = 0;
};

/// The HTTP side: serves the page, the event stream and the snapshot of a DashboardState.
/// Several browsers at once (one worker thread each while its stream is open, up to a limit);
/// one that goes away is noticed at the next write (at most one push or keep-alive later).
class DashboardServer {
 public:
  explicit DashboardServer(std::shared_ptr<DashboardState> state);
  ~DashboardServer();
  DashboardServer(const DashboardServer&) = delete;
  DashboardServer& operator=(const DashboardServer&) = delete;

  /// Binds `addr` and starts serving on a thread of its own. Returns the bound port, or -1 with
  /// `error` set (address in use, not an address of this host).
  int start(const ListenAddress& addr, std::string& error);
  /// Ends every open stream and stops serving (joins the threads). Idempotent.
  void stop();
  /// Open /events streams now.
  [[nodiscard]] int streams() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The page served at `GET /`.
const std::string& dashboard_page();

/// `hil monitor web`. Prints `dashboard: http://ADDR:PORT/` (the bound port) on `out` once it
/// serves. Exit codes as the other monitor subcommands: 0 (stopped after --duration with
/// samples seen), 1 (--duration ended and no sample came), 2 (bad input: --listen, --rate, a
/// port that cannot be bound), 130 (SIGINT/SIGTERM).
int monitor_web(const DashboardOptions& o, std::ostream& out, std::ostream& err);

}  // namespace hil::launcher
