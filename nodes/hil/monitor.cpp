// `hil monitor`: a running bench seen from outside, through DDS only (monitor.hpp).
#include "nodes/hil/monitor.hpp"

#include <dds/dds.h>
#include <dds/ddsi/q_protocol.h>
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <thread>
#include <vector>

#include "bus/dds/topics.hpp"
#include "nodes/hil/monitor_json.hpp"

namespace hil::launcher {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// One testbed topic, read with its own type: samples counted, and printed as JSON on request.
struct Probe {
  virtual ~Probe() = default;
  /// Takes every sample available; calls `each` (if set) with it as JSON. Returns how many.
  virtual uint64_t drain(const std::function<void(const json&)>* each) = 0;
  virtual uint32_t writers() const = 0;
};

template <class T>
struct TypedProbe final : Probe {
  dds::Reader<T> reader;
  TypedProbe(dds::Participant& p, const dds::QosProfile& q) : reader(p, q) {}
  uint64_t drain(const std::function<void(const json&)>* each) override {
    T s{};
    uint64_t n = 0;
    while (reader.take(s)) {
      ++n;
      if (each != nullptr) (*each)(json(s));
    }
    return n;
  }
  uint32_t writers() const override { return reader.matched(); }
};

// `history`: the readers take what transient-local writers keep for late joiners (echo, health:
// the latest value at once); without it they are volatile and count only what is published
// from now on (rates).
std::unique_ptr<Probe> make_probe(std::string_view topic, dds::Participant& p, bool history) {
#define HIL_MONITOR_PROBE(T, QOS)                                                  \
  if (topic == #T) {                                                               \
    dds::QosProfile q = dds::TopicTraits<msg::T>::default_qos();                   \
    if (!history) q.durability = dds::Durability::volatile_;                       \
    return std::make_unique<TypedProbe<msg::T>>(p, q);                             \
  }
  HIL_DDS_TOPICS(HIL_MONITOR_PROBE)
#undef HIL_MONITOR_PROBE
  return nullptr;
}

std::vector<std::string> topic_list() {
  std::vector<std::string> v;
#define HIL_MONITOR_NAME(T, QOS) v.emplace_back(#T);
  HIL_DDS_TOPICS(HIL_MONITOR_NAME)
#undef HIL_MONITOR_NAME
  return v;
}

bool known_topic(const std::string& t, std::ostream& err) {
  const auto all = topic_list();
  if (std::find(all.begin(), all.end(), t) != all.end()) return true;
  err << "hil monitor: unknown topic '" << t << "' (testbed topics: " << monitor_topic_names() << ")\n";
  return false;
}

std::string guid_prefix(const dds_guid_t& g) {
  std::string s;
  for (int i = 0; i < 12; ++i) s += fmt::format("{:02x}", g.v[i]);
  return s;
}

// What discovery has told about the domain so far (DDS built-in topics).
class Discovery {
 public:
  explicit Discovery(dds::Participant& p) {
    participants_ = dds_create_reader(p.handle(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);
    publications_ = dds_create_reader(p.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
    subscriptions_ = dds_create_reader(p.handle(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
    dds_guid_t g{};
    if (dds_get_guid(p.handle(), &g) == DDS_RETCODE_OK) self_ = guid_prefix(g);
  }
  ~Discovery() {
    for (dds_entity_t e : {participants_, publications_, subscriptions_}) {
      if (e > 0) dds_delete(e);
    }
  }
  Discovery(const Discovery&) = delete;
  Discovery& operator=(const Discovery&) = delete;

  struct ParticipantInfo {
    std::string name, host, pid, process;
  };
  struct Endpoint {
    std::string topic, type, participant;  // participant: GUID prefix
    bool writer = false;
  };

  void poll() {
    take(participants_, [&](void* s, const dds_sample_info_t& info) {
      auto* p = static_cast<dds_builtintopic_participant_t*>(s);
      if (!info.valid_data || info.instance_state != DDS_IST_ALIVE) {
        participants_by_handle_.erase(info.instance_handle);
        return;
      }
      const std::string id = guid_prefix(p->key);
      if (id == self_) return;
      ParticipantInfo pi;
      char* v = nullptr;
      if (dds_qget_entity_name(p->qos, &v) && v != nullptr) pi.name = v;
      dds_free(v);
      v = nullptr;
      if (dds_qget_prop(p->qos, DDS_BUILTIN_TOPIC_PARTICIPANT_PROPERTY_HOSTNAME, &v) && v != nullptr) pi.host = v;
      dds_free(v);
      v = nullptr;
      if (dds_qget_prop(p->qos, DDS_BUILTIN_TOPIC_PARTICIPANT_PROPERTY_PID, &v) && v != nullptr) pi.pid = v;
      dds_free(v);
      v = nullptr;
      if (dds_qget_prop(p->qos, DDS_BUILTIN_TOPIC_PARTICIPANT_PROPERTY_PROCESS_NAME, &v) && v != nullptr) pi.process = v;
      dds_free(v);
      participants_by_handle_[info.instance_handle] = {id, pi};
    });
    for (const bool writer : {true, false}) {
      take(writer ? publications_ : subscriptions_, [&](void* s, const dds_sample_info_t& info) {
        auto& map = writer ? writers_ : readers_;
        auto* e = static_cast<dds_builtintopic_endpoint_t*>(s);
        if (!info.valid_data || info.instance_state != DDS_IST_ALIVE) {
          map.erase(info.instance_handle);
          return;
        }
        const std::string id = guid_prefix(e->participant_key);
        if (id == self_) return;
        map[info.instance_handle] = {e->topic_name ? e->topic_name : "", e->type_name ? e->type_name : "", id, writer};
      });
    }
  }

  [[nodiscard]] std::map<std::string, ParticipantInfo> participants() const {
    std::map<std::string, ParticipantInfo> m;
    for (const auto& [h, v] : participants_by_handle_) m[v.first] = v.second;
    return m;
  }
  [[nodiscard]] std::vector<Endpoint> endpoints() const {
    std::vector<Endpoint> v;
    for (const auto& [h, e] : writers_) v.push_back(e);
    for (const auto& [h, e] : readers_) v.push_back(e);
    return v;
  }

 private:
  template <class F>
  static void take(dds_entity_t rd, F&& each) {
    if (rd <= 0) return;
    constexpr int kBatch = 64;
    for (;;) {
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const int n = dds_take(rd, samples, infos, kBatch, kBatch);
      if (n <= 0) return;
      for (int i = 0; i < n; ++i) each(samples[i], infos[i]);
      dds_return_loan(rd, samples, n);
      if (n < kBatch) return;
    }
  }

  dds_entity_t participants_ = 0, publications_ = 0, subscriptions_ = 0;
  std::string self_;
  std::map<dds_instance_handle_t, std::pair<std::string, ParticipantInfo>> participants_by_handle_;
  std::map<dds_instance_handle_t, Endpoint> writers_, readers_;
};

std::string names_of(const std::set<std::string>& ids, const std::map<std::string, Discovery::ParticipantInfo>& pp) {
  std::string s;
  for (const auto& id : ids) {
    auto it = pp.find(id);
    const std::string n = it != pp.end() && !it->second.name.empty() ? it->second.name : id.substr(0, 8);
    s += (s.empty() ? "" : ", ") + n;
  }
  return s.empty() ? "-" : s;
}

void no_bench(const MonitorOptions& o, double waited, std::ostream& out) {
  out << fmt::format(
      "domain {}: no other participant seen in {:.1f} s. Is a bench running on this domain? Start one with "
      "`hil run SCENARIO --domain {}`; across hosts, both sides need the same domain and a network that "
      "carries DDS discovery (CYCLONEDDS_URI).\n",
      o.domain, waited, o.domain);
}

}  // namespace

void catch_interrupts() {
  g_stop = false;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}
bool interrupted() noexcept { return g_stop.load(); }

std::string monitor_topic_names() {
  std::string s;
  for (const auto& t : topic_list()) s += (s.empty() ? "" : ", ") + t;
  return s;
}

int monitor_topics(const MonitorOptions& o, std::ostream& out, std::ostream& err) {
  catch_interrupts();
  try {
    dds::Participant p(o.domain, dds::ParticipantOptions{.name = "hil monitor"});
    Discovery disc(p);
    std::map<std::string, std::unique_ptr<Probe>> probes;
    std::map<std::string, uint64_t> counted;
    for (const auto& t : topic_list()) probes[t] = make_probe(t, p, false);
    const auto t0 = Clock::now();
    while (seconds_since(t0) < o.wait_s && !g_stop) {
      disc.poll();
      for (auto& [t, pr] : probes) counted[t] += pr->drain(nullptr);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    disc.poll();
    const double waited = seconds_since(t0);
    const auto pp = disc.participants();
    if (pp.empty()) {
      no_bench(o, waited, out);
      return g_stop ? 130 : 1;
    }
    struct Row {
      std::string type;
      std::set<std::string> writers, readers;
    };
    std::map<std::string, Row> topics;
    for (const auto& e : disc.endpoints()) {
      if (e.topic.rfind("DCPS", 0) == 0) continue;  // built-in
      auto& r = topics[e.topic];
      r.type = e.type;
      (e.writer ? r.writers : r.readers).insert(e.participant);
    }
    out << fmt::format("domain {}: {} participants, {} topics (listened {:.1f} s)\n", o.domain, pp.size(),
                       topics.size(), waited);
    out << fmt::format("  {:<16} {:<20} {:>8}  {}\n", "participant", "host", "pid", "process");
    for (const auto& [id, info] : pp) {
      out << fmt::format("  {:<16} {:<20} {:>8}  {}\n", info.name.empty() ? id.substr(0, 12) : info.name,
                         info.host.empty() ? "-" : info.host, info.pid.empty() ? "-" : info.pid,
                         info.process.empty() ? "-" : info.process);
    }
    out << fmt::format("  {:<18} {:>9}  {:<24} {}\n", "topic", "rate [Hz]", "writers", "readers");
    for (const auto& [name, r] : topics) {
      const auto c = counted.find(name);
      const std::string rate = c == counted.end() ? "?" : fmt::format("{:.1f}", static_cast<double>(c->second) / waited);
      out << fmt::format("  {:<18} {:>9}  {:<24} {}\n", name, rate, names_of(r.writers, pp), names_of(r.readers, pp));
      if (c == counted.end()) out << fmt::format("    (type {}: not a testbed topic, its rate is not measured)\n", r.type);
    }
    return g_stop ? 130 : 0;
  } catch (const std::exception& e) {
    err << "hil monitor topics: " << e.what() << "\n";
    return 2;
  }
}

int monitor_hz(const MonitorOptions& o, std::ostream& out, std::ostream& err) {
  if (!known_topic(o.topic, err)) return 2;
  catch_interrupts();
  try {
    dds::Participant p(o.domain, dds::ParticipantOptions{.name = "hil monitor"});
    auto probe = make_probe(o.topic, p, false);
    const auto t0 = Clock::now();
    auto window_start = t0;
    std::vector<double> gaps;  // [s] between arrivals in this window
    std::optional<Clock::time_point> last;
    uint64_t total = 0, in_window = 0;
    bool said_waiting = false;
    while (!g_stop && (o.duration_s <= 0.0 || seconds_since(t0) < o.duration_s)) {
      const uint64_t n = probe->drain(nullptr);
      const auto now = Clock::now();
      if (n > 0) {
        // Samples taken together share the time since the last ones evenly.
        if (last) {
          const double g = std::chrono::duration<double>(now - *last).count() / static_cast<double>(n);
          for (uint64_t k = 0; k < n; ++k) gaps.push_back(g);
        }
        last = now;
        total += n;
        in_window += n;
      }
      const double w = std::chrono::duration<double>(now - window_start).count();
      if (w >= o.window_s) {
        if (in_window == 0) {
          if (!said_waiting) {
            out << fmt::format("{}: no sample yet ({} writer(s) matched on domain {})\n", o.topic, probe->writers(),
                               o.domain);
            said_waiting = true;
          }
        } else {
          double mean = 0.0, sq = 0.0, lo = 1e300, hi = 0.0;
          for (double g : gaps) {
            mean += g;
            lo = std::min(lo, g);
            hi = std::max(hi, g);
          }
          if (!gaps.empty()) mean /= static_cast<double>(gaps.size());
          for (double g : gaps) sq += (g - mean) * (g - mean);
          const double sd = gaps.size() > 1 ? std::sqrt(sq / static_cast<double>(gaps.size() - 1)) : 0.0;
          out << fmt::format("{}: {:.2f} Hz over {:.2f} s ({} samples; gaps min {:.4f} max {:.4f} std {:.4f} s)\n",
                             o.topic, static_cast<double>(in_window) / w, w, in_window, gaps.empty() ? 0.0 : lo, hi,
                             sd);
          said_waiting = false;
        }
        out.flush();
        window_start = now;
        in_window = 0;
        gaps.clear();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const double all = seconds_since(t0);
    out << fmt::format("{}: {} samples in {:.1f} s ({:.2f} Hz)\n", o.topic, total, all,
                       all > 0 ? static_cast<double>(total) / all : 0.0);
    if (g_stop) return 130;
    return total > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    err << "hil monitor hz: " << e.what() << "\n";
    return 2;
  }
}

int monitor_echo(const MonitorOptions& o, std::ostream& out, std::ostream& err) {
  if (!known_topic(o.topic, err)) return 2;
  catch_interrupts();
  try {
    dds::Participant p(o.domain, dds::ParticipantOptions{.name = "hil monitor"});
    auto probe = make_probe(o.topic, p, true);
    uint64_t printed = 0;
    const std::function<void(const json&)> each = [&](const json& j) {
      if (o.count > 0 && printed >= o.count) return;
      out << json{{"topic", o.topic}, {"sample", j}}.dump() << "\n";
      ++printed;
    };
    const auto t0 = Clock::now();
    while (!g_stop && (o.duration_s <= 0.0 || seconds_since(t0) < o.duration_s) && (o.count == 0 || printed < o.count)) {
      if (probe->drain(&each) > 0) out.flush();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (printed == 0) {
      err << fmt::format("hil monitor echo: no {} sample on domain {} in {:.1f} s ({} writer(s) matched)\n", o.topic,
                         o.domain, seconds_since(t0), probe->writers());
    }
    if (g_stop) return 130;
    return printed > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    err << "hil monitor echo: " << e.what() << "\n";
    return 2;
  }
}

int monitor_health(const MonitorOptions& o, std::ostream& out, std::ostream& err) {
  catch_interrupts();
  try {
    dds::Participant p(o.domain, dds::ParticipantOptions{.name = "hil monitor"});
    dds::Reader<msg::NodeHealth> nodes(p);
    dds::Reader<msg::DeviceHealth> devices(p);
    dds::Reader<msg::TimingStats> timing(p);
    dds::Reader<msg::FaultEvent> faults(p);
    dds::Reader<msg::BusStats> buses(p);
    std::map<std::string, msg::BusStats> bus_seen;
    struct Seen {
      msg::NodeHealth h{};
      Clock::time_point at{};
      uint64_t deadline_misses = 0;
    };
    std::map<std::string, Seen> node_seen;
    std::map<std::string, std::pair<msg::DeviceHealth, Clock::time_point>> device_seen;
    std::map<std::string, std::map<std::string, uint64_t>> misses;  // node -> path -> deadline misses
    std::vector<msg::FaultEvent> events;
    const bool tty = isatty(fileno(stdout)) != 0 && &out == &std::cout;
    auto print = [&] {
      const auto now = Clock::now();
      if (tty) out << "\033[H\033[2J";
      out << fmt::format("domain {}: {} nodes, {} CAN devices, {} fault events\n", o.domain, node_seen.size(),
                         device_seen.size(), events.size());
      if (!node_seen.empty()) {
        out << fmt::format("  {:<16} {:<13} {:>8} {:>6} {:>8} {:>8}  {}\n", "node", "state", "sim [s]", "age",
                           "errors", "dl miss", "message");
        for (auto& [n, s] : node_seen) {
          uint64_t m = 0;
          for (const auto& [path, c] : misses[n]) m += c;
          out << fmt::format("  {:<16} {:<13} {:>8.1f} {:>5.1f}s {:>8} {:>8}  {}\n", n, json(s.h.state).get<std::string>(),
                             static_cast<double>(s.h.t_ns) * 1e-9,
                             std::chrono::duration<double>(now - s.at).count(), s.h.errors, m,
                             msg::get_text(s.h.message));
        }
      }
      if (!device_seen.empty()) {
        // hb age: since the device's last heartbeat (the gateway's figure plus the report's
        // own age); age: since the report (the gateway repeats it twice a second).
        out << fmt::format("  {:<16} {:>5} {:<15} {:<9} {:>7} {:>8} {:>6} {:>6} {:>6}  {}\n", "device", "node", "NMT",
                           "heartbeat", "hb age", "timeouts", "EMCY", "count", "age", "message");
        for (auto& [n, d] : device_seen) {
          const auto& h = d.first;
          const double report_age = std::chrono::duration<double>(now - d.second).count();
          const std::string hb_age = h.heartbeat_age_ms == msg::kNoHeartbeatYet
                                         ? std::string("-")
                                         : fmt::format("{:.1f}s", h.heartbeat_age_ms * 1e-3 + report_age);
          out << fmt::format("  {:<16} {:>5} {:<15} {:<9} {:>7} {:>8} {:>6} {:>6} {:>5.1f}s  {}\n", n,
                             fmt::format("0x{:02x}", h.node_id), json(h.nmt_state).get<std::string>(),
                             h.heartbeat_ok ? "ok" : "LOST", hb_age, h.heartbeat_timeouts,
                             h.last_emcy_code ? fmt::format("{:04x}", h.last_emcy_code) : std::string("-"), h.emcy_count,
                             report_age, msg::get_text(h.message));
        }
      }
      for (const auto& [b, st] : bus_seen) {
        out << fmt::format("  bus {} ({}{}): load {:.1f} %, peak {:.1f} % (100 ms), {} frames, {} error frames\n", b,
                           msg::get_text(st.channel), st.selected ? "" : ", standby", st.load_pct, st.peak_pct,
                           st.frames, st.error_frames);
      }
      const std::size_t from = events.size() > 8 ? events.size() - 8 : 0;
      if (!events.empty()) out << "  last fault events:\n";
      for (std::size_t i = from; i < events.size(); ++i) {
        const auto& e = events[i];
        out << fmt::format("    {:>8.2f} s {:<9} {:<14} {:<22} {}\n", static_cast<double>(e.t_ns) * 1e-9,
                           json(e.what).get<std::string>(), msg::get_text(e.target), msg::get_text(e.kind),
                           msg::get_text(e.message));
      }
      out.flush();
    };
    const auto t0 = Clock::now();
    auto last_print = t0;
    const double limit = o.once ? o.wait_s : o.duration_s;
    while (!g_stop && (limit <= 0.0 || seconds_since(t0) < limit)) {
      msg::NodeHealth h{};
      while (nodes.take(h)) node_seen[std::string(msg::get_text(h.node))] = {h, Clock::now(), 0};
      msg::DeviceHealth d{};
      while (devices.take(d)) device_seen[std::string(msg::get_text(d.device))] = {d, Clock::now()};
      msg::TimingStats t{};
      while (timing.take(t)) misses[std::string(msg::get_text(t.node))][std::string(msg::get_text(t.path))] = t.deadline_misses;
      msg::FaultEvent e{};
      while (faults.take(e)) events.push_back(e);
      msg::BusStats b{};
      while (buses.take(b)) bus_seen[std::string(msg::get_text(b.bus))] = b;
      if (!o.once && std::chrono::duration<double>(Clock::now() - last_print).count() >= 1.0) {
        print();
        last_print = Clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (node_seen.empty() && device_seen.empty()) {
      out << fmt::format(
          "domain {}: no node health seen in {:.1f} s. Is a bench running on this domain? (`hil run SCENARIO "
          "--domain {}`)\n",
          o.domain, seconds_since(t0), o.domain);
      return g_stop ? 130 : 1;
    }
    print();
    return g_stop ? 130 : 0;
  } catch (const std::exception& e) {
    err << "hil monitor health: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hil::launcher
