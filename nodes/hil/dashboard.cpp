// `hil monitor web`: the live dashboard of a running bench, over DDS only (dashboard.hpp).
#include "nodes/hil/dashboard.hpp"

#include <fmt/format.h>
#include <httplib.h>
#include <netdb.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <ostream>
#include <thread>

#include "bus/dds/topics.hpp"
#include "nodes/hil/dashboard_page.inc"  // generated at configure time from dashboard_page.html
#include "nodes/hil/monitor.hpp"
#include "nodes/hil/monitor_json.hpp"

namespace hil::launcher {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr std::size_t kMaxFaults = 50;
constexpr double kRateAverage_s = 1.0;  // [s] time constant of the DDS traffic rates
// Worker threads of the HTTP server: every open /events stream holds one, so streams are
// limited below it and a page or a snapshot always finds a free one.
constexpr std::size_t kWorkers = 16;
constexpr int kMaxStreams = 12;


double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

// ---- --listen --------------------------------------------------------------------------------

std::string ListenAddress::url_authority(int bound_port) const {
  return host.find(':') != std::string::npos ? fmt::format("[{}]:{}", host, bound_port)
                                             : fmt::format("{}:{}", host, bound_port);
}

std::optional<ListenAddress> parse_listen(const std::string& text, std::string& error) {
  ListenAddress a;
  std::string port;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find("]:");
    if (close == std::string::npos) {
      error = "an IPv6 address in brackets needs a port after it, e.g. [::1]:8080";
      return std::nullopt;
    }
    a.host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos) {
      error = "no port: expected ADDR:PORT, e.g. 127.0.0.1:8080 (port 0: any free port)";
      return std::nullopt;
    }
    a.host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (a.host.find(':') != std::string::npos) {
      error = "an IPv6 address goes in brackets, e.g. [::1]:8080";
      return std::nullopt;
    }
  }
  if (a.host.empty()) {
    error = "no address before the port (127.0.0.1: this host only; 0.0.0.0: every interface)";
    return std::nullopt;
  }
  if (port.empty() || port.size() > 5 || !std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
      std::stoi(port) > 65535) {
    error = fmt::format("port '{}' is not a number in 0..65535", port);
    return std::nullopt;
  }
  a.port = std::stoi(port);
  return a;
}

// ---- SeriesRing ------------------------------------------------------------------------------

SeriesRing::SeriesRing(std::size_t capacity) : buf_(std::max<std::size_t>(capacity, 1)) {}

void SeriesRing::push(const DashboardPoint& p) {
  buf_[head_] = p;
  head_ = (head_ + 1) % buf_.size();
  size_ = std::min(size_ + 1, buf_.size());
}

std::vector<DashboardPoint> SeriesRing::after(uint64_t after) const {
  std::vector<DashboardPoint> v;
  const std::size_t first = (head_ + buf_.size() - size_) % buf_.size();
  for (std::size_t i = 0; i < size_; ++i) {
    const auto& p = buf_[(first + i) % buf_.size()];
    if (p.seq > after) v.push_back(p);
  }
  return v;
}

// ---- DashboardState --------------------------------------------------------------------------

DashboardState::DashboardState(double window_s, double rate_hz)
    : capacity_(static_cast<std::size_t>(std::max(1.0, std::ceil(window_s * rate_hz)))), rate_hz_(rate_hz) {}

void DashboardState::set(const std::string& name, const char* group, const std::string& label, const char* unit,
                         double v, int64_t t_ns, uint64_t tick, bool peak) {
  auto it = signals_.find(name);
  if (it == signals_.end()) {
    it = signals_.emplace(name, Signal(capacity_)).first;
    it->second.group = group;
    it->second.label = label;
    it->second.unit = unit;
    it->second.peak = peak;
  }
  auto& s = it->second;
  if (s.label != label) s.label = label;  // a wheel's device name, known once its health came
  s.v = v;
  s.t_s = static_cast<double>(t_ns) * 1e-9;
  s.tick = tick;
  ++s.received;
  ++values_;
  if (!s.fresh || !peak || std::fabs(v) > std::fabs(s.agg)) s.agg = v;
  s.fresh = true;
}

void DashboardState::count(const char* topic) {
  auto& t = traffic_[topic];
  ++t.total;
  ++t.interval;
  ++samples_;
}

void DashboardState::on(const msg::SimClock& m) {
  std::lock_guard lk(mu_);
  count("SimClock");
  // A clock going backwards is a new run on the domain: its history starts afresh.
  if (sim_seen_ && m.tick + 1 < sim_tick_) {
    for (auto& [n, s] : signals_) s.ring.clear();
    faults_.clear();
    ++run_;
  }
  sim_t_ns_ = m.t_ns;
  sim_tick_ = m.tick;
  sim_end_ = m.end;
  sim_seen_ = true;
}

void DashboardState::on(const msg::TruthState& m) {
  std::lock_guard lk(mu_);
  count("TruthState");
  const double w = m.q_BN[0], x = m.q_BN[1], y = m.q_BN[2], z = m.q_BN[3];
  // Euler 3-2-1 (yaw, pitch, roll) of B relative to N, and the total rotation angle from N.
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  const double pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  const double angle = 2.0 * std::atan2(std::sqrt(x * x + y * y + z * z), std::fabs(w));
  set("att.roll", "attitude", "roll (3-2-1)", "deg", roll * kRadToDeg, m.t_ns, m.tick);
  set("att.pitch", "attitude", "pitch (3-2-1)", "deg", pitch * kRadToDeg, m.t_ns, m.tick);
  set("att.yaw", "attitude", "yaw (3-2-1)", "deg", yaw * kRadToDeg, m.t_ns, m.tick);
  set("att.angle", "attitude", "rotation from N", "deg", angle * kRadToDeg, m.t_ns, m.tick);
  if (m.has_target) {
    // Against the scenario's target: the angle (as summary.json has it) and the error rotation
    // q_err = conj(target) * q_BN as a rotation vector, in the target frame's axes.
    const double tw = m.target_q_BN[0], tx = -m.target_q_BN[1], ty = -m.target_q_BN[2], tz = -m.target_q_BN[3];
    double ew = tw * w - tx * x - ty * y - tz * z;
    double ex = tw * x + tx * w + ty * z - tz * y;
    double ey = tw * y - tx * z + ty * w + tz * x;
    double ez = tw * z + tx * y - ty * x + tz * w;
    if (ew < 0.0) ew = -ew, ex = -ex, ey = -ey, ez = -ez;  // the short way round
    const double vn = std::sqrt(ex * ex + ey * ey + ez * ez);
    const double scale = vn > 1e-12 ? 2.0 * std::atan2(vn, ew) / vn : 2.0;
    set("att_err.angle", "attitude_error", "angle to target", "deg", m.attitude_error_rad * kRadToDeg, m.t_ns,
        m.tick);
    set("att_err.x", "attitude_error", "error rotation x", "deg", ex * scale * kRadToDeg, m.t_ns, m.tick);
    set("att_err.y", "attitude_error", "error rotation y", "deg", ey * scale * kRadToDeg, m.t_ns, m.tick);
    set("att_err.z", "attitude_error", "error rotation z", "deg", ez * scale * kRadToDeg, m.t_ns, m.tick);
  }
  static constexpr const char* kQ[] = {"q_BN.w", "q_BN.x", "q_BN.y", "q_BN.z"};
  for (std::size_t i = 0; i < 4; ++i) set(kQ[i], "", kQ[i], "", m.q_BN[i], m.t_ns, m.tick);
  static constexpr const char* kAxis[] = {"x", "y", "z"};
  double n2 = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    set(fmt::format("rate.{}", kAxis[i]), "rate", fmt::format("omega_BN_B {}", kAxis[i]), "deg/s",
        m.omega_BN_B[i] * kRadToDeg, m.t_ns, m.tick);
    n2 += m.omega_BN_B[i] * m.omega_BN_B[i];
  }
  set("rate.norm", "rate", "|omega_BN_B|", "deg/s", std::sqrt(n2) * kRadToDeg, m.t_ns, m.tick);
  set("momentum.H_N", "", "|H_N|", "N m s", std::hypot(m.H_N[0], m.H_N[1], m.H_N[2]), m.t_ns, m.tick);
  for (std::size_t i = 0; i < std::min<std::size_t>(m.wheel_count, msg::kMaxWheels); ++i) {
    set(fmt::format("truth_wheel_speed.{}", i), "", wheel_label(i) + " rotor (truth)", "rad/s",
        m.wheel_speed_rad_s[i], m.t_ns, m.tick);
  }
}

void DashboardState::on(const msg::GyroSample& m) {
  std::lock_guard lk(mu_);
  count("GyroSample");
  static constexpr const char* kAxis[] = {"x", "y", "z"};
  for (std::size_t i = 0; i < 3; ++i) {
    set(fmt::format("gyro.{}", kAxis[i]), "", fmt::format("gyro {}", kAxis[i]), "deg/s", m.omega_BN_B[i] * kRadToDeg,
        m.t_ns, m.tick);
  }
}

void DashboardState::on(const msg::AttitudeSample& m) {
  std::lock_guard lk(mu_);
  count("AttitudeSample");
  set("star_tracker.valid", "", "star tracker valid", "", m.valid ? 1.0 : 0.0, m.t_ns, m.tick);
}

void DashboardState::on(const msg::EncoderSample& m) {
  std::lock_guard lk(mu_);
  count("EncoderSample");
  for (std::size_t i = 0; i < std::min<std::size_t>(m.count, msg::kMaxJoints); ++i) {
    set(fmt::format("encoder_angle.{}", i), "", fmt::format("joint {} encoder", i), "deg", m.angle_rad[i] * kRadToDeg,
        m.t_ns, m.tick);
  }
}

void DashboardState::on(const msg::WheelCommand& m) {
  std::lock_guard lk(mu_);
  count("WheelCommand");
  for (std::size_t i = 0; i < std::min<std::size_t>(m.count, msg::kMaxWheels); ++i) {
    set(fmt::format("wheel_cmd.{}", i), "wheel_torque", wheel_label(i) + " command", "N m", m.torque_Nm[i],
        m.t_ns, m.tick);
  }
}

void DashboardState::on(const msg::WheelTelemetry& m) {
  std::lock_guard lk(mu_);
  count("WheelTelemetry");
  set(fmt::format("wheel_speed.{}", m.wheel), "wheel_speed", wheel_label(m.wheel), "rad/s", m.speed_rad_s,
      m.t_ns, m.tick);
  set(fmt::format("wheel_torque.{}", m.wheel), "wheel_torque", wheel_label(m.wheel) + " telemetry", "N m",
      m.torque_Nm, m.t_ns, m.tick);
}

void DashboardState::on(const msg::WheelEffect& m) {
  std::lock_guard lk(mu_);
  count("WheelEffect");
  set(fmt::format("wheel_effect.{}", m.wheel), "", wheel_label(m.wheel) + " applied", "N m", m.torque_Nm,
      m.t_ns, m.tick);
}

void DashboardState::on(const msg::ThrusterCommand& m) {
  std::lock_guard lk(mu_);
  count("ThrusterCommand");
  for (std::size_t i = 0; i < std::min<std::size_t>(m.count, msg::kMaxThrusters); ++i) {
    set(fmt::format("thruster_cmd.{}", i), "", fmt::format("thruster {} command", i), "ms", m.on_time_s[i] * 1e3,
        m.t_ns, m.tick, true);
  }
}

void DashboardState::on(const msg::ThrusterEffect& m) {
  std::lock_guard lk(mu_);
  count("ThrusterEffect");
  set(fmt::format("thruster_on.{}", m.thruster), "thrusters", fmt::format("thruster {}", m.thruster), "ms",
      m.on_time_s * 1e3, m.t_ns, m.tick, true);
}

void DashboardState::on(const msg::ThrusterTelemetry& m) {
  std::lock_guard lk(mu_);
  count("ThrusterTelemetry");
  set(fmt::format("thruster_cycles.{}", m.thruster), "", fmt::format("thruster {} valve cycles", m.thruster), "",
      static_cast<double>(m.cycles), m.t_ns, m.tick);
}

void DashboardState::on(const msg::GimbalCommand& m) {
  std::lock_guard lk(mu_);
  count("GimbalCommand");
  for (std::size_t i = 0; i < std::min<std::size_t>(m.count, msg::kMaxJoints); ++i) {
    set(fmt::format("gimbal_cmd.{}", i), "gimbal_torque", fmt::format("joint {} command", i), "N m", m.torque_Nm[i],
        m.t_ns, m.tick);
  }
}

void DashboardState::on(const msg::GimbalEffect& m) {
  std::lock_guard lk(mu_);
  count("GimbalEffect");
  set(fmt::format("gimbal_effect.{}", m.joint), "", fmt::format("joint {} applied", m.joint), "N m", m.torque_Nm,
      m.t_ns, m.tick);
}

void DashboardState::on(const msg::GimbalTelemetry& m) {
  std::lock_guard lk(mu_);
  count("GimbalTelemetry");
  set(fmt::format("gimbal_angle.{}", m.joint), "gimbal_angle", fmt::format("joint {}", m.joint), "deg",
      m.angle_rad * kRadToDeg, m.t_ns, m.tick);
  set(fmt::format("gimbal_rate.{}", m.joint), "", fmt::format("joint {} rate", m.joint), "deg/s",
      m.rate_rad_s * kRadToDeg, m.t_ns, m.tick);
  set(fmt::format("gimbal_torque.{}", m.joint), "gimbal_torque", fmt::format("joint {} telemetry", m.joint), "N m",
      m.torque_Nm, m.t_ns, m.tick);
}

void DashboardState::on(const msg::DeviceHealth& m) {
  std::lock_guard lk(mu_);
  count("DeviceHealth");
  devices_[std::string(msg::get_text(m.device))] = {json(m), Clock::now()};
  if (m.wheel >= 0) wheel_names_[m.wheel] = std::string(msg::get_text(m.device));
}

// "rw_x" once its device's health named it, "wheel 0" before.
std::string DashboardState::wheel_label(std::size_t i) const {
  const auto it = wheel_names_.find(static_cast<int>(i));
  return it != wheel_names_.end() ? it->second : fmt::format("wheel {}", i);
}

void DashboardState::on(const msg::BusStats& m) {
  std::lock_guard lk(mu_);
  count("BusStats");
  const std::string bus(msg::get_text(m.bus));
  set("bus_load." + bus, "bus", fmt::format("bus {} ({}){}", bus, msg::get_text(m.channel), m.selected ? "" : ", standby"),
      "%", m.load_pct, m.t_ns, 0);
  set("bus_peak." + bus, "", fmt::format("bus {} peak 100 ms window", bus), "%", m.peak_pct, m.t_ns, 0);
  set("bus_frames." + bus, "", fmt::format("bus {} frames", bus), "", static_cast<double>(m.frames), m.t_ns, 0);
  set("bus_error_frames." + bus, "", fmt::format("bus {} error frames", bus), "", static_cast<double>(m.error_frames),
      m.t_ns, 0);
}

void DashboardState::on(const msg::TimingStats& m) {
  std::lock_guard lk(mu_);
  count("TimingStats");
  timing_[fmt::format("{}/{}", msg::get_text(m.node), msg::get_text(m.path))] = {json(m), Clock::now()};
}

void DashboardState::on(const msg::FaultEvent& m) {
  std::lock_guard lk(mu_);
  count("FaultEvent");
  json j = m;
  j["n"] = ++fault_count_;
  faults_.push_back(std::move(j));
  while (faults_.size() > kMaxFaults) faults_.pop_front();
}

void DashboardState::on(const msg::FaultCommand&) {
  std::lock_guard lk(mu_);
  count("FaultCommand");  // its outcome comes as FaultEvents
}

void DashboardState::on(const msg::NodeHealth& m) {
  std::lock_guard lk(mu_);
  count("NodeHealth");
  nodes_[std::string(msg::get_text(m.node))] = {json(m), Clock::now()};
}

void DashboardState::sample(Clock::time_point now) {
  {
    std::lock_guard lk(mu_);
    const double dt = last_sample_ ? seconds(now - *last_sample_) : 0.0;
    last_sample_ = now;
    for (auto& [topic, t] : traffic_) {
      // Averaged over about a second (first-order filter): health and timing topics come in
      // bursts that a per-push rate would show as spikes.
      if (dt > 0.0) {
        const double inst = static_cast<double>(t.interval) / dt;
        t.rate_hz += (inst - t.rate_hz) * std::min(1.0, dt / kRateAverage_s);
      }
      t.interval = 0;
      // Not counted as received values: these are the dashboard's own measurement.
      auto& s = signals_.try_emplace("dds_rate." + topic, capacity_).first->second;
      s.group = "dds";
      s.label = topic;
      s.unit = "1/s";
      s.v = s.agg = t.rate_hz;
      s.t_s = static_cast<double>(sim_t_ns_) * 1e-9;
      s.tick = sim_tick_;
      s.fresh = dt > 0.0;
    }
    ++seq_;
    for (auto& [name, s] : signals_) {
      if (!s.fresh) continue;
      s.ring.push({seq_, s.t_s, s.agg});
      s.fresh = false;
      if (name.rfind("dds_rate.", 0) != 0) ++points_;
    }
  }
  cv_.notify_all();
}

json DashboardState::update(uint64_t after) const {
  std::lock_guard lk(mu_);
  const auto now = Clock::now();
  const bool history = after != UINT64_MAX;
  json j;
  j["seq"] = seq_;
  j["run"] = run_;
  j["rate_hz"] = rate_hz_;
  j["window_points"] = capacity_;
  j["sim"] = {{"seen", sim_seen_}, {"t_s", static_cast<double>(sim_t_ns_) * 1e-9}, {"tick", sim_tick_}, {"end", sim_end_}};
  json sig = json::object();
  for (const auto& [name, s] : signals_) {
    json e = {{"group", s.group}, {"label", s.label}, {"unit", s.unit}, {"v", s.v},
              {"t_s", s.t_s},     {"tick", s.tick},   {"n", s.received}};
    if (history) {
      json pts = json::array();
      for (const auto& p : s.ring.after(after)) pts.push_back({p.t_s, p.v});
      e["pts"] = std::move(pts);
    }
    sig[name] = std::move(e);
  }
  j["signals"] = std::move(sig);
  auto rows = [&](const std::map<std::string, Seen>& m) {
    json a = json::array();
    for (const auto& [k, v] : m) {
      json r = v.j;
      r["age_s"] = seconds(now - v.at);
      a.push_back(std::move(r));
    }
    return a;
  };
  j["nodes"] = rows(nodes_);
  j["devices"] = rows(devices_);
  j["timing"] = rows(timing_);
  j["faults"] = json(faults_);
  j["fault_count"] = fault_count_;
  json topics = json::object();
  for (const auto& [t, tr] : traffic_) topics[t] = {{"count", tr.total}, {"rate_hz", tr.rate_hz}};
  j["stats"] = {{"samples", samples_},
                {"values", values_},
                {"points", points_},
                {"decimated", values_ - points_},
                {"topics", std::move(topics)}};
  return j;
}

uint64_t DashboardState::wait_after(uint64_t after, std::chrono::milliseconds timeout) const {
  std::unique_lock lk(mu_);
  cv_.wait_for(lk, timeout, [&] { return stop_ || seq_ > after; });
  return seq_;
}

void DashboardState::stop() {
  {
    std::lock_guard lk(mu_);
    stop_ = true;
  }
  cv_.notify_all();
}

bool DashboardState::stopped() const {
  std::lock_guard lk(mu_);
  return stop_;
}

uint64_t DashboardState::seq() const {
  std::lock_guard lk(mu_);
  return seq_;
}

uint64_t DashboardState::samples() const {
  std::lock_guard lk(mu_);
  return samples_;
}

// ---- DashboardServer -------------------------------------------------------------------------

const std::string& dashboard_page() {
  static const std::string page(kDashboardPage);
  return page;
}

struct DashboardServer::Impl {
  std::shared_ptr<DashboardState> state;
  httplib::Server svr;
  std::thread thread;
  std::atomic<bool> stopping{false};
  std::atomic<int> streams{0};
  std::atomic<bool> done{false};  // listen_after_bind() returned
};

namespace {
// Counts an open stream for as long as its content provider lives (the response owns it).
struct StreamGuard {
  std::atomic<int>& n;
  explicit StreamGuard(std::atomic<int>& c) : n(c) { ++n; }
  ~StreamGuard() { --n; }
  StreamGuard(const StreamGuard&) = delete;
  StreamGuard& operator=(const StreamGuard&) = delete;
};
}  // namespace

DashboardServer::DashboardServer(std::shared_ptr<DashboardState> state) : impl_(std::make_unique<Impl>()) {
  impl_->state = std::move(state);
  Impl* im = impl_.get();
  auto& svr = im->svr;
  svr.new_task_queue = [] { return new httplib::ThreadPool(kWorkers); };
  // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, with which a second dashboard on a
  // taken port would bind too and the kernel would share the browsers out between the two.
  svr.set_socket_options([](socket_t sock) {
    const int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  // Short keep-alive and write timeouts: an idle or stalled browser gives its worker back soon,
  // and stop() does not wait long for it.
  svr.set_keep_alive_timeout(1);
  svr.set_write_timeout(2, 0);
  svr.Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(dashboard_page(), "text/html; charset=utf-8");
  });
  svr.Get("/api/snapshot", [im](const httplib::Request&, httplib::Response& res) {
    json j = im->state->snapshot();
    j["streams"] = im->streams.load();
    res.set_header("Cache-Control", "no-store");
    res.set_content(j.dump() + "\n", "application/json");
  });
  svr.Get("/events", [im](const httplib::Request&, httplib::Response& res) {
    if (im->streams.load() >= kMaxStreams) {
      res.status = 503;
      res.set_content(fmt::format("hil monitor web: {} event streams open already (the limit)\n", kMaxStreams),
                      "text/plain");
      return;
    }
    struct Cursor {
      uint64_t after = 0;  // the last push this browser has
      bool first = true;
      Clock::time_point last_write = Clock::now();
    };
    auto guard = std::make_shared<StreamGuard>(im->streams);
    auto cur = std::make_shared<Cursor>();
    res.set_header("Cache-Control", "no-cache");
    res.set_chunked_content_provider(
        "text/event-stream", [im, guard, cur](std::size_t, httplib::DataSink& sink) {
          // Short waits, so that stop() and a vanished browser are noticed within a fraction
          // of a second; a comment line every 2 s keeps a quiet stream (slow --rate) open.
          const uint64_t now_seq = im->state->wait_after(cur->after, std::chrono::milliseconds(200));
          if (im->stopping || im->state->stopped()) {
            sink.done();
            return true;
          }
          std::string chunk;
          if (now_seq > cur->after || cur->first) {
            json j = im->state->update(cur->first ? 0 : cur->after);
            cur->after = j["seq"].get<uint64_t>();
            j["streams"] = im->streams.load();
            j["history"] = cur->first;  // the page starts its plots afresh from this one
            chunk = (cur->first ? "retry: 2000\n" : "") + std::string("data: ") + j.dump() + "\n\n";
            cur->first = false;
          } else if (Clock::now() - cur->last_write > std::chrono::seconds(2)) {
            chunk = ": keep-alive\n\n";
          } else {
            return sink.is_writable();
          }
          cur->last_write = Clock::now();
          return sink.write(chunk.data(), chunk.size());
        });
  });
  svr.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (res.status == 404) {
      res.set_content(fmt::format("hil monitor web: no {} here (try /, /events or /api/snapshot)\n", req.path),
                      "text/plain");
    }
  });
}

DashboardServer::~DashboardServer() { stop(); }

int DashboardServer::start(const ListenAddress& addr, std::string& error) {
  // Resolve first, for a clear message; httplib's bind only says whether it worked.
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const int rc = getaddrinfo(addr.host.c_str(), nullptr, &hints, &found);
  if (rc != 0) {
    error = fmt::format("cannot listen on {}: '{}' is not an address or host name here ({})",
                        addr.url_authority(addr.port), addr.host, gai_strerror(rc));
    return -1;
  }
  freeaddrinfo(found);
  int port = addr.port;
  if (port == 0) {
    port = impl_->svr.bind_to_any_port(addr.host);
  } else if (!impl_->svr.bind_to_port(addr.host, port)) {
    port = -1;
  }
  if (port <= 0) {
    error = fmt::format("cannot listen on {}: bind failed (the port is in use, or {} is not an address of this host)",
                        addr.url_authority(addr.port), addr.host);
    return -1;
  }
  impl_->thread = std::thread([im = impl_.get()] {
    im->svr.listen_after_bind();
    im->done = true;
  });
  // httplib's stop() does nothing before its loop runs: wait for it, so a stop() right after
  // start() cannot be lost (and the thread joined forever).
  while (!impl_->svr.is_running() && !impl_->done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return port;
}

void DashboardServer::stop() {
  if (!impl_ || impl_->stopping.exchange(true)) return;
  if (!impl_->thread.joinable()) return;  // never started
  while (!impl_->svr.is_running() && !impl_->done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  impl_->svr.stop();
  impl_->thread.join();
}

int DashboardServer::streams() const { return impl_->streams.load(); }

// ---- hil monitor web -------------------------------------------------------------------------

namespace {

struct Feed {
  virtual ~Feed() = default;
  virtual void drain(DashboardState& s) = 0;
};

template <class T>
struct TypedFeed final : Feed {
  dds::Reader<T> reader;
  explicit TypedFeed(dds::Participant& p) : reader(p) {}
  void drain(DashboardState& s) override {
    T m{};
    while (reader.take(m)) s.on(m);
  }
};

}  // namespace

int monitor_web(const DashboardOptions& o, std::ostream& out, std::ostream& err) {
  std::string error;
  const auto addr = parse_listen(o.listen, error);
  if (!addr) {
    err << "hil monitor web: bad --listen '" << o.listen << "': " << error << "\n";
    return 2;
  }
  if (!(o.rate_hz > 0.0 && o.rate_hz <= 100.0)) {
    err << fmt::format("hil monitor web: --rate {} is outside (0, 100] pushes per second\n", o.rate_hz);
    return 2;
  }
  catch_interrupts();
  try {
    auto state = std::make_shared<DashboardState>(o.window_s, o.rate_hz);
    dds::Participant p(o.domain, dds::ParticipantOptions{.name = "hil monitor web"});
    std::vector<std::unique_ptr<Feed>> feeds;
#define HIL_DASHBOARD_FEED(T, QOS) feeds.push_back(std::make_unique<TypedFeed<msg::T>>(p));
    HIL_DDS_TOPICS(HIL_DASHBOARD_FEED)
#undef HIL_DASHBOARD_FEED
    DashboardServer server(state);
    const int port = server.start(*addr, error);
    if (port < 0) {
      err << "hil monitor web: " << error << "\n";
      return 2;
    }
    out << "dashboard: http://" << addr->url_authority(port) << "/" << std::endl;
    spdlog::debug("hil monitor web: domain {}, {} pushes/s, {} points per signal", o.domain, o.rate_hz,
                  static_cast<std::size_t>(o.window_s * o.rate_hz));
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
    const auto t0 = Clock::now();
    auto next = t0 + period;
    while (!interrupted() && (o.duration_s <= 0.0 || seconds(Clock::now() - t0) < o.duration_s)) {
      for (auto& f : feeds) f->drain(*state);
      const auto now = Clock::now();
      if (now >= next) {
        state->sample(now);
        next += period;
        if (next < now) next = now + period;  // fell behind (suspended): no burst of pushes
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    state->stop();
    server.stop();
    if (interrupted()) return 130;
    if (state->samples() == 0) {
      err << fmt::format("hil monitor web: no sample of any testbed topic on domain {} in {:.1f} s\n", o.domain,
                         seconds(Clock::now() - t0));
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    err << "hil monitor web: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hil::launcher
