// Secure mode end to end (label security): a bench run with DDS Security, every node with its
// own certificate and permissions (scripts/dds-security, docs/dds-security.md), on a real
// domain with real processes. The secured run passes; a tool without a certificate sees
// nothing of it and cannot inject a fault; one whose permissions lack the fault topic is
// refused; the launcher's own identity may inject, and only its fault reaches the bench.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

using hil::test::TempDir;
using nlohmann::json;

namespace {

// Secured domains must be 0..230 (Cyclone's governance parser); apart from the DDS security
// tests' 180..185.
std::string domain() { return std::to_string(188 + getpid() % 2); }

const std::string kBench = std::string(HIL_SOURCE_DIR) + "/tests/integration/data/monitor_bench.yaml";

using hil::test::Result;

Result run_hil(const TempDir& dir, const std::string& tag, const std::vector<std::string>& args, int limit_s = 60) {
  return hil::test::run(HIL_EXE, args, dir.path() / (tag + ".txt"), std::chrono::seconds(limit_s));
}

}  // namespace

TEST(HilSecure, ASecuredRunPassesAndOnlyPermittedFaultsReachIt) {
  TempDir dir;
  const auto certs = dir.path() / "certs";
  const std::string make = std::string(HIL_SOURCE_DIR) + "/scripts/dds-security " + certs.string() +
                           " --nodes \"dynamics sensors adcs can-gateway rw-x rw-y hil recorder\" > " +
                           (dir.path() / "certs.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(make.c_str()), 0) << hil::test::read_text(dir.path() / "certs.txt");

  // A missing identity is refused before anything starts, with the command that makes it.
  const auto few = dir.path() / "few";
  const std::string make_few = std::string(HIL_SOURCE_DIR) + "/scripts/dds-security " + few.string() +
                               " --nodes \"adcs hil\" > /dev/null 2>&1";
  ASSERT_EQ(std::system(make_few.c_str()), 0);
  const Result refused = run_hil(dir, "refused", {"run", kBench, "--secure", few.string(), "--out",
                                                  (dir.path() / "refused").string(), "--domain", domain()});
  EXPECT_EQ(refused.rc, 2) << refused.text;
  EXPECT_NE(refused.text.find("no certificate or permissions for rw-x, rw-y, can-gateway, sensors, dynamics, recorder"), std::string::npos)
      << refused.text;
  EXPECT_NE(refused.text.find("scripts/dds-security"), std::string::npos) << refused.text;

  const auto run_out = dir.path() / "run";
  auto bench = hil::test::spawn(HIL_EXE, {"run", kBench, "--secure", certs.string(), "--out", run_out.string(), "--domain",
                                          domain(), "--no-progress", "--no-plots"},
                                dir.path() / "run.txt");
  // With the launcher's identity the bench is visible: wait for its clock.
  const Result seen = run_hil(dir, "seen", {"monitor", "echo", "SimClock", "--secure", certs.string(), "--domain",
                                            domain(), "--count", "1", "--duration", "30"});
  ASSERT_EQ(seen.rc, 0) << seen.text << hil::test::read_text(dir.path() / "run.txt");

  // Without a certificate: nothing of the bench is seen, and no fault command is taken.
  const Result blind = run_hil(dir, "blind", {"monitor", "echo", "SimClock", "--domain", domain(), "--duration", "2"});
  EXPECT_EQ(blind.rc, 1) << blind.text;
  EXPECT_NE(blind.text.find("no SimClock sample"), std::string::npos) << blind.text;
  const std::vector<std::string> fault{"fault", "inject", "gyro", "gyro_noise_rise", "--param", "sigma_deg_s=0.001",
                                       "--for", "1", "--domain", domain()};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = fault;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const Result plain = run_hil(dir, "plain", with({"--name", "plain_try", "--timeout", "3"}));
  EXPECT_EQ(plain.rc, 1) << plain.text;
  EXPECT_NE(plain.text.find("nothing on DDS domain"), std::string::npos) << plain.text;
  // A certificate whose permissions do not cover FaultCommand: its writer is refused.
  const Result sensors = run_hil(dir, "sensors", with({"--name", "sensors_try", "--timeout", "5", "--secure",
                                                        certs.string(), "--identity", "sensors"}));
  EXPECT_EQ(sensors.rc, 1) << sensors.text;
  EXPECT_NE(sensors.text.find("NOT_ALLOWED_BY_SECURITY"), std::string::npos) << sensors.text;
  // The launcher's identity may inject: the positive control.
  const Result permitted = run_hil(dir, "permitted", with({"--name", "permitted", "--secure", certs.string(), "--timeout", "20"}));
  EXPECT_EQ(permitted.rc, 0) << permitted.text;
  EXPECT_NE(permitted.text.find("fault permitted injected by sensors"), std::string::npos) << permitted.text;

  ASSERT_EQ(hil::test::wait_exit(bench.pid, std::chrono::seconds(120)), 0) << hil::test::read_text(dir.path() / "run.txt");
  // The bench acted on the permitted fault only: its fault events and the recorded commands.
  const json summary = json::parse(hil::test::read_text(run_out / "summary.json"));
  std::vector<std::string> names;
  for (const auto& f : summary["faults"]) names.push_back(f.value("fault", ""));
  EXPECT_EQ(names, std::vector<std::string>{"permitted"}) << summary["faults"].dump(2);
  const std::string commands = hil::test::read_text(run_out / "csv" / "FaultCommand.csv");
  EXPECT_NE(commands.find("permitted"), std::string::npos) << commands;
  EXPECT_EQ(commands.find("plain_try"), std::string::npos) << commands;
  EXPECT_EQ(commands.find("sensors_try"), std::string::npos) << commands;
}
