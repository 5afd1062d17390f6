#include "nodes/hil/replay.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <thread>

#include "bus/dds/topics.hpp"
#include "nodes/common/node_runtime.hpp"
#include "nodes/common/scenario.hpp"
#include "nodes/common/stream_watch.hpp"
#include "nodes/hil/monitor_json.hpp"
#include "nodes/hil/run_scenario.hpp"
#include "nodes/hil/supervisor.hpp"
#include "nodes/recorder/mcap.hpp"

namespace hil::launcher {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// What a node type writes that the replay compares.
std::set<std::string> outputs_of(config::NodeType t) {
  switch (t) {
    case config::NodeType::adcs: return {"WheelCommand", "ThrusterCommand", "GimbalCommand"};
    case config::NodeType::sensors: return {"GyroSample", "AttitudeSample", "EncoderSample"};
    default: return {};
  }
}

// A writer of one topic fed with recorded JSON.
struct Feed {
  virtual ~Feed() = default;
  virtual bool write(const json& j) = 0;
  virtual uint32_t matched() const = 0;
};
template <class Msg>
struct TypedFeed final : Feed {
  // Offered as the nodes offer it (stream_watch.hpp): a node that watches a stream requests a
  // liveliness lease (and in real time a deadline), which a plain writer does not match.
  TypedFeed(dds::Participant& p, const config::Scenario& sc)
      : w(p, node::watched_qos(dds::TopicTraits<Msg>::default_qos(), sc, true)) {}
  bool write(const json& j) override {
    Msg m{};
    try {
      m = j.get<Msg>();
    } catch (const json::exception&) {
      return false;
    }
    return w.write(m);
  }
  uint32_t matched() const override { return w.matched(); }
  dds::Writer<Msg> w;
};

// A reader of one of the replayed node's outputs, as JSON.
struct Catch {
  virtual ~Catch() = default;
  virtual void take(const std::function<void(json)>& on) = 0;
};
template <class Msg>
struct TypedCatch final : Catch {
  explicit TypedCatch(dds::Participant& p) : r(p, keep_all()) {}
  static dds::QosProfile keep_all() {
    auto q = dds::TopicTraits<Msg>::default_qos();
    q.keep_all = true;
    return q;
  }
  void take(const std::function<void(json)>& on) override {
    Msg m{};
    while (r.take(m)) on(json(m));
  }
  dds::Reader<Msg> r;
};

std::unique_ptr<Feed> make_feed(const std::string& topic, dds::Participant& p, const config::Scenario& sc) {
#define HIL_REPLAY_FEED(T, QOS) \
  if (topic == #T) return std::make_unique<TypedFeed<msg::T>>(p, sc);
  HIL_DDS_TOPICS(HIL_REPLAY_FEED)
#undef HIL_REPLAY_FEED
  return nullptr;
}
std::unique_ptr<Catch> make_catch(const std::string& topic, dds::Participant& p) {
#define HIL_REPLAY_CATCH(T, QOS) \
  if (topic == #T) return std::make_unique<TypedCatch<msg::T>>(p);
  HIL_DDS_TOPICS(HIL_REPLAY_CATCH)
#undef HIL_REPLAY_CATCH
  return nullptr;
}

// Numeric leaves by path; other leaves as text.
void leaves(const json& v, const std::string& path, std::map<std::string, json>& out) {
  if (v.is_object()) {
    for (const auto& [k, x] : v.items()) {
      if (k != "_writer") leaves(x, path.empty() ? k : path + "." + k, out);
    }
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) leaves(v[i], path + "[" + std::to_string(i) + "]", out);
  } else {
    out[path] = v;
  }
}

struct Difference {
  double max_abs = 0.0;
  std::string field;   // where it is largest
  bool text_differs = false;
};
Difference compare(const json& recorded, const json& replayed) {
  std::map<std::string, json> a, b;
  leaves(recorded, "", a);
  leaves(replayed, "", b);
  Difference d;
  for (const auto& [k, va] : a) {
    auto it = b.find(k);
    if (it == b.end()) {
      d.text_differs = true;
      d.field = k;
      continue;
    }
    const json& vb = it->second;
    if (va.is_number() && vb.is_number()) {
      const double x = std::abs(va.get<double>() - vb.get<double>());
      if (!(x <= d.max_abs)) {  // NaN counts as the largest
        d.max_abs = std::isnan(x) ? std::numeric_limits<double>::infinity() : x;
        d.field = k;
      }
    } else if (va != vb) {
      d.text_differs = true;
      d.field = k;
    }
  }
  return d;
}

struct Item {
  std::string topic;
  json data;
  uint64_t tick = 0;
};

}  // namespace

int run_replay(const ReplayOptions& opts, std::ostream& out, std::ostream& err) {
  auto bad = [&](const std::string& why) {
    err << "hil replay: " << why << '\n';
    return kExitBadInput;
  };
  // 1. The recording, the run and the node.
  const auto rec_path = opts.run_dir / "recording.mcap";
  json summary;
  {
    std::ifstream f(opts.run_dir / "summary.json");
    if (!f) return bad("no " + (opts.run_dir / "summary.json").string() + " (give a `hil run` out dir)");
    try {
      summary = json::parse(f);
    } catch (const json::exception& e) {
      return bad((opts.run_dir / "summary.json").string() + ": " + e.what());
    }
  }
  if (summary.value("time_mode", "") != "lockstep") {
    return bad("the run was in " + summary.value("time_mode", std::string("an unknown")) +
               " mode: only lockstep runs replay (in real time a node's outputs depend on when its inputs come)");
  }
  const std::filesystem::path scenario_path =
      !opts.scenario.empty() ? opts.scenario : std::filesystem::path(summary.value("file", ""));
  config::Scenario sc;
  try {
    sc = config::load_scenario(scenario_path);
  } catch (const std::exception& e) {
    return bad(std::string(e.what()) + " (the run's scenario; --scenario gives another path)");
  }
  const config::NodeEntry* entry = sc.node(opts.node);
  if (entry == nullptr) {
    std::string names;
    for (const auto& n : sc.nodes) names += (names.empty() ? "" : ", ") + n.name;
    return bad("no node '" + opts.node + "' in scenario " + sc.name + " (nodes: " + names + ")");
  }
  const std::set<std::string> outputs = outputs_of(entry->type);
  if (outputs.empty()) {
    return bad("node '" + opts.node + "' is a " + config::to_string(entry->type) +
               ": replay takes adcs and sensors nodes (CAN devices answer on the bus, not over DDS)");
  }
  record::McapContent rec;
  try {
    rec = record::read_mcap(rec_path.string());
  } catch (const std::exception& e) {
    return bad(std::string(e.what()) + " (runs record unless --no-record)");
  }
  // Inputs: every DDS sample another node wrote; outputs: what this node wrote of its outputs.
  std::vector<Item> inputs, expected;
  std::vector<std::size_t> inputs_before;  // per expected output: inputs recorded before it
  std::size_t no_writer = 0;
  for (const auto& m : rec.messages) {
    const auto* ch = rec.channel(m.channel_id);
    if (ch == nullptr || ch->metadata.count("dds_topic") == 0) continue;  // CAN frames
    json j;
    try {
      j = json::parse(m.text());
    } catch (const json::exception&) {
      continue;
    }
    const std::string writer = j.value("_writer", "");
    if (writer.empty()) ++no_writer;
    if (writer == opts.node) {
      if (outputs.count(ch->topic) != 0) {
        expected.push_back({ch->topic, j, j.value("tick", uint64_t{0})});
        inputs_before.push_back(inputs.size());
      }
      continue;  // its health, timing and events are its own, not inputs
    }
    if (writer == "recorder" || writer.empty()) continue;
    inputs.push_back({ch->topic, std::move(j), 0});
  }
  if (expected.empty()) {
    return bad("the recording holds no output of node '" + opts.node + "'" +
               (no_writer > 0 ? fmt::format(" ({} samples without a writer name: recorded by an older recorder?)", no_writer)
                              : std::string()));
  }

  // 2. The node, alone on the replay's domain.
  const auto out_dir = opts.out.empty() ? opts.run_dir / ("replay-" + opts.node) : opts.out;
  std::error_code ec;
  std::filesystem::create_directories(out_dir / "nodes", ec);
  if (ec) return bad("cannot create " + out_dir.string() + ": " + ec.message());
  std::unique_ptr<dds::Participant> participant;
  std::map<std::string, std::unique_ptr<Catch>> catches;
  std::map<std::string, std::unique_ptr<Feed>> feeds;
  try {
    participant = std::make_unique<dds::Participant>(opts.domain, dds::ParticipantOptions{.name = "hil replay"});
    for (const auto& t : outputs) catches[t] = make_catch(t, *participant);
  } catch (const std::exception& e) {
    return bad(std::string("DDS: ") + e.what());
  }
  const auto bin = opts.bin_dir.empty() ? self_dir() : opts.bin_dir;
  Supervisor sup;
  try {
    sup.start({opts.node, bin / config::executable_name(entry->type),
               {"--scenario", std::filesystem::absolute(scenario_path).string(), "--name", opts.node, "--domain",
                std::to_string(opts.domain), "--out", std::filesystem::absolute(out_dir).string()},
               {},
               out_dir / "logs" / (opts.node + ".log")});
  } catch (const std::exception& e) {
    return bad(e.what());
  }
  out << fmt::format("hil replay: {} of run '{}' ({} inputs, {} outputs to compare), DDS domain {}\n", opts.node,
                     summary.value("scenario", "?"), inputs.size(), expected.size(), opts.domain);
  const auto up = node::wait_for_active(*participant, {opts.node}, std::chrono::seconds(30));
  if (!up.empty()) {
    sup.stop_all(std::chrono::seconds(5));
    err << "hil replay: node " << opts.node << " did not become active within 30 s (see "
        << (out_dir / "logs" / (opts.node + ".log")).string() << ")\n";
    return kExitFailed;
  }
  try {
    for (const auto& in : inputs) {
      if (feeds.count(in.topic) == 0) feeds[in.topic] = make_feed(in.topic, *participant, sc);
    }
  } catch (const std::exception& e) {
    sup.stop_all(std::chrono::seconds(5));
    return bad(std::string("DDS: ") + e.what());
  }
  // The node's readers match the new writers within moments; a topic it does not read never does.
  {
    const auto until = Clock::now() + std::chrono::seconds(2);
    while (Clock::now() < until) {
      bool all = true;
      for (const auto& [t, f] : feeds) all = all && f && f->matched() > 0;
      if (all) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  // 3. Feed and compare.
  std::map<std::pair<std::string, uint64_t>, json> got;  // replayed outputs not yet compared
  auto collect = [&] {
    for (auto& [t, c] : catches) {
      c->take([&, topic = t](json j) {
        const uint64_t tick = j.value("tick", uint64_t{0});  // before j is moved from
        got[{topic, tick}] = std::move(j);
      });
    }
  };
  std::size_t next_in = 0, rejected = 0, missing = 0, matched = 0, differing = 0;
  struct PerTopic {
    std::size_t compared = 0, matched = 0, missing = 0;
    double max_abs = 0.0;
    std::string worst_field;
    uint64_t worst_tick = 0;
    std::optional<uint64_t> first_mismatch;
  };
  std::map<std::string, PerTopic> per_topic;
  std::vector<bool> sent(inputs.size(), false);
  std::size_t published = 0;
  auto publish = [&](std::size_t i) {
    sent[i] = true;
    ++published;
    auto& f = feeds[inputs[i].topic];
    if (!f || !f->write(inputs[i].data)) ++rejected;
  };
  auto publish_next = [&] {
    if (!sent[next_in]) publish(next_in);
    ++next_in;
  };
  // An input recorded after the output it caused (the recorder takes batches: a sample can
  // come in the batch after a newer one) goes out ahead: the next one not sent yet of this
  // tick or earlier, never one of a later tick, which would start that tick too soon.
  auto publish_ahead = [&](uint64_t tick) {
    for (std::size_t i = next_in; i < inputs.size() && i < next_in + 512; ++i) {
      if (!sent[i] && inputs[i].data.value("tick", uint64_t{0}) <= tick) {
        publish(i);
        return true;
      }
    }
    return false;
  };
  auto last_print = Clock::now();
  const bool tty = opts.progress;
  for (std::size_t e = 0; e < expected.size(); ++e) {
    const Item& want = expected[e];
    while (next_in < inputs_before[e]) publish_next();
    PerTopic& pt = per_topic[want.topic];
    const auto key = std::make_pair(want.topic, want.tick);
    // Longer than a lockstep node's own wait for a missing input (5 s, then it runs with what
    // it has): an output that comes late but comes is compared, not counted missing.
    const auto give_up = Clock::now() + std::chrono::seconds(8);
    auto nudge = Clock::now() + std::chrono::milliseconds(200);
    bool came = false;
    while (Clock::now() < give_up) {
      collect();
      if (got.count(key) != 0) {
        came = true;
        break;
      }
      if (auto st = sup.wait_any(std::chrono::milliseconds(1))) {
        err << "hil replay: node " << opts.node << " " << st->describe() << " at output " << e << '\n';
        break;
      }
      if (Clock::now() > nudge) {
        (void)publish_ahead(want.tick);
        nudge = Clock::now() + std::chrono::milliseconds(200);
      }
    }
    if (!came) {
      ++missing;
      ++pt.missing;
      if (!pt.first_mismatch) pt.first_mismatch = want.tick;
      if (missing == 1) err << "hil replay: " << want.topic << " of tick " << want.tick << " did not come within 8 s\n";
      if (missing >= 20) {
        err << "hil replay: 20 outputs missing: giving up\n";
        break;
      }
      continue;
    }
    const Difference d = compare(want.data, got[key]);
    got.erase(key);
    ++pt.compared;
    if (!d.text_differs && d.max_abs <= opts.tolerance) {
      ++matched;
      ++pt.matched;
    } else {
      ++differing;
      if (!pt.first_mismatch) pt.first_mismatch = want.tick;
    }
    if (d.text_differs || d.max_abs > pt.max_abs) {
      pt.max_abs = d.text_differs ? std::numeric_limits<double>::infinity() : std::max(pt.max_abs, d.max_abs);
      pt.worst_field = d.field;
      pt.worst_tick = want.tick;
    }
    if (tty && Clock::now() - last_print > std::chrono::seconds(1)) {
      last_print = Clock::now();
      err << fmt::format("hil replay: {} / {} outputs compared (tick {})\n", e + 1, expected.size(), want.tick);
    }
  }
  sup.stop_all(std::chrono::seconds(5));

  // 4. The verdict.
  const bool ok = missing == 0 && differing == 0;
  json topics = json::object();
  out << fmt::format("  {:<16} {:>8} {:>8} {:>8} {:>12}  {}\n", "output", "compared", "matched", "missing", "max |diff|",
                     "where");
  for (const auto& [t, pt] : per_topic) {
    const std::string where = pt.worst_field.empty() ? "" : fmt::format("{} at tick {}", pt.worst_field, pt.worst_tick);
    out << fmt::format("  {:<16} {:>8} {:>8} {:>8} {:>12.3g}  {}\n", t, pt.compared, pt.matched, pt.missing, pt.max_abs,
                       where);
    topics[t] = {{"compared", pt.compared}, {"matched", pt.matched},      {"missing", pt.missing},
                 {"max_abs_diff", std::isfinite(pt.max_abs) ? json(pt.max_abs) : json("text differs")},
                 {"worst_field", pt.worst_field}, {"worst_tick", pt.worst_tick},
                 {"first_mismatch_tick", pt.first_mismatch ? json(*pt.first_mismatch) : json(nullptr)}};
  }
  if (rejected > 0) out << fmt::format("  {} recorded inputs could not be published (not their topic's JSON)\n", rejected);
  out << fmt::format("replay of {}: {} ({} of {} outputs matched within {:g}; {} differ, {} missing)\n", opts.node,
                     ok ? "MATCHED" : "DIFFERS", matched, expected.size(), opts.tolerance, differing, missing);
  json doc{{"run", opts.run_dir.string()},   {"node", opts.node},      {"matched_all", ok},
           {"tolerance", opts.tolerance},    {"inputs", inputs.size()}, {"inputs_published", published},
           {"inputs_rejected", rejected},    {"outputs", expected.size()}, {"outputs_matched", matched},
           {"outputs_differing", differing}, {"outputs_missing", missing}, {"topics", topics}};
  std::ofstream(out_dir / "replay.json") << doc.dump(2) << '\n';
  out << "  details: " << (out_dir / "replay.json").string() << '\n';
  return ok ? kExitPassed : kExitFailed;
}

}  // namespace hil::launcher
