// The recorder (hil-recorder) on a real DDS domain and CAN bus: a whole `hil run` recorded
// without loss and read back by the MCAP reference reader and the CSV export; a recorder
// killed with SIGKILL; a recorder that falls behind counts what it lost.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bus/can/channel.hpp"
#include "bus/dds/topics.hpp"
#include "nodes/recorder/mcap.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

using hil::test::TempDir;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

// Own domains, apart from the scenarios' (60..), the DDS unit tests' (20..219) and the other
// end-to-end tests' (100..): ctest runs every test in a process of its own, concurrently with
// the others, so each test has offsets no other test here uses (a recorder sees every writer
// on its domain: a replay beside it on the same domain would be recorded too). The pid picks
// a block of 6 (offsets 0..4), apart from a second ctest run at the same time.
uint32_t domain_for(int offset) { return static_cast<uint32_t>(1 + (getpid() % 3) * 6 + offset); }

json read_json(const std::filesystem::path& f) {
  std::ifstream in(f);
  return json::parse(in);
}

// Rows of a CSV file, the header excluded.
std::size_t csv_rows(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n > 0 ? n - 1 : 0;
}

// The MCAP reference reader (@mcap/core, tests/js) on `file`: its JSON summary.
json reference_read(const TempDir& dir, const std::filesystem::path& file, bool truncated) {
  const auto out = dir.path() / "reference.json";
  const std::string cmd = "node " + std::string(HIL_SOURCE_DIR) + "/tests/js/mcap_check.mjs " +
                          (truncated ? "--truncated " : "") + file.string() + " > " + out.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  const std::string text = hil::test::read_text(out);
  EXPECT_EQ(rc, 0) << text << "\n(the reference reader needs `npm ci --prefix tests/js`: ./scripts/bootstrap.sh test)";
  try {
    return json::parse(text);
  } catch (const json::exception&) {
    ADD_FAILURE() << "not JSON: " << text;
    return json::object();
  }
}

// A recorder started by the test itself, recording domain `domain`.
hil::test::Proc start_recorder(const TempDir& dir, uint32_t domain, std::vector<std::string> more = {}) {
  std::vector<std::string> args{"--domain", std::to_string(domain), "--out", (dir.path() / "rec.mcap").string(),
                                "--metrics", (dir.path() / "rec.json").string()};
  args.insert(args.end(), more.begin(), more.end());
  auto p = hil::test::spawn(RECORDER_EXE, args, dir.path() / "recorder.txt");
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (hil::test::read_text(dir.path() / "recorder.txt").find("recording to") == std::string::npos &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(20ms);
  }
  return p;
}

// A userspace CAN bus of the test's own, with the system's small socket buffer per client
// (some 270 frames; the bus's default, 4 MiB, would hold all these tests send), and a node on it
// sending numbered frames 100 us apart (the number in the first two data bytes).
struct TestBus {
  TestBus(const TempDir& dir, const std::string& name) : spec("sim:" + name + "-" + std::to_string(getpid())) {
    server = hil::test::spawn(CANBUS_EXE, {"--bus", spec.substr(4), "--client-sndbuf", "0"}, dir.path() / "canbus.txt");
    for (int i = 0; i < 200 && !node; ++i) {
      try {
        node = hil::can::open_channel(spec);
      } catch (const std::exception&) {
        std::this_thread::sleep_for(20ms);
      }
    }
  }
  ~TestBus() { stop(); }
  TestBus(const TestBus&) = delete;
  TestBus& operator=(const TestBus&) = delete;
  void send(int n) {
    can_frame f{};
    f.can_id = 0x181;
    f.can_dlc = 8;
    for (int k = 0; k < n; ++k) {
      f.data[0] = static_cast<uint8_t>(sent);
      f.data[1] = static_cast<uint8_t>(sent >> 8);
      if (node->send(f) == hil::can::Status::ok) ++sent;
      std::this_thread::sleep_for(100us);
    }
  }
  void stop() {
    if (server.pid <= 0) return;
    kill(server.pid, SIGTERM);
    hil::test::wait_exit(server.pid, 10s);
    server.pid = -1;
  }
  std::string spec;  ///< sim:NAME-PID
  hil::test::Proc server;
  std::unique_ptr<hil::can::Channel> node;
  uint64_t sent = 0;  ///< frames the bus took
};

}  // namespace

// A whole lockstep run: every topic the nodes write and every CAN frame on the bus are in the
// recording, nothing lost, and three readers agree on it: the summary's counts, the MCAP
// reference reader and the CSV export.
TEST(Recorder, ARunIsRecordedWholeAndReadsBackEverywhere) {
  TempDir dir;
  const auto out = dir.path() / "run";
  auto run = hil::test::spawn(HIL_EXE,
                              {"run", std::string(HIL_SOURCE_DIR) + "/config/scenarios/two_wheel_damping.yaml", "--out",
                               out.string(), "--domain", std::to_string(domain_for(0)), "--no-progress", "--no-plots"},
                              dir.path() / "run.txt");
  ASSERT_EQ(hil::test::wait_exit(run.pid, 240s), 0) << hil::test::read_text(dir.path() / "run.txt");
  const json summary = read_json(out / "summary.json");
  const json& m = summary["metrics"];
  EXPECT_EQ(m["lost_samples"], 0) << summary["recording"].dump(2);
  // The recorder joins before the nodes: only latest-value states written before it matched
  // them can be missing from the start (a keep-last 1 history); streams and events cannot.
  for (const auto& [topic, c] : summary["recording"]["topics"].items()) {
    if (topic != "NodeHealth" && topic != "DeviceHealth" && topic != "TimingStats") {
      EXPECT_EQ(c["before_join"], 0) << topic;
    }
  }
  const uint64_t ticks = 2001;  // 200 s at 10 Hz, tick 0 included
  const json& topics = summary["recording"]["topics"];
  for (const char* t : {"SimClock", "TruthState", "GyroSample", "AttitudeSample", "WheelCommand"}) {
    EXPECT_EQ(topics[t]["samples"], ticks) << t;
  }
  EXPECT_EQ(topics["WheelTelemetry"]["samples"], 2 * ticks);
  EXPECT_EQ(topics["WheelEffect"]["samples"], 2 * ticks);
  // Every frame the bus carried (the bus server counts them) is in the recording.
  EXPECT_EQ(m["recorded_can_frames"], m["can_bus_frames"]);
  EXPECT_GT(m["recorded_can_frames"].get<uint64_t>(), 4 * ticks);

  const json ref = reference_read(dir, out / "recording.mcap", false);
  ASSERT_TRUE(ref.contains("topics")) << ref.dump();
  EXPECT_EQ(ref["topics"]["SimClock"]["count"], ticks);
  EXPECT_EQ(ref["topics"]["WheelTelemetry"]["count"], 2 * ticks);
  EXPECT_EQ(ref["topics"]["can/A"]["count"], m["recorded_can_frames"]);
  EXPECT_EQ(ref["topics"]["WheelCommand"]["messageEncoding"], "json");
  // The CSV export beside it, one file per channel, one row per message.
  EXPECT_EQ(csv_rows(out / "csv" / "SimClock.csv"), ticks);
  EXPECT_EQ(csv_rows(out / "csv" / "WheelTelemetry.csv"), 2 * ticks);
  EXPECT_EQ(csv_rows(out / "csv" / "can_A.csv"), m["recorded_can_frames"].get<uint64_t>());
  std::ifstream wc(out / "csv" / "WheelCommand.csv");
  std::string header;
  std::getline(wc, header);
  EXPECT_EQ(header.rfind("log_time_ns,publish_time_ns,seq,t_ns,tick,", 0), 0u) << header;
  EXPECT_NE(header.find("torque_Nm[0]"), std::string::npos) << header;

  // `hil record info` says it was closed; the summary's criterion is there.
  auto info = hil::test::spawn(HIL_EXE, {"record", "info", out.string()}, dir.path() / "info.txt");
  ASSERT_EQ(hil::test::wait_exit(info.pid, 60s), 0);
  EXPECT_NE(hil::test::read_text(dir.path() / "info.txt").find("closed: summary and footer present"), std::string::npos);
  bool criterion = false;
  for (const auto& c : summary["criteria"]) criterion |= c["name"] == "no_lost_samples" && c["passed"] == true;
  EXPECT_TRUE(criterion) << summary["criteria"].dump(2);
}

// SIGKILL: no footer, no summary; every message up to the last flush reads back, in order.
TEST(Recorder, KilledWithSigkillLeavesEverythingUpToItsLastFlush) {
  TempDir dir;
  const uint32_t domain = domain_for(1);
  auto rec = start_recorder(dir, domain, {"--flush-ms", "100"});
  hil::dds::Participant p(domain);
  hil::dds::Writer<hil::msg::SimClock> w(p);
  ASSERT_TRUE(w.wait_matched(1, 10s));
  // The writer has matched the recorder's reader; the reader matches the writer on its own
  // discovery, a moment later. A sample written in between reaches it late, as history.
  std::this_thread::sleep_for(500ms);
  for (uint64_t k = 0; k < 100; ++k) {
    ASSERT_TRUE(w.write(hil::msg::SimClock{static_cast<int64_t>(k) * 100'000'000, k, false}));
    std::this_thread::sleep_for(2ms);
  }
  std::this_thread::sleep_for(1500ms);  // 15 flush periods: all 100 are on disk
  kill(rec.pid, SIGKILL);
  EXPECT_EQ(hil::test::wait_exit(rec.pid, 10s), 128 + SIGKILL);

  const auto content = hil::record::read_mcap((dir.path() / "rec.mcap").string());
  EXPECT_TRUE(content.truncated);
  uint64_t next = 0;
  for (const auto& msg : content.messages) {
    const auto* ch = content.channel(msg.channel_id);
    ASSERT_NE(ch, nullptr);
    if (ch->topic != "SimClock") continue;
    EXPECT_EQ(json::parse(msg.text())["tick"], next);
    EXPECT_EQ(msg.sequence, next + 1);  // the writer's sequence number
    ++next;
  }
  EXPECT_EQ(next, 100u);
  const json ref = reference_read(dir, dir.path() / "rec.mcap", true);
  EXPECT_EQ(ref["topics"]["SimClock"]["count"], 100);
  auto exp = hil::test::spawn(HIL_EXE, {"record", "export", (dir.path() / "rec.mcap").string(), "--out",
                                        (dir.path() / "csv").string()},
                              dir.path() / "export.txt");
  ASSERT_EQ(hil::test::wait_exit(exp.pid, 60s), 0) << hil::test::read_text(dir.path() / "export.txt");
  EXPECT_NE(hil::test::read_text(dir.path() / "export.txt").find("cut short"), std::string::npos);
  EXPECT_EQ(csv_rows(dir.path() / "csv" / "SimClock.csv"), 100u);
}

// A recorder that stops taking (SIGSTOP) while a writer and a CAN node go on. DDS: a keep-last
// writer does not wait for a reader that stopped acknowledging; once its history cache is past
// its limit the samples not acknowledged are dropped, and the gap in the writer's sequence
// numbers counts them. CAN: the bus drops the frames the stopped recorder does not read, and
// the channel counts them. Either way recorded + lost = sent.
TEST(Recorder, ARecorderThatFallsBehindCountsWhatItLost) {
  TempDir dir;
  const uint32_t domain = domain_for(2);
  TestBus bus(dir, "rec-test");
  ASSERT_TRUE(bus.node) << hil::test::read_text(dir.path() / "canbus.txt");
  auto rec = start_recorder(dir, domain, {"--can", bus.spec});
  hil::dds::Participant p(domain);
  hil::dds::Writer<hil::msg::TruthState> w(p);  // stream QoS: reliable, 100 ms max blocking
  ASSERT_TRUE(w.wait_matched(1, 10s));
  hil::msg::TruthState s{};
  uint64_t attempts = 0;
  auto write = [&] {
    s.tick = attempts++;
    return w.write(s);
  };
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(write());
  bus.send(10);
  std::this_thread::sleep_for(300ms);

  kill(rec.pid, SIGSTOP);
  bus.send(3000);
  while (attempts < 20000) (void)write();  // a failed write is a gap too
  kill(rec.pid, SIGCONT);
  std::this_thread::sleep_for(1s);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(write());
  bus.send(10);
  std::this_thread::sleep_for(1s);
  kill(rec.pid, SIGTERM);
  ASSERT_EQ(hil::test::wait_exit(rec.pid, 30s), 0) << hil::test::read_text(dir.path() / "recorder.txt");
  bus.stop();

  const json r = read_json(dir.path() / "rec.json");
  const json& t = r["topics"]["TruthState"];
  EXPECT_GT(t["missing"].get<uint64_t>(), 0u) << t.dump();
  EXPECT_EQ(t["samples"].get<uint64_t>() + t["missing"].get<uint64_t>(), attempts) << t.dump();
  // The gap is the one writer's, named by its node (the test's participant has no name).
  ASSERT_TRUE(t.contains("missing_by_writer")) << t.dump();
  ASSERT_EQ(t["missing_by_writer"].size(), 1u) << t.dump();
  EXPECT_EQ(t["missing_by_writer"].begin().value(), t["missing"]) << t.dump();
  const json& c = r["can"]["can/A"];
  EXPECT_GT(c["rx_dropped"].get<uint64_t>(), 0u) << c.dump();
  EXPECT_EQ(c["frames"].get<uint64_t>() + c["rx_dropped"].get<uint64_t>(), bus.sent) << c.dump();
  EXPECT_EQ(r["metrics"]["lost_samples"].get<uint64_t>(), t["missing"].get<uint64_t>() + c["rx_dropped"].get<uint64_t>());
}

// The file held up: the recorder writes into a pipe the test stops reading for 2 s while 3000
// frames go by (more than the small socket buffer the bus gives each client here). The CAN
// receive thread keeps reading the bus into its queue while the writing thread waits on the
// pipe, so every frame is in the file, in order, and nothing is dropped.
TEST(Recorder, AFileHeldUpDelaysCanFramesButLosesNone) {
  TempDir dir;
  const auto fifo = dir.path() / "rec.mcap";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  TestBus bus(dir, "rec-held");
  ASSERT_TRUE(bus.node) << hil::test::read_text(dir.path() / "canbus.txt");
  auto rec = hil::test::spawn(RECORDER_EXE,
                              {"--domain", std::to_string(domain_for(5)), "--out", fifo.string(), "--metrics",
                               (dir.path() / "rec.json").string(), "--can", bus.spec, "--flush-ms", "50"},
                              dir.path() / "recorder.txt");
  // The reader end of the pipe: reads everything into `bytes` except while `hold` is set.
  std::atomic<bool> hold{false};
  std::string bytes;
  std::thread reader([&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    char buf[65536];
    for (;;) {
      if (hold.load()) {
        std::this_thread::sleep_for(10ms);
        continue;
      }
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) {
        bytes.append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        break;
      }
    }
    ::close(fd);
  });
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (hil::test::read_text(dir.path() / "recorder.txt").find("recording to") == std::string::npos &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(20ms);
  }
  bus.send(10);
  std::this_thread::sleep_for(300ms);
  hold = true;
  const auto held_since = std::chrono::steady_clock::now();
  bus.send(3000);
  std::this_thread::sleep_until(held_since + 2s);
  hold = false;
  bus.send(10);
  std::this_thread::sleep_for(1s);
  kill(rec.pid, SIGTERM);
  const int rc = hil::test::wait_exit(rec.pid, 30s);
  reader.join();
  bus.stop();
  ASSERT_EQ(rc, 0) << hil::test::read_text(dir.path() / "recorder.txt");

  const json r = read_json(dir.path() / "rec.json");
  const json& c = r["can"]["can/A"];
  EXPECT_EQ(c["rx_dropped"].get<uint64_t>(), 0u) << c.dump();
  EXPECT_EQ(c.value("queue_dropped", uint64_t{99}), 0u) << c.dump();
  EXPECT_EQ(c["frames"].get<uint64_t>(), bus.sent) << c.dump();
  // The queue did the holding: more frames waited in it than the socket buffer holds.
  EXPECT_GT(c.value("queue_peak", uint64_t{0}), 1000u) << c.dump();
  EXPECT_EQ(r["metrics"]["lost_samples"].get<uint64_t>(), 0u) << r.dump();

  const auto copy = dir.path() / "copy.mcap";
  {
    std::ofstream out(copy, std::ios::binary);
    out << bytes;
  }
  uint16_t can_channel = 0;
  uint64_t frames = 0, in_order = 0;
  const auto info = hil::record::for_each_message(copy.string(), [&](const hil::record::McapChannel& ch,
                                                                     const hil::record::McapMessageView& m) {
    if (ch.topic != "can/A") return;
    can_channel = ch.id;
    const json j = json::parse(m.text());
    const std::string& hex = j["data"].get_ref<const std::string&>();
    const uint64_t k = std::stoul(hex.substr(0, 2), nullptr, 16) | (std::stoul(hex.substr(2, 2), nullptr, 16) << 8);
    if (k == (frames & 0xffff)) ++in_order;
    ++frames;
  });
  EXPECT_FALSE(info.truncated);
  EXPECT_NE(can_channel, 0u);
  EXPECT_EQ(frames, bus.sent);
  EXPECT_EQ(in_order, bus.sent);
}

// Replay: the flight software alone, fed the recorded inputs of a lockstep run, writes the same
// commands again, tick by tick; with another damping gain it does not, and the replay says where.
TEST(Replay, TheFlightSoftwareOnARecordedRunCommandsTheSameAgain) {
  TempDir dir;
  const auto out = dir.path() / "run";
  auto run = hil::test::spawn(HIL_EXE,
                              {"run", std::string(HIL_SOURCE_DIR) + "/config/scenarios/two_wheel_damping.yaml", "--out",
                               out.string(), "--domain", std::to_string(domain_for(3)), "--no-progress", "--no-plots"},
                              dir.path() / "run.txt");
  ASSERT_EQ(hil::test::wait_exit(run.pid, 240s), 0) << hil::test::read_text(dir.path() / "run.txt");

  auto same = hil::test::spawn(HIL_EXE,
                               {"replay", out.string(), "--node", "adcs", "--domain", std::to_string(domain_for(4)),
                                "--out", (dir.path() / "same").string(), "--no-progress"},
                               dir.path() / "same.txt");
  ASSERT_EQ(hil::test::wait_exit(same.pid, 240s), 0) << hil::test::read_text(dir.path() / "same.txt");
  const json r = read_json(dir.path() / "same" / "replay.json");
  EXPECT_EQ(r["matched_all"], true) << r.dump(2);
  EXPECT_EQ(r["outputs"], 2001) << r.dump(2);  // every WheelCommand of the run, tick 0 to 2000
  EXPECT_EQ(r["outputs_matched"], 2001) << r.dump(2);
  EXPECT_EQ(r["topics"]["WheelCommand"]["max_abs_diff"], 0.0) << r.dump(2);

  // The same inputs, the law with a gain of 2.5 instead of 3: the commands differ from tick 0.
  std::string text = hil::test::read_text(std::string(HIL_SOURCE_DIR) + "/config/scenarios/two_wheel_damping.yaml");
  const auto gain = text.find("damping_gain_Nms_per_rad: [3.0, 3.0]");
  ASSERT_NE(gain, std::string::npos);
  text.replace(gain, std::string("damping_gain_Nms_per_rad: [3.0, 3.0]").size(), "damping_gain_Nms_per_rad: [2.5, 2.5]");
  const auto sp = text.find("../spacecraft/");
  ASSERT_NE(sp, std::string::npos);
  text.replace(sp, std::string("../spacecraft/").size(), std::string(HIL_SOURCE_DIR) + "/config/spacecraft/");
  const auto other = dir.path() / "other_gain.yaml";
  std::ofstream(other) << text;
  auto diff = hil::test::spawn(HIL_EXE,
                               {"replay", out.string(), "--node", "adcs", "--domain", std::to_string(domain_for(4)),
                                "--scenario", other.string(), "--out", (dir.path() / "diff").string(), "--no-progress"},
                               dir.path() / "diff.txt");
  ASSERT_EQ(hil::test::wait_exit(diff.pid, 240s), 1) << hil::test::read_text(dir.path() / "diff.txt");
  const json d = read_json(dir.path() / "diff" / "replay.json");
  EXPECT_EQ(d["matched_all"], false);
  EXPECT_EQ(d["outputs_missing"], 0) << d.dump(2);  // it answered every tick, differently
  EXPECT_GT(d["topics"]["WheelCommand"]["max_abs_diff"].get<double>(), 1e-4) << d.dump(2);
  EXPECT_NE(hil::test::read_text(dir.path() / "diff.txt").find("DIFFERS"), std::string::npos);

  // Bad input: a node that is not there, a run dir without a recording.
  auto none = hil::test::spawn(HIL_EXE, {"replay", out.string(), "--node", "ghost"}, dir.path() / "none.txt");
  EXPECT_EQ(hil::test::wait_exit(none.pid, 60s), 2);
  EXPECT_NE(hil::test::read_text(dir.path() / "none.txt").find("no node 'ghost' in scenario two_wheel_damping"),
            std::string::npos)
      << hil::test::read_text(dir.path() / "none.txt");
  auto norec = hil::test::spawn(HIL_EXE, {"replay", dir.path().string(), "--node", "adcs"}, dir.path() / "norec.txt");
  EXPECT_EQ(hil::test::wait_exit(norec.pid, 60s), 2);
}
