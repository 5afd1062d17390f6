// `hil monitor` against a real running bench (real processes on a real DDS domain), with
// nothing running, and with bad input; and the run's report.html.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

using hil::test::TempDir;
using nlohmann::json;

namespace {

// Own domains, apart from test_hil_run's 100..199.
uint32_t domain_for(int offset) { return static_cast<uint32_t>(200 + (getpid() % 4) * 8 + offset); }

const std::string kBench = std::string(HIL_SOURCE_DIR) + "/tests/integration/data/monitor_bench.yaml";

using hil::test::Result;

Result run_hil(const TempDir& dir, const std::string& tag, const std::vector<std::string>& args, int limit_s = 60) {
  return hil::test::run(HIL_EXE, args, dir.path() / (tag + ".txt"), std::chrono::seconds(limit_s));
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

TEST(HilMonitor, SeesARunningBench) {
  TempDir dir;
  const std::string domain = std::to_string(domain_for(0));
  const auto run_out = dir.path() / "run";
  auto bench = hil::test::spawn(HIL_EXE, {"run", kBench, "--out", run_out.string(), "--domain", domain, "--no-progress"},
                                dir.path() / "run.txt");
  // The bench is up once its clock ticks: echo waits for the first SimClock samples.
  const Result echo = run_hil(dir, "echo", {"monitor", "echo", "SimClock", "--domain", domain, "--count", "3", "--duration", "20"});
  ASSERT_EQ(echo.rc, 0) << echo.text;
  const auto samples = json_lines(echo.text);
  ASSERT_EQ(samples.size(), 3u) << echo.text;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i]["topic"], "SimClock");
    ASSERT_TRUE(samples[i]["sample"].contains("tick")) << samples[i].dump();
    if (i > 0) {
      EXPECT_GT(samples[i]["sample"]["tick"].get<uint64_t>(), samples[i - 1]["sample"]["tick"].get<uint64_t>());
    }
  }

  // The plant's truth carries the attitude error against the scenario's target (N here): the
  // angle of q_BN from identity, as summary.json computes it.
  const Result truth = run_hil(dir, "truth", {"monitor", "echo", "TruthState", "--domain", domain, "--count", "3", "--duration", "10"});
  ASSERT_EQ(truth.rc, 0) << truth.text;
  const auto truths = json_lines(truth.text);
  ASSERT_EQ(truths.size(), 3u) << truth.text;
  for (const auto& l : truths) {
    const auto& s = l["sample"];
    ASSERT_TRUE(s["has_target"].get<bool>()) << s.dump();
    EXPECT_EQ(s["target_q_BN"], json::array({1.0, 0.0, 0.0, 0.0})) << s.dump();
    const auto q = s["q_BN"].get<std::vector<double>>();
    const double angle = 2.0 * std::atan2(std::hypot(q[1], q[2], q[3]), std::fabs(q[0]));
    EXPECT_NEAR(s["attitude_error_rad"].get<double>(), angle, 1e-9) << s.dump();
  }
  EXPECT_GT(truths.back()["sample"]["attitude_error_rad"].get<double>(), 0.0) << "the craft turns from N";

  const Result topics = run_hil(dir, "topics", {"monitor", "topics", "--domain", domain, "--wait", "2"});
  ASSERT_EQ(topics.rc, 0) << topics.text;
  // Every node of the scenario by its participant name, and the bus's topics with their writers.
  for (const char* node : {"dynamics", "sensors", "adcs", "can-gateway", "rw-x", "rw-y"}) {
    EXPECT_NE(topics.text.find("  " + std::string(node) + " "), std::string::npos) << node << "\n" << topics.text;
  }
  std::smatch m;
  ASSERT_TRUE(std::regex_search(topics.text, m, std::regex(R"(\n  SimClock +([0-9.]+) +dynamics )"))) << topics.text;
  // 10 Hz control rate in real time at 1x: the measured rate is of that order (not a timing test).
  EXPECT_GT(std::stod(m[1]), 5.0) << topics.text;
  EXPECT_LT(std::stod(m[1]), 15.0) << topics.text;
  EXPECT_TRUE(std::regex_search(topics.text, std::regex(R"(\n  WheelCommand +[0-9.]+ +adcs +(recorder, )?can-gateway)"))) << topics.text;

  const Result hz = run_hil(dir, "hz", {"monitor", "hz", "GyroSample", "--domain", domain, "--duration", "3"});
  ASSERT_EQ(hz.rc, 0) << hz.text;
  ASSERT_TRUE(std::regex_search(hz.text, m, std::regex(R"(GyroSample: ([0-9]+) samples in ([0-9.]+) s)"))) << hz.text;
  EXPECT_GT(std::stoi(m[1]), 10) << hz.text;
  EXPECT_TRUE(std::regex_search(hz.text, std::regex(R"(GyroSample: [0-9.]+ Hz over)"))) << hz.text;

  const Result health = run_hil(dir, "health", {"monitor", "health", "--domain", domain, "--once", "--wait", "2"});
  ASSERT_EQ(health.rc, 0) << health.text;
  EXPECT_TRUE(std::regex_search(health.text, std::regex(R"(\n  adcs +active )"))) << health.text;
  // The heartbeat's age: fresh (100 ms heartbeats, reported twice a second), not "-".
  ASSERT_TRUE(std::regex_search(health.text, m, std::regex(R"(\n  rw_x +0x11 operational +ok +([0-9.]+)s )")))
      << health.text;
  EXPECT_LT(std::stod(m[1]), 2.0) << health.text;
  // The bus's load as the gateway sees it: traffic, far from full.
  ASSERT_TRUE(std::regex_search(health.text, m, std::regex(R"(\n  bus A \([a-z]+:[^)]+\): load ([0-9.]+) %)")))
      << health.text;
  EXPECT_GT(std::stod(m[1]), 0.0) << health.text;
  EXPECT_LT(std::stod(m[1]), 50.0) << health.text;

  ASSERT_EQ(hil::test::wait_exit(bench.pid, std::chrono::seconds(120)), 0) << hil::test::read_text(dir.path() / "run.txt");
  // The run's page: verdict and criteria, made from its summary.
  const std::string page = hil::test::read_text(run_out / "report.html");
  EXPECT_NE(page.find("<span id=\"verdict\" class=\"pass\">PASSED</span>"), std::string::npos);
  EXPECT_NE(page.find("rate_falling"), std::string::npos);
  EXPECT_NE(page.find("<img src=\"plots/rates.png\""), std::string::npos) << "plots listed";
}

TEST(HilMonitor, SaysSoWhenNothingRuns) {
  TempDir dir;
  const std::string domain = std::to_string(domain_for(1));
  const Result topics = run_hil(dir, "topics", {"monitor", "topics", "--domain", domain, "--wait", "0.5"});
  EXPECT_EQ(topics.rc, 1) << topics.text;
  EXPECT_NE(topics.text.find("no other participant seen"), std::string::npos) << topics.text;
  const Result hz = run_hil(dir, "hz", {"monitor", "hz", "SimClock", "--domain", domain, "--duration", "1.5"});
  EXPECT_EQ(hz.rc, 1) << hz.text;
  EXPECT_NE(hz.text.find("SimClock: no sample yet (0 writer(s) matched"), std::string::npos) << hz.text;
  EXPECT_NE(hz.text.find("SimClock: 0 samples in"), std::string::npos) << hz.text;
  const Result echo = run_hil(dir, "echo", {"monitor", "echo", "WheelTelemetry", "--domain", domain, "--duration", "0.5"});
  EXPECT_EQ(echo.rc, 1) << echo.text;
  EXPECT_NE(echo.text.find("no WheelTelemetry sample"), std::string::npos) << echo.text;
  const Result health = run_hil(dir, "health", {"monitor", "health", "--domain", domain, "--once", "--wait", "0.5"});
  EXPECT_EQ(health.rc, 1) << health.text;
  EXPECT_NE(health.text.find("no node health seen"), std::string::npos) << health.text;
}

TEST(HilMonitor, RefusesUnknownTopicsAndBadOptions) {
  TempDir dir;
  const Result hz = run_hil(dir, "hz", {"monitor", "hz", "WheelTorque", "--duration", "1"});
  EXPECT_EQ(hz.rc, 2) << hz.text;
  EXPECT_NE(hz.text.find("unknown topic 'WheelTorque' (testbed topics: SimClock, TruthState"), std::string::npos)
      << hz.text;
  const Result dom = run_hil(dir, "dom", {"monitor", "topics", "--domain", "500"});
  EXPECT_EQ(dom.rc, 2) << dom.text;
  const Result report = run_hil(dir, "report", {"report", dir.path().string()});
  EXPECT_EQ(report.rc, 2) << report.text;
  EXPECT_NE(report.text.find("hil report: no "), std::string::npos) << report.text;
}
