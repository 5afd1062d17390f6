// hil-recorder --domain D --out FILE.mcap [--can SPEC]... [--csv DIR] [--metrics FILE]
//              [--flush-ms MS] [--receive-nice N] [--log-level LEVEL]
// Records a run: every spacecraft-bus topic on DDS domain D and every frame of each CAN bus
// given (error frames included), into one MCAP file in the order they were received. Each DDS
// sample is a JSON message (monitor_json.hpp's field names) on a channel named after its topic,
// with the writer's sequence number and the writing node's name (field _writer); each CAN frame is a JSON message on channel "can/A",
// "can/B", ... (the order of --can). The file is flushed every --flush-ms: a recorder killed
// with SIGKILL leaves every message up to its last flush readable.
//
// Nothing is lost unseen: the writers' sequence numbers are checked per writer (bus/dds/
// sequence_check.hpp), DDS's own sample-lost/rejected counts are added, and so are frames a CAN
// channel dropped; the sum is the metric lost_samples. Counted apart: samples written before the
// recorder's reader matched their writer (samples_before_join), and gaps on the latest-value
// topics (keep-last 1: NodeHealth, DeviceHealth, TimingStats), whose contract is the newest
// state, not every one (states_superseded).
//
// Runs until SIGTERM/SIGINT; then takes what is left, closes the file (summary, footer), writes
// the CSV export (one file per channel) and the metrics file. Exit codes: 0 after a clean stop,
// 1 when the recording or the metrics could not be written, 2 for set-up errors (bad option,
// DDS or CAN unavailable, file not writable).
#include <CLI/CLI.hpp>
#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <cerrno>
#include <unistd.h>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <algorithm>
#include <unordered_map>
#include <vector>

#include "bus/can/channel.hpp"
#include "bus/dds/topics.hpp"
#include "nodes/hil/monitor_json.hpp"
#include "nodes/recorder/csv_export.hpp"
#include "nodes/recorder/hex.hpp"
#include "nodes/recorder/mcap.hpp"
#include "nodes/recorder/schema.hpp"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag is set from a signal handler");
extern "C" void on_stop_signal(int /*signo*/) { g_stop.store(true); }

uint64_t wall_ns() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

// The recording, shared by the DDS loop and the CAN writing threads.
class Recording {
 public:
  explicit Recording(const std::string& path) : mcap_(path, "", "hil-testbed recorder") {}
  uint16_t channel(std::string_view topic, std::string_view schema_name, const std::string& schema,
                   const std::map<std::string, std::string>& metadata) {
    std::lock_guard lock(mu_);
    const uint16_t s = mcap_.add_schema(schema_name, "jsonschema", schema);
    return mcap_.add_channel(s, topic, "json", metadata);
  }
  void write(uint16_t channel, uint32_t seq, uint64_t publish_ns, const std::string& data) {
    std::lock_guard lock(mu_);
    mcap_.write(channel, seq, wall_ns(), publish_ns, std::string_view(data));
    ++messages_;
  }
  void flush() {
    std::lock_guard lock(mu_);
    mcap_.flush();
  }
  void close() {
    std::lock_guard lock(mu_);
    mcap_.close();
  }
  uint64_t messages() {
    std::lock_guard lock(mu_);
    return messages_;
  }

 private:
  std::mutex mu_;
  hil::record::McapWriter mcap_;
  uint64_t messages_ = 0;
};

// Which node wrote a sample: its writer's participant's name (entity_name QoS, the node name
// every testbed participant carries), looked up once per writer from DDS discovery data.
class WriterNames {
 public:
  explicit WriterNames(hil::dds::Participant& p)
      : participants_(dds_create_reader(p.handle(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr)) {}
  ~WriterNames() {
    if (participants_ > 0) dds_delete(participants_);
  }
  WriterNames(const WriterNames&) = delete;
  WriterNames& operator=(const WriterNames&) = delete;

  /// The name of the node whose writer `publication` (a handle from `reader`'s sample info)
  /// is; "" while discovery does not tell (asked again at the next sample).
  const std::string& name(dds_entity_t reader, uint64_t publication) {
    if (auto it = names_.find(publication); it != names_.end()) return it->second;
    static const std::string kUnknown;
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, publication);
    if (ep == nullptr) return kUnknown;
    std::string found;
    void* buf[1] = {nullptr};
    dds_sample_info_t info{};
    const dds_return_t n = dds_read_instance(participants_, buf, &info, 1, 1, ep->participant_instance_handle);
    if (n > 0 && info.valid_data) {
      char* v = nullptr;
      const auto* pp = static_cast<const dds_builtintopic_participant_t*>(buf[0]);
      if (dds_qget_entity_name(pp->qos, &v) && v != nullptr) found = v;
      dds_free(v);
    }
    if (n > 0) (void)dds_return_loan(participants_, buf, n);
    dds_builtintopic_free_endpoint(ep);
    if (found.empty()) return kUnknown;
    return names_.emplace(publication, std::move(found)).first->second;
  }

 private:
  dds_entity_t participants_;
  std::unordered_map<uint64_t, std::string> names_;
};

// A sample taken, not yet written.
struct Taken {
  int64_t source_ns;
  uint16_t channel;
  uint32_t seq;
  std::string json;
};

// One topic's reader and its channel in the recording.
struct Tap {
  virtual ~Tap() = default;
  virtual std::size_t drain(std::vector<Taken>& batch) = 0;
  virtual void attach(hil::dds::WaitSet& ws) = 0;
  virtual nlohmann::ordered_json counters() const = 0;
  virtual uint64_t lost() const = 0;
  virtual uint64_t superseded() const = 0;
  virtual uint64_t before_join() const = 0;
  virtual uint64_t taken() const = 0;
};

template <class Msg>
struct TypedTap final : Tap {
  TypedTap(hil::dds::Participant& p, Recording& rec, WriterNames& names) : reader(p, qos()), writers(names) {
    const char* name = hil::dds::TopicTraits<Msg>::name;
    nlohmann::json sample = Msg{};
    sample["_writer"] = "";  // the writing node's name
    channel = rec.channel(name, std::string("hil_msgs/") + name, hil::record::json_schema(sample, name),
                          {{"dds_topic", name}, {"dds_type", std::string("hil_msgs::") + name}});
  }
  // Every sample: keep-all, so nothing is overwritten in our own history while we write.
  static hil::dds::QosProfile qos() {
    auto q = hil::dds::TopicTraits<Msg>::default_qos();
    q.keep_all = true;
    return q;
  }
  std::size_t drain(std::vector<Taken>& batch) override {
    std::size_t n = 0;
    Msg m{};
    while (reader.take(m)) {
      const auto& meta = reader.last_meta();
      nlohmann::json j = m;
      // The writing node, beside the fields (replay feeds a node every input but its own).
      if (const std::string& w = writers.name(reader.handle(), meta.writer); !w.empty()) j["_writer"] = w;
      batch.push_back({meta.source_ns, channel, meta.seq, j.dump()});
      ++n;
    }
    return n;
  }
  void attach(hil::dds::WaitSet& ws) override { ws.attach(reader); }
  // A latest-value topic (keep-last 1: health, timing) delivers the newest state by contract: a
  // state its writer replaced before the recorder got it (a node cut off from DDS, say) is
  // superseded, not lost. Streams and events have no such excuse.
  static bool latest_value() {
    const auto q = hil::dds::TopicTraits<Msg>::default_qos();
    return !q.keep_all && q.depth == 1;
  }
  uint64_t lost() const override { return (latest_value() ? 0 : reader.sequence().missing()) + reader.lost(); }
  uint64_t superseded() const override { return latest_value() ? reader.sequence().missing() : 0; }
  uint64_t before_join() const override { return reader.sequence().before_first(); }
  uint64_t taken() const override { return reader.taken(); }
  nlohmann::ordered_json counters() const override {
    const auto& s = reader.sequence();
    nlohmann::ordered_json j{{"samples", reader.taken()},         {"writers", s.writers()},
                             {"latest_value", latest_value()},
                             {"missing", s.missing()},            {"dds_lost", reader.lost()},
                             {"before_join", s.before_first()},   {"out_of_order", s.out_of_order()},
                             {"duplicates", s.duplicates()},      {"untracked", s.untracked()}};
    // Whose samples are missing: the writing node's name (its publication handle while
    // discovery does not tell), so a gap points at a writer, not only at a topic.
    if (s.missing() > 0) {
      nlohmann::ordered_json by = nlohmann::ordered_json::object();
      for (std::size_t i = 0; i < s.writers(); ++i) {
        if (const uint64_t n = s.missing_of(i); n > 0) {
          const std::string& w = writers.name(reader.handle(), s.writer(i));
          by[w.empty() ? fmt::format("writer {:#x}", s.writer(i)) : w] = n;
        }
      }
      j["missing_by_writer"] = by;
    }
    return j;
  }
  hil::dds::Reader<Msg> reader;
  WriterNames& writers;
  uint16_t channel = 0;
};

// One CAN bus's frames. Two threads: the receiver only reads the bus and queues each frame, so
// it keeps pace with the bus whatever the file costs; the writer formats and writes the queue.
// A writer held up (a slow disk, the file lock) delays the frames but loses none until the
// queue holds kCanQueueMax.
constexpr std::size_t kCanQueueMax = std::size_t{1} << 22;  // ~4 M frames, 100+ MB, minutes of a full bus

struct CanTap {
  std::unique_ptr<hil::can::Channel> ch;
  std::string label;  // "A", "B", ...
  uint16_t channel = 0;
  std::atomic<uint64_t> frames{0}, error_frames{0}, rx_errors{0}, queue_dropped{0};
  std::mutex mu;  // guards queue, queue_peak, receiving_done
  std::condition_variable cv;
  std::vector<hil::can::RxFrame> queue;
  std::size_t queue_peak = 0;
  bool receiving_done = false;
  bool write_failed = false;  // set by the writer thread, read after it joined
  std::thread receiver, writer;
};

void receive_can(CanTap& tap) {
  hil::can::RxFrame rx{};
  while (!g_stop.load()) {
    const auto st = tap.ch->receive(rx, 100);
    if (st == hil::can::Status::ok) {
      bool wake = false, full = false;
      {
        std::lock_guard lock(tap.mu);
        if (tap.queue.size() < kCanQueueMax) {
          wake = tap.queue.empty();
          tap.queue.push_back(rx);
          tap.queue_peak = std::max(tap.queue_peak, tap.queue.size());
        } else {
          full = true;
        }
      }
      if (wake) tap.cv.notify_one();
      if (full && tap.queue_dropped++ == 0) {
        spdlog::error("CAN channel {}: {} frames wait to be written; dropping (counted in lost_samples)",
                      tap.ch->name(), kCanQueueMax);
      }
    } else if (st == hil::can::Status::closed) {
      // The bus server stops with the run (after the nodes): the end of the bus, not an error.
      if (!g_stop.load()) spdlog::info("CAN channel {} closed", tap.ch->name());
      break;
    } else if (st == hil::can::Status::error) {
      ++tap.rx_errors;
    }
  }
  {
    std::lock_guard lock(tap.mu);
    tap.receiving_done = true;
  }
  tap.cv.notify_one();
}

void write_can(CanTap& tap, Recording& rec) {
  std::vector<hil::can::RxFrame> batch;
  std::string text;
  for (;;) {
    {
      std::unique_lock lock(tap.mu);
      tap.cv.wait(lock, [&] { return !tap.queue.empty() || tap.receiving_done; });
      if (tap.queue.empty()) return;  // and receiving_done: every frame is written
      batch.swap(tap.queue);
    }
    try {
      for (const auto& rx : batch) {
        const can_frame& f = rx.frame;
        const bool err = (f.can_id & CAN_ERR_FLAG) != 0;
        const bool ext = (f.can_id & CAN_EFF_FLAG) != 0;
        const uint32_t id = f.can_id & (err ? CAN_ERR_MASK : ext ? CAN_EFF_MASK : CAN_SFF_MASK);
        const uint8_t dlc = f.can_dlc > 8 ? 8 : f.can_dlc;
        // kCanSchema's object, written straight into the reused buffer (the label is one
        // letter and the payload hex: nothing to escape).
        text.clear();
        fmt::format_to(std::back_inserter(text),
                       R"({{"rx_ns":{},"bus":"{}","id":{},"extended":{},"rtr":{},"error":{},"dlc":{},"data":")",
                       rx.t_ns, tap.label, id, ext, (f.can_id & CAN_RTR_FLAG) != 0, err, unsigned{f.can_dlc});
        hil::record::append_hex(text, f.data, dlc);
        text += "\"}";
        const uint64_t n = ++tap.frames;
        if (err) ++tap.error_frames;
        rec.write(tap.channel, static_cast<uint32_t>(n), static_cast<uint64_t>(rx.t_ns), text);
      }
    } catch (const std::exception& e) {
      // The file is broken (disk full): stop the recording; the receiver ends with it.
      tap.write_failed = true;
      spdlog::error("recording CAN channel {}: {}", tap.ch->name(), e.what());
      g_stop = true;
      return;
    }
    batch.clear();
  }
}

const char* kCanSchema = R"json({"title":"CAN frame","type":"object","properties":{
"rx_ns":{"type":"integer","description":"receive timestamp (kernel or bus server), CLOCK_REALTIME ns"},
"bus":{"type":"string"},"id":{"type":"integer"},"extended":{"type":"boolean"},
"rtr":{"type":"boolean"},"error":{"type":"boolean","description":"an error frame (id = error class)"},
"dlc":{"type":"integer"},"data":{"type":"string","description":"payload bytes, hex"}}})json";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Recorder: every DDS topic and CAN frame of a run into one MCAP file"};
  uint32_t domain = 0;
  std::string out_path, csv_dir, metrics_path, log_level, name = "recorder";
  std::vector<std::string> cans;
  int flush_ms = 200;
  app.add_option("--domain", domain, "DDS domain id")->default_val(0);
  app.add_option("--out", out_path, "the recording (MCAP), overwritten")->required();
  app.add_option("--can", cans, "a CAN bus to record (socketcan:IFACE | sim:NAME), repeatable: can/A, can/B, ...");
  app.add_option("--csv", csv_dir, "after the stop, export every channel as DIR/<channel>.csv");
  app.add_option("--metrics", metrics_path, "write counters as JSON to FILE on exit");
  app.add_option("--flush-ms", flush_ms, "flush the file this often [ms] (what a SIGKILL can lose)")
      ->check(CLI::Range(10, 10000))
      ->default_val(200);
  app.add_option("--name", name, "DDS participant name")->default_val("recorder");
  int receive_nice = 0;
  app.add_option("--receive-nice", receive_nice,
                 "nice of the receiving threads (Cyclone DDS's, the CAN buses'), e.g. -10 to put them ahead of the "
                 "nodes on a machine short of CPU (a keep-last writer overwrites what the recorder has not "
                 "acknowledged); may cost the nodes' real-time timing; the thread writing the file keeps the "
                 "process's own; 0 = unchanged")
      ->check(CLI::Range(-20, 19))
      ->default_val(0);
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|critical|off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  CLI11_PARSE(app, argc, argv);
  spdlog::cfg::load_env_levels();
  if (!log_level.empty()) spdlog::set_level(spdlog::level::from_str(log_level));

  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);

  std::unique_ptr<Recording> rec;
  std::unique_ptr<hil::dds::Participant> participant;
  std::unique_ptr<WriterNames> names;  // before the taps: they hold a reference
  std::vector<std::unique_ptr<Tap>> taps;
  std::vector<std::unique_ptr<CanTap>> can_taps;
  std::unique_ptr<hil::dds::WaitSet> ws;
  std::unique_ptr<hil::dds::GuardCondition> wake;
  // The receiving threads are created below (Cyclone's with the domain, then the CAN receive threads)
  // and inherit the creating thread's nice; this thread gets its own back afterwards.
  errno = 0;
  const int own_nice = getpriority(PRIO_PROCESS, 0);
  const bool nice_known = errno == 0;
  int effective_nice = nice_known ? own_nice : 0;
  if (receive_nice != 0 && nice_known) {
    if (setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), receive_nice) == 0) {
      effective_nice = receive_nice;
    } else {
      spdlog::warn("receiving threads keep nice {}: setpriority({}): {} (needs CAP_SYS_NICE)", own_nice, receive_nice,
                   std::strerror(errno));
    }
  }
  try {
    rec = std::make_unique<Recording>(out_path);
    participant = std::make_unique<hil::dds::Participant>(domain, hil::dds::ParticipantOptions{.name = name});
    ws = std::make_unique<hil::dds::WaitSet>(*participant);
    names = std::make_unique<WriterNames>(*participant);
#define HIL_RECORDER_TAP(T, QOS) taps.push_back(std::make_unique<TypedTap<hil::msg::T>>(*participant, *rec, *names));
    HIL_DDS_TOPICS(HIL_RECORDER_TAP)
#undef HIL_RECORDER_TAP
    for (auto& t : taps) t->attach(*ws);
    for (std::size_t i = 0; i < cans.size(); ++i) {
      auto tap = std::make_unique<CanTap>();
      tap->ch = hil::can::open_channel(cans[i]);
      tap->ch->set_error_filter(CAN_ERR_MASK);
      tap->label = std::string(1, static_cast<char>('A' + i));
      tap->channel = rec->channel("can/" + tap->label, "hil/CanFrame", kCanSchema,
                                  {{"can_channel", tap->ch->name()}});
      can_taps.push_back(std::move(tap));
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  for (auto& t : can_taps) t->receiver = std::thread(receive_can, std::ref(*t));
  if (effective_nice != own_nice && nice_known) (void)setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), own_nice);
  for (auto& t : can_taps) t->writer = std::thread(write_can, std::ref(*t), std::ref(*rec));
  // Active once every reader exists: a clock master told to (--wait-for recorder) starts tick 0
  // only then, so the recording holds the run from its first sample.
  std::unique_ptr<hil::dds::Writer<hil::msg::NodeHealth>> health;
  auto publish_health = [&](hil::msg::NodeState state, std::string_view message) {
    if (!health) return;
    hil::msg::NodeHealth h{};
    hil::msg::set_text(h.node, name);
    h.state = state;
    hil::msg::set_text(h.message, message);
    if (!health->write(h)) spdlog::warn("NodeHealth of {} not published", name);
  };
  try {
    health = std::make_unique<hil::dds::Writer<hil::msg::NodeHealth>>(*participant);
  } catch (const std::exception& e) {
    spdlog::warn("no NodeHealth: {}", e.what());
  }
  publish_health(hil::msg::NodeState::active, "recording");
  spdlog::info("recording to {}: {} topics on DDS domain {}, {} CAN bus(es)", out_path, taps.size(), domain,
               can_taps.size());

  // Everything the readers hold, written in the order it was published: taking reader after
  // reader would write a backlog (a busy moment) topic by topic, out of causal order.
  std::vector<Taken> batch;
  auto drain_all = [&] {
    batch.clear();
    for (auto& t : taps) t->drain(batch);
    std::stable_sort(batch.begin(), batch.end(),
                     [](const Taken& a, const Taken& b) { return a.source_ns < b.source_ns; });
    for (const auto& x : batch) rec->write(x.channel, x.seq, static_cast<uint64_t>(x.source_ns), x.json);
  };
  const auto flush_every = std::chrono::milliseconds(flush_ms);
  auto next_flush = std::chrono::steady_clock::now() + flush_every;
  int rc = 0;
  try {
    while (!g_stop.load()) {
      const auto now = std::chrono::steady_clock::now();
      const auto wait = next_flush > now ? next_flush - now : std::chrono::nanoseconds(0);
      (void)ws->wait(std::min<std::chrono::nanoseconds>(wait, std::chrono::milliseconds(50)));
      drain_all();
      if (std::chrono::steady_clock::now() >= next_flush) {
        rec->flush();
        next_flush += flush_every;
        if (next_flush < std::chrono::steady_clock::now()) next_flush = std::chrono::steady_clock::now() + flush_every;
      }
    }
    // What arrived before the stop: a last take on every reader.
    drain_all();
  } catch (const std::exception& e) {
    spdlog::error("recording {}: {}", out_path, e.what());
    g_stop = true;
    rc = 1;
  }
  for (auto& t : can_taps) {
    if (t->receiver.joinable()) t->receiver.join();
    if (t->writer.joinable()) t->writer.join();  // after the queue is written
    if (t->write_failed) rc = 1;
  }
  publish_health(hil::msg::NodeState::finalized, "recording closed");
  try {
    rec->close();
  } catch (const std::exception& e) {
    spdlog::error("closing {}: {}", out_path, e.what());
    rc = 1;
  }

  uint64_t lost = 0, before_join = 0, samples = 0, frames = 0, superseded = 0;
  nlohmann::ordered_json topics = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < taps.size(); ++i) {
    lost += taps[i]->lost();
    superseded += taps[i]->superseded();
    before_join += taps[i]->before_join();
    samples += taps[i]->taken();
  }
  {
    std::size_t i = 0;
#define HIL_RECORDER_COUNTERS(T, QOS) topics[#T] = taps[i++]->counters();
    HIL_DDS_TOPICS(HIL_RECORDER_COUNTERS)
#undef HIL_RECORDER_COUNTERS
  }
  for (const auto& [topic, c] : topics.items()) {
    if (c["missing"].get<uint64_t>() == 0 && c["dds_lost"].get<uint64_t>() == 0) continue;
    spdlog::warn("{}: {} samples missing{}, {} lost in DDS{}", topic, c["missing"].get<uint64_t>(),
                 c["latest_value"].get<bool>() ? " (latest-value: superseded)" : "", c["dds_lost"].get<uint64_t>(),
                 c.contains("missing_by_writer") ? ", by writer " + c["missing_by_writer"].dump() : std::string());
  }
  nlohmann::ordered_json buses = nlohmann::ordered_json::object();
  for (auto& t : can_taps) {
    const auto cs = t->ch->stats();
    lost += cs.rx_dropped + t->queue_dropped.load();
    frames += t->frames;
    buses["can/" + t->label] = {{"channel", t->ch->name()},
                                {"frames", t->frames.load()},
                                {"error_frames", t->error_frames.load()},
                                {"rx_dropped", cs.rx_dropped},
                                {"queue_dropped", t->queue_dropped.load()},
                                {"queue_peak", t->queue_peak},
                                {"rx_errors", cs.rx_errors + t->rx_errors.load()}};
  }
  spdlog::info("recorded {} DDS samples and {} CAN frames to {}; lost {}, written before the recorder joined {}, "
               "latest-value states superseded before delivery {}",
               samples, frames, out_path, lost, before_join, superseded);

  if (!metrics_path.empty()) {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    nlohmann::ordered_json doc{
        {"node", name},
        {"metrics",
         {{"lost_samples", lost},
          {"recorded_samples", samples},
          {"recorded_can_frames", frames},
          {"samples_before_join", before_join},
          {"states_superseded", superseded}}},
        {"receive_nice", effective_nice},
        {"recording", {{"file", out_path}, {"messages", rec->messages()}}},
        {"topics", topics},
        {"can", buses},
        {"resources",
         {{"max_rss_kB", ru.ru_maxrss},
          {"cpu_user_s", static_cast<double>(ru.ru_utime.tv_sec) + 1e-6 * static_cast<double>(ru.ru_utime.tv_usec)},
          {"cpu_system_s", static_cast<double>(ru.ru_stime.tv_sec) + 1e-6 * static_cast<double>(ru.ru_stime.tv_usec)}}}};
    std::ofstream f(metrics_path, std::ios::trunc);
    f << doc.dump(2) << '\n';
    f.close();
    if (!f) {
      spdlog::error("cannot write metrics file '{}'", metrics_path);
      rc = 1;
    }
  }
  // Last: the metrics are out already should the export be slow (a long run's file).
  if (!csv_dir.empty() && rc == 0) {
    try {
      const auto x = hil::record::export_csv(out_path, csv_dir);
      spdlog::info("exported {} rows into {} CSV files in {}", x.rows, x.files.size(), csv_dir);
    } catch (const std::exception& e) {
      spdlog::error("CSV export of {}: {}", out_path, e.what());
      rc = 1;
    }
  }
  return rc;
}
