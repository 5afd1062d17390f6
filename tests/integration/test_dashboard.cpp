// `hil monitor web` (nodes/hil/dashboard.hpp).
//  - DashboardUnit.* (label unit): the decimation, the JSON the page gets, --listen, and the
//    HTTP server alone (page, snapshot, event streams, 404, several clients, a client that
//    goes away, stop with a stream open), without DDS or a browser.
//  - DashboardBrowser.* (label browser): the page in Debian's chromium (tests/js/dashboard_check.mjs,
//    playwright-core) while a real bench runs, checked against `hil monitor echo`'s independent
//    reading of the same DDS topic.
// Eigen before httplib.h (which leaves macros Eigen's templates trip on).
#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nodes/hil/dashboard.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

using hil::launcher::DashboardPoint;
using hil::launcher::DashboardServer;
using hil::launcher::DashboardState;
using hil::launcher::SeriesRing;
using hil::test::TempDir;
using nlohmann::json;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

hil::msg::TruthState truth(uint64_t tick, double wx) {
  hil::msg::TruthState t{};
  t.tick = tick;
  t.t_ns = static_cast<int64_t>(tick) * 1'000'000;  // 1 kHz
  t.omega_BN_B = {wx, 0.0, 0.0};
  t.wheel_count = 2;
  return t;
}

hil::msg::WheelTelemetry wheel(uint8_t w, uint64_t tick, double speed) {
  hil::msg::WheelTelemetry m{};
  m.wheel = w;
  m.tick = tick;
  m.t_ns = static_cast<int64_t>(tick) * 100'000'000;
  m.speed_rad_s = speed;
  return m;
}

// The first complete server-sent event's data from a stream's text, as JSON (null if none yet).
json first_event(const std::string& text) {
  const auto start = text.find("data: ");
  if (start == std::string::npos) return nullptr;
  const auto end = text.find("\n\n", start);
  if (end == std::string::npos) return nullptr;
  return json::parse(text.substr(start + 6, end - start - 6));
}

}  // namespace

TEST(DashboardUnit, RingKeepsTheLastPointsInOrder) {
  SeriesRing r(3);
  for (uint64_t s = 1; s <= 5; ++s) r.push({s, static_cast<double>(s), 10.0 * static_cast<double>(s)});
  EXPECT_EQ(r.size(), 3u);
  const auto all = r.after(0);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].seq, 3u);
  EXPECT_EQ(all[2].seq, 5u);
  EXPECT_DOUBLE_EQ(all[2].v, 50.0);
  const auto newer = r.after(4);
  ASSERT_EQ(newer.size(), 1u);
  EXPECT_EQ(newer[0].seq, 5u);
  EXPECT_TRUE(r.after(5).empty());
  r.clear();
  EXPECT_TRUE(r.after(0).empty());
}

TEST(DashboardUnit, KeepsOnePointPerSignalPerPush) {
  DashboardState s(2.0, 10.0);  // 20 points per signal
  // A 1 kHz topic between two pushes: one point, the latest value, the rest counted decimated.
  for (uint64_t k = 1; k <= 1000; ++k) s.on(truth(k, 0.001 * static_cast<double>(k)));
  s.on(wheel(0, 7, 12.5));
  s.sample();
  json u = s.update(0);
  const auto& rx = u["signals"]["rate.x"];
  ASSERT_EQ(rx["pts"].size(), 1u) << rx.dump();
  EXPECT_NEAR(rx["pts"][0][1].get<double>(), 180.0 / std::numbers::pi, 1e-9);  // 1 rad/s in deg/s
  EXPECT_NEAR(rx["pts"][0][0].get<double>(), 1.0, 1e-12);                // sim time of the last sample
  EXPECT_EQ(rx["n"], 1000);
  EXPECT_EQ(u["signals"]["wheel_speed.0"]["tick"], 7);
  EXPECT_DOUBLE_EQ(u["signals"]["wheel_speed.0"]["v"].get<double>(), 12.5);
  const uint64_t values = u["stats"]["values"], points = u["stats"]["points"];
  EXPECT_EQ(u["stats"]["decimated"].get<uint64_t>(), values - points);
  EXPECT_GT(values, 10u * points) << u["stats"].dump();
  EXPECT_EQ(u["stats"]["samples"], 1001);
  EXPECT_EQ(u["stats"]["topics"]["TruthState"]["count"], 1000);

  // Points since a push: only the newer ones; a signal with nothing new adds no point.
  const uint64_t seq1 = u["seq"];
  s.on(truth(1001, 0.5));
  s.sample();
  u = s.update(seq1);
  EXPECT_EQ(u["signals"]["rate.x"]["pts"].size(), 1u);
  EXPECT_EQ(u["signals"]["wheel_speed.0"]["pts"].size(), 0u);

  // Bounded: the ring keeps window x rate points.
  for (int i = 0; i < 50; ++i) {
    s.on(truth(2000 + static_cast<uint64_t>(i), 0.1));
    s.sample();
  }
  EXPECT_EQ(s.update(0)["signals"]["rate.x"]["pts"].size(), 20u);

  // A thruster firing between two pushes is not lost to the zeros after it: the push keeps the peak.
  hil::msg::ThrusterEffect f{};
  f.thruster = 3;
  f.on_time_s = 0.05;
  s.on(f);
  f.on_time_s = 0.0;
  s.on(f);
  s.sample();
  const auto th = s.update(s.seq() - 1)["signals"]["thruster_on.3"];
  ASSERT_EQ(th["pts"].size(), 1u) << th.dump();
  EXPECT_DOUBLE_EQ(th["pts"][0][1].get<double>(), 50.0);  // ms
  EXPECT_DOUBLE_EQ(th["v"].get<double>(), 0.0);           // the latest value is still the latest
}

TEST(DashboardUnit, SnapshotHasTheLatestValuesHealthAndCounts) {
  DashboardState s(60.0, 10.0);
  hil::msg::SimClock c{};
  c.t_ns = 4'200'000'000;
  c.tick = 42;
  s.on(c);
  hil::msg::NodeHealth h{};
  hil::msg::set_text(h.node, "adcs");
  h.state = hil::msg::NodeState::active;
  s.on(h);
  hil::msg::DeviceHealth d{};
  hil::msg::set_text(d.device, "rw_x");
  d.node_id = 0x11;
  s.on(d);
  hil::msg::TimingStats t{};
  hil::msg::set_text(t.node, "dynamics");
  hil::msg::set_text(t.path, "tick_wake");
  t.p99_us = 12.0;
  s.on(t);
  s.on(hil::msg::make_fault_event(hil::msg::FaultEventKind::injected, 1, 1, "can-gateway", "f1", "rw_x", "stuck", "m"));
  s.on(wheel(1, 42, -3.25));
  s.sample();
  const json j = s.snapshot();
  for (const char* k : {"seq", "run", "rate_hz", "window_points", "sim", "signals", "nodes", "devices", "timing",
                        "faults", "fault_count", "stats"}) {
    EXPECT_TRUE(j.contains(k)) << k << "\n" << j.dump(2);
  }
  EXPECT_EQ(j["sim"]["tick"], 42);
  EXPECT_DOUBLE_EQ(j["sim"]["t_s"].get<double>(), 4.2);
  EXPECT_FALSE(j["signals"]["wheel_speed.1"].contains("pts")) << "a snapshot carries no history";
  EXPECT_EQ(j["signals"]["wheel_speed.1"]["unit"], "rad/s");
  EXPECT_EQ(j["signals"]["wheel_speed.1"]["group"], "wheel_speed");
  ASSERT_EQ(j["nodes"].size(), 1u);
  EXPECT_EQ(j["nodes"][0]["node"], "adcs");
  EXPECT_EQ(j["nodes"][0]["state"], "active");
  EXPECT_TRUE(j["nodes"][0].contains("age_s"));
  EXPECT_EQ(j["devices"][0]["device"], "rw_x");
  EXPECT_EQ(j["timing"][0]["path"], "tick_wake");
  EXPECT_EQ(j["faults"][0]["kind"], "stuck");
  EXPECT_EQ(j["fault_count"], 1);
  EXPECT_TRUE(j["signals"].contains("dds_rate.WheelTelemetry")) << "DDS traffic per topic";
}

TEST(DashboardUnit, PlotsTheAttitudeErrorOnlyAgainstATarget) {
  DashboardState s(60.0, 10.0);
  // The craft 30 deg about x from N; first no target, then a target 30 deg about z. The angle
  // is what dynamics puts in the sample; the page's components come from the two quaternions.
  const double h = 30.0 * std::numbers::pi / 360.0;
  hil::msg::TruthState t = truth(1, 0.0);
  t.q_BN = {std::cos(h), std::sin(h), 0.0, 0.0};
  s.on(t);
  s.sample();
  json j = s.snapshot();
  EXPECT_FALSE(j["signals"].contains("att_err.angle")) << "no target, no error plot";
  EXPECT_NEAR(j["signals"]["att.angle"]["v"].get<double>(), 30.0, 1e-9);

  t.tick = 2;
  t.has_target = true;
  t.target_q_BN = {std::cos(h), 0.0, 0.0, std::sin(h)};  // 30 deg about z
  const Eigen::Quaterniond q(t.q_BN[0], t.q_BN[1], t.q_BN[2], t.q_BN[3]);
  const Eigen::Quaterniond qt(t.target_q_BN[0], t.target_q_BN[1], t.target_q_BN[2], t.target_q_BN[3]);
  t.attitude_error_rad = q.angularDistance(qt);
  s.on(t);
  s.sample();
  j = s.snapshot();
  ASSERT_TRUE(j["signals"].contains("att_err.angle")) << j["signals"].dump(2);
  EXPECT_EQ(j["signals"]["att_err.angle"]["group"], "attitude_error");
  EXPECT_NEAR(j["signals"]["att_err.angle"]["v"].get<double>(), t.attitude_error_rad * 180.0 / std::numbers::pi, 1e-9);
  // The error rotation's components: the same rotation as q_err = conj(target) * q_BN.
  const Eigen::AngleAxisd e(qt.conjugate() * q);
  const Eigen::Vector3d v = e.angle() * e.axis() * 180.0 / std::numbers::pi;
  EXPECT_NEAR(j["signals"]["att_err.x"]["v"].get<double>(), v.x(), 1e-9);
  EXPECT_NEAR(j["signals"]["att_err.y"]["v"].get<double>(), v.y(), 1e-9);
  EXPECT_NEAR(j["signals"]["att_err.z"]["v"].get<double>(), v.z(), 1e-9);
  EXPECT_NEAR(v.norm(), j["signals"]["att_err.angle"]["v"].get<double>(), 1e-9);
}

TEST(DashboardUnit, ParsesListenAddresses) {
  std::string e;
  auto a = hil::launcher::parse_listen("127.0.0.1:8080", e);
  ASSERT_TRUE(a) << e;
  EXPECT_EQ(a->host, "127.0.0.1");
  EXPECT_EQ(a->port, 8080);
  EXPECT_EQ(a->url_authority(8080), "127.0.0.1:8080");
  a = hil::launcher::parse_listen("[::1]:0", e);
  ASSERT_TRUE(a) << e;
  EXPECT_EQ(a->host, "::1");
  EXPECT_EQ(a->port, 0);
  EXPECT_EQ(a->url_authority(4321), "[::1]:4321");
  for (const char* bad : {"", "8080", "127.0.0.1", ":8080", "127.0.0.1:", "127.0.0.1:http", "127.0.0.1:65536",
                          "::1:8080", "[::1]", "127.0.0.1:-1"}) {
    e.clear();
    EXPECT_FALSE(hil::launcher::parse_listen(bad, e)) << bad;
    EXPECT_FALSE(e.empty()) << bad;
  }
}

TEST(DashboardUnit, RefusesABadListenWithExit2) {
  std::ostringstream out, err;
  hil::launcher::DashboardOptions o;
  o.listen = "localhost";
  EXPECT_EQ(hil::launcher::monitor_web(o, out, err), 2);
  EXPECT_NE(err.str().find("hil monitor web: bad --listen 'localhost': no port"), std::string::npos) << err.str();
  EXPECT_TRUE(out.str().empty()) << out.str();

  // A port that is taken: the server says so (monitor_web turns it into exit 2).
  auto state = std::make_shared<DashboardState>(60.0, 10.0);
  DashboardServer first(state), second(state);
  std::string error;
  const int port = first.start({"127.0.0.1", 0}, error);
  ASSERT_GT(port, 0) << error;
  EXPECT_EQ(second.start({"127.0.0.1", port}, error), -1);
  EXPECT_NE(error.find("cannot listen on 127.0.0.1:" + std::to_string(port)), std::string::npos) << error;
}

TEST(DashboardUnit, ServesThePageSnapshotAndStreamsToSeveralClients) {
  auto state = std::make_shared<DashboardState>(60.0, 10.0);
  state->on(wheel(0, 5, 12.5));
  DashboardServer server(state);
  std::string error;
  const int port = server.start({"127.0.0.1", 0}, error);
  ASSERT_GT(port, 0) << error;
  // Pushes at 20 Hz, as the DDS loop of `hil monitor web` would make them.
  std::atomic<bool> pushing{true};
  std::thread pusher([&] {
    while (pushing) {
      state->sample();
      std::this_thread::sleep_for(50ms);
    }
  });

  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(5, 0);
  auto page = cli.Get("/");
  ASSERT_TRUE(page) << httplib::to_string(page.error());
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->get_header_value("Content-Type").find("text/html"), std::string::npos);
  EXPECT_NE(page->body.find("id=\"sim-time\""), std::string::npos);
  EXPECT_NE(page->body.find("new EventSource(\"events\")"), std::string::npos);
  // Offline: nothing fetched from elsewhere.
  EXPECT_EQ(page->body.find("src=\"http"), std::string::npos);
  EXPECT_EQ(page->body.find("href=\"http"), std::string::npos);
  EXPECT_EQ(page->body.find("@import"), std::string::npos);

  auto snap = cli.Get("/api/snapshot");
  ASSERT_TRUE(snap);
  EXPECT_EQ(snap->status, 200);
  EXPECT_EQ(snap->get_header_value("Content-Type"), "application/json");
  const json j = json::parse(snap->body);
  EXPECT_DOUBLE_EQ(j["signals"]["wheel_speed.0"]["v"].get<double>(), 12.5);
  EXPECT_EQ(j["streams"], 0);

  auto missing = cli.Get("/nothing");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_NE(missing->body.find("no /nothing here"), std::string::npos) << missing->body;

  // Three browsers at once, each reading two events; the first one brings the history.
  std::vector<std::thread> clients;
  std::vector<std::string> got(3);
  for (std::size_t i = 0; i < got.size(); ++i) {
    clients.emplace_back([&, i] {
      httplib::Client c("127.0.0.1", port);
      c.set_read_timeout(5, 0);
      c.Get("/events", [&](const char* data, std::size_t n) {
        got[i].append(data, n);
        std::size_t events = 0;
        for (auto p = got[i].find("data: "); p != std::string::npos; p = got[i].find("data: ", p + 1)) ++events;
        return events < 2;  // then go away, as a closed tab does
      });
    });
  }
  for (auto& t : clients) t.join();
  for (const auto& text : got) {
    const json ev = first_event(text);
    ASSERT_FALSE(ev.is_null()) << text;
    EXPECT_TRUE(ev["history"].get<bool>());
    EXPECT_GE(ev["signals"]["wheel_speed.0"]["pts"].size(), 1u);
    EXPECT_GE(ev["streams"].get<int>(), 1);
  }
  // The clients went away: the server notices at its next write and frees their streams.
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (server.streams() > 0 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(20ms);
  EXPECT_EQ(server.streams(), 0);

  // stop() with a stream open ends the stream and returns promptly.
  std::atomic<bool> streaming{false};
  std::thread reader([&] {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(10, 0);
    c.Get("/events", [&](const char*, std::size_t) {
      streaming = true;
      return true;
    });
  });
  while (!streaming) std::this_thread::sleep_for(10ms);
  const auto t0 = std::chrono::steady_clock::now();
  server.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 3s);
  reader.join();
  pushing = false;
  pusher.join();
}

// ---- in a browser, against a running bench --------------------------------------------------

namespace {

// Own domains, apart from test_hil_run's 100..199 and test_monitor's 200..231.
std::string browser_domain() { return std::to_string(230 + getpid() % 3); }

const std::string kBench = std::string(HIL_SOURCE_DIR) + "/tests/integration/data/monitor_bench.yaml";

// Stops what is still running at scope exit (a failed assertion leaves no bench behind).
struct Children {
  std::vector<pid_t> pids;
  ~Children() {
    for (pid_t p : pids) {
      if (p > 0 && kill(p, 0) == 0) {
        kill(p, SIGTERM);
        hil::test::wait_exit(p, std::chrono::seconds(10));
      }
    }
  }
};

// Half a unit of the last digit shown ("42.6800": 5e-5; "1.2500e-5": 5e-10).
double shown_precision(const std::string& s) {
  const auto e = s.find_first_of("eE");
  const std::string mant = s.substr(0, e);
  const auto dot = mant.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(mant.size() - dot - 1);
  double tol = 0.5 * std::pow(10.0, -decimals);
  if (e != std::string::npos) tol *= std::pow(10.0, std::stoi(s.substr(e + 1)));
  return tol * (1.0 + 1e-9);
}

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> v;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.front() == '{') v.push_back(json::parse(line));
  }
  return v;
}

}  // namespace

TEST(DashboardBrowser, ShowsTheRunningBenchAsItsTelemetrySays) {
  const auto t_start = std::chrono::steady_clock::now();
  // Never a silent skip: a missing browser or tool is a failure that says how to get it.
  const std::string chromium = "/usr/bin/chromium";
  const fs::path js = fs::path(HIL_SOURCE_DIR) / "tests" / "js";
  const std::string node = HIL_NODE_EXE;
  ASSERT_TRUE(fs::exists(chromium)) << "Debian's chromium is missing (" << chromium
                                    << "): run ./scripts/bootstrap.sh test, which installs it";
  ASSERT_TRUE(fs::exists(js / "node_modules" / "playwright-core" / "package.json"))
      << "playwright-core is missing in " << (js / "node_modules").string()
      << ": run ./scripts/bootstrap.sh test, which installs it (npm ci --prefix tests/js)";
  ASSERT_TRUE(node.find("NOTFOUND") == std::string::npos && fs::exists(node))
      << "Node.js was not found when this was configured (" << node
      << "): run ./scripts/bootstrap.sh test, which installs it";

  TempDir dir;
  const std::string domain = browser_domain();
  Children children;
  // No recording and no plots: not what this test looks at, and less load on the machine.
  auto bench = hil::test::spawn(HIL_EXE,
                                {"run", kBench, "--out", (dir.path() / "run").string(), "--domain", domain,
                                 "--no-progress", "--no-record", "--no-plots"},
                                dir.path() / "run.txt");
  children.pids.push_back(bench.pid);
  auto web = hil::test::spawn(HIL_EXE, {"monitor", "web", "--listen", "127.0.0.1:0", "--domain", domain},
                              dir.path() / "web.txt");
  children.pids.push_back(web.pid);
  // The independent reading of the same telemetry: another DDS participant, another process.
  auto echo = hil::test::spawn(HIL_EXE, {"monitor", "echo", "WheelTelemetry", "--domain", domain, "--duration", "60"},
                               dir.path() / "echo.txt");
  children.pids.push_back(echo.pid);

  std::string url, web_text;
  std::smatch m;
  const std::regex url_line(R"(^dashboard: (http://127\.0\.0\.1:([0-9]+)/)\n)");
  for (const auto until = std::chrono::steady_clock::now() + 15s; std::chrono::steady_clock::now() < until;) {
    web_text = hil::test::read_text(web.output);
    if (std::regex_search(web_text, m, url_line)) {
      url = m[1];
      break;
    }
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_FALSE(url.empty()) << "no `dashboard: URL` line from hil monitor web:\n" << web_text;
  EXPECT_NE(std::stoi(m[2]), 0) << "the bound port, not 0";

  auto check = hil::test::spawn(node, {(js / "dashboard_check.mjs").string(), url, "--gap", "3", "--wait", "30"},
                                dir.path() / "check.txt");
  children.pids.push_back(check.pid);
  const int check_rc = hil::test::wait_exit(check.pid, 90s);
  const std::string check_text = hil::test::read_text(check.output);
  kill(echo.pid, SIGINT);
  hil::test::wait_exit(echo.pid, 10s);
  kill(web.pid, SIGTERM);
  const int web_rc = hil::test::wait_exit(web.pid, 10s);
  kill(bench.pid, SIGINT);  // the bench has shown what it had to; no need to wait for its end
  hil::test::wait_exit(bench.pid, 30s);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::cout << "browser test took " << took << " s\n";
  RecordProperty("wall_s", std::to_string(took));

  ASSERT_EQ(check_rc, 0) << check_text << "\n--- web:\n" << hil::test::read_text(web.output);
  const auto lines = json_lines(check_text);
  ASSERT_FALSE(lines.empty()) << check_text;
  const json& r = lines.back();
  EXPECT_TRUE(r["page_errors"].empty()) << r["page_errors"].dump();
  EXPECT_TRUE(r["external_requests"].empty()) << "the page must work offline: " << r["external_requests"].dump();
  EXPECT_EQ(web_rc, 130) << "SIGTERM: a clean stop\n" << hil::test::read_text(web.output);
  EXPECT_EQ(hil::test::read_text(web.output), web_text.substr(0, web_text.find('\n') + 1))
      << "one line on stdout, nothing else";

  std::multimap<std::pair<int, uint64_t>, double> telemetry;  // (wheel, tick) -> speed, as echo saw it
  for (const auto& l : json_lines(hil::test::read_text(echo.output))) {
    const auto& s = l["sample"];
    telemetry.emplace(std::make_pair(s["wheel"].get<int>(), s["tick"].get<uint64_t>()), s["speed_rad_s"].get<double>());
  }
  ASSERT_FALSE(telemetry.empty()) << hil::test::read_text(echo.output);

  const auto& reads = r["reads"];
  ASSERT_EQ(reads.size(), 2u) << r.dump();
  for (const auto& rd : reads) {
    SCOPED_TRACE(rd.dump());
    // Sim time and tick come from the same SimClock sample: 10 Hz control, t = tick x 0.1 s.
    EXPECT_NEAR(std::stod(rd["sim_time"].get<std::string>()), 0.1 * std::stod(rd["tick"].get<std::string>()), 1e-3);
    ASSERT_EQ(rd["wheels"].size(), 2u);
    for (const auto& w : rd["wheels"]) {
      const int wi = w["wheel"];
      const uint64_t tick = std::stoull(w["tick"].get<std::string>());
      const std::string shown = w["speed"];
      const double v = std::stod(shown);
      const auto [lo, hi] = telemetry.equal_range({wi, tick});
      ASSERT_NE(lo, hi) << "wheel " << wi << " tick " << tick << ": not in hil monitor echo's WheelTelemetry";
      bool same = false;
      double echoed = 0.0;
      for (auto it = lo; it != hi; ++it) {
        echoed = it->second;
        same = same || std::fabs(it->second - v) <= shown_precision(shown);
      }
      EXPECT_TRUE(same) << "wheel " << wi << " tick " << tick << ": the page shows " << shown << ", echo saw " << echoed;
    }
    std::set<std::string> nodes;
    for (const auto& n : rd["nodes"]) {
      nodes.insert(n["node"].get<std::string>());
      EXPECT_EQ(n["state"], "active") << n.dump();
    }
    for (const char* n : {"dynamics", "sensors", "adcs", "can-gateway", "rw-x", "rw-y"}) EXPECT_TRUE(nodes.count(n)) << n;
    ASSERT_EQ(rd["devices"].size(), 2u);
    for (const auto& d : rd["devices"]) {
      EXPECT_EQ(d["nmt"], "operational") << d.dump();
      // The heartbeat's age, fresh: 100 ms heartbeats, reported twice a second.
      const std::string age = d["heartbeat_age"];
      ASSERT_NE(age, "-") << d.dump();
      EXPECT_LT(std::stod(age), 2.0) << d.dump();
    }
    EXPECT_GT(rd["timing_rows"].get<int>(), 0);
    EXPECT_GT(rd["latest_rows"].get<int>(), 10);
    for (const char* plot : {"wheel_speed", "rate", "attitude", "attitude_error", "timing"}) EXPECT_GT(rd["ink"][plot].get<int>(), 0) << plot;
    const uint64_t values = std::stoull(rd["values"].get<std::string>());
    const uint64_t points = std::stoull(rd["points"].get<std::string>());
    EXPECT_EQ(std::stoull(rd["decimated"].get<std::string>()), values - points);
  }
  // The values moved on between the two reads.
  const auto& a = reads[0];
  const auto& b = reads[1];
  EXPECT_GT(std::stod(b["sim_time"].get<std::string>()), std::stod(a["sim_time"].get<std::string>()) + 1.0);
  EXPECT_GT(std::stoull(b["tick"].get<std::string>()), std::stoull(a["tick"].get<std::string>()));
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_GT(std::stoull(b["wheels"][i]["tick"].get<std::string>()), std::stoull(a["wheels"][i]["tick"].get<std::string>()));
    EXPECT_NE(b["wheels"][i]["speed"], a["wheels"][i]["speed"]) << "wheel " << i;
  }
  EXPECT_NE(b["rate_x"], a["rate_x"]);
  // The attitude error to the bench's target (N) is live: shown, and moved on.
  ASSERT_TRUE(a["attitude_error"].is_string()) << a.dump();
  ASSERT_TRUE(b["attitude_error"].is_string()) << b.dump();
  EXPECT_NE(b["attitude_error"], a["attitude_error"]);
  // By the second read: each wheel by its device's name (DeviceHealth says which wheel a device
  // drives), and the bus load (BusStats, once a second) plotted.
  std::set<std::string> names;
  for (const auto& w : b["wheels"]) names.insert(w["name"].get<std::string>());
  EXPECT_EQ(names, (std::set<std::string>{"rw_x", "rw_y"})) << b.dump();
  EXPECT_GT(b["ink"]["bus"].get<int>(), 0) << b.dump();
  // Two browsers at once, both live.
  EXPECT_GE(r["snapshot_streams"].get<int>(), 2) << r.dump();
  EXPECT_EQ(r["second_page"]["wheels"].size(), 2u);
  EXPECT_EQ(r["second_page"]["conn"], "live");
  EXPECT_LT(took, 90.0);
}
