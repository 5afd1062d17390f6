// hil-canbus as a process: readiness, frame exchange, SIGTERM -> exit 0 + metrics file, the
// medium down and up again by SIGUSR1 / SIGUSR2, and a second instance on the same bus -> exit 2.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bus/can/frame.hpp"
#include "bus/can/sim_bus.hpp"

extern char** environ;

namespace hil::can {
namespace {

using namespace std::chrono_literals;

// A child process started by the test; killed on destruction if still running.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::string& stderr_path) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw std::runtime_error("posix_spawn failed");
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  void signal(int sig) const { ::kill(pid_, sig); }

  // Exit status, or -1 if it did not exit within `limit` (then it is killed).
  int wait_exit(std::chrono::milliseconds limit = 10s) {
    const auto end = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > end) return -1;
      std::this_thread::sleep_for(5ms);
    }
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

 private:
  pid_t pid_ = -1;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string temp_path(const std::string& what) {
  return (std::filesystem::temp_directory_path() /
          ("hil-canbus-" + std::to_string(::getpid()) + "-" + what))
      .string();
}

// Retries until the server listens; failed connects are not counted by the server.
std::unique_ptr<Channel> open_when_ready(const std::string& bus) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  for (;;) {
    try {
      return open_channel("sim:" + bus);
    } catch (const std::runtime_error&) {
      if (std::chrono::steady_clock::now() > end) throw;
      std::this_thread::sleep_for(10ms);
    }
  }
}

TEST(CanbusNode, ExchangesFramesAndWritesMetricsOnSigterm) {
  const std::string bus = "node" + std::to_string(::getpid());
  const std::string metrics = temp_path("metrics.json");
  const std::string log = temp_path("stderr.log");
  std::remove(metrics.c_str());
  Child node({HIL_CANBUS_EXE, "--bus", bus, "--metrics", metrics, "--log-level", "info"}, log);

  auto a = open_when_ready(bus);
  auto b = open_channel("sim:" + bus);
  ASSERT_EQ(a->send(make_frame(0x123, {0xCA, 0xFE})), Status::ok);
  RxFrame rx{};
  ASSERT_EQ(b->receive(rx, 5000), Status::ok);
  EXPECT_EQ(frame_to_string(rx.frame), "123#CAFE");
  EXPECT_TRUE(sim_bus_running(bus));

  node.signal(SIGTERM);
  EXPECT_EQ(node.wait_exit(), 0);
  EXPECT_EQ(b->receive(rx, 5000), Status::closed);

  EXPECT_NE(read_file(log).find("userspace CAN bus '" + bus + "' ready"), std::string::npos)
      << read_file(log);
  const nlohmann::json j = nlohmann::json::parse(read_file(metrics));
  EXPECT_EQ(j.at("node"), "canbus");
  EXPECT_EQ(j.at("metrics").at("can_bus_frames"), 1);
  // One 2-byte standard frame on the modelled 1 Mbit/s wire: 75 bits, 75 us; over its own span
  // the load is 100 %.
  EXPECT_EQ(j.at("metrics").at("can_bus_bits"), 75);
  EXPECT_DOUBLE_EQ(j.at("metrics").at("can_bus_busy_s").get<double>(), 75e-6);
  EXPECT_DOUBLE_EQ(j.at("metrics").at("can_bus_load_pct").get<double>(), 100.0);
  EXPECT_GE(j.at("metrics").at("can_bus_load_peak_pct").get<double>(), 0.0);
  EXPECT_EQ(j.at("metrics").at("can_bus_max_wait_us"), 0.0);
  EXPECT_EQ(j.at("wire").at("bitrate_bps"), 1000000);
  EXPECT_EQ(j.at("wire").at("wire_timing"), false);
  EXPECT_EQ(j.at("counters").at("frames"), 1);
  EXPECT_EQ(j.at("counters").at("rejected"), 0);
  EXPECT_EQ(j.at("counters").at("dropped"), 0);
  EXPECT_EQ(j.at("counters").at("clients_connected"), 2);
  std::remove(metrics.c_str());
  std::remove(log.c_str());
}

// can_bus_loss on the userspace bus: SIGUSR1 takes the medium down (every frame lost, counted,
// the clients stay connected), SIGUSR2 brings it back.
TEST(CanbusNode, MediumDownLosesEveryFrameUntilItIsBack) {
  const std::string bus = "medium" + std::to_string(::getpid());
  const std::string metrics = temp_path("medium.json");
  const std::string log = temp_path("medium.log");
  Child node({HIL_CANBUS_EXE, "--bus", bus, "--metrics", metrics, "--log-level", "info"}, log);
  auto a = open_when_ready(bus);
  auto b = open_channel("sim:" + bus);
  RxFrame rx{};
  ASSERT_EQ(a->send(make_frame(0x101, {1})), Status::ok);
  ASSERT_EQ(b->receive(rx, 5000), Status::ok);

  node.signal(SIGUSR1);
  const auto end = std::chrono::steady_clock::now() + 5s;
  while (read_file(log).find("medium down") == std::string::npos && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(5ms);
  }
  for (std::uint8_t k = 0; k < 5; ++k) EXPECT_EQ(a->send(make_frame(0x102, {k})), Status::ok);  // nothing said to the sender
  EXPECT_EQ(b->receive(rx, 300), Status::timeout);

  node.signal(SIGUSR2);
  const auto end2 = std::chrono::steady_clock::now() + 5s;
  while (read_file(log).find("medium up again") == std::string::npos && std::chrono::steady_clock::now() < end2) {
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_EQ(b->send(make_frame(0x103, {9})), Status::ok);
  ASSERT_EQ(a->receive(rx, 5000), Status::ok);
  EXPECT_EQ(frame_to_string(rx.frame), "103#09");

  node.signal(SIGTERM);
  EXPECT_EQ(node.wait_exit(), 0);
  const nlohmann::json j = nlohmann::json::parse(read_file(metrics));
  EXPECT_EQ(j.at("counters").at("lost_medium_down"), 5);
  EXPECT_EQ(j.at("counters").at("frames"), 2);
  EXPECT_NE(read_file(log).find("5 frames were lost"), std::string::npos) << read_file(log);
  std::remove(metrics.c_str());
  std::remove(log.c_str());
}

TEST(CanbusNode, BitRateAndLoadOverGivenBusTime) {
  const std::string bus = "node3-" + std::to_string(::getpid());
  const std::string metrics = temp_path("metrics3.json");
  const std::string log = temp_path("stderr3.log");
  Child node({HIL_CANBUS_EXE, "--bus", bus, "--metrics", metrics, "--bitrate", "500000",
              "--load-over-s", "0.001"},
             log);
  auto a = open_when_ready(bus);
  auto b = open_channel("sim:" + bus);
  for (int i = 0; i < 4; ++i)
    ASSERT_EQ(a->send(make_frame(0x211, {1, 2, 3, 4, 5, 6, 7, 8})), Status::ok);
  RxFrame rx{};
  for (int i = 0; i < 4; ++i) ASSERT_EQ(b->receive(rx, 5000), Status::ok);
  node.signal(SIGTERM);
  EXPECT_EQ(node.wait_exit(), 0);
  const nlohmann::json j = nlohmann::json::parse(read_file(metrics));
  // 4 x 135 bits at 500 kbit/s = 1.08 ms of wire time in 1 ms of bus time: 108 %.
  EXPECT_EQ(j.at("metrics").at("can_bus_bits"), 540);
  EXPECT_NEAR(j.at("metrics").at("can_bus_load_pct").get<double>(), 108.0, 1e-9);
  EXPECT_EQ(j.at("wire").at("bitrate_bps"), 500000);
  EXPECT_EQ(j.at("wire").at("load_over_s"), 0.001);
  std::remove(metrics.c_str());
  std::remove(log.c_str());
}

TEST(CanbusNode, SecondInstanceOnTheSameBusExitsWith2) {
  const std::string bus = "node2-" + std::to_string(::getpid());
  const std::string log1 = temp_path("first.log");
  const std::string log2 = temp_path("second.log");
  Child first({HIL_CANBUS_EXE, "--bus", bus}, log1);
  (void)open_when_ready(bus);

  Child second({HIL_CANBUS_EXE, "--bus", bus}, log2);
  EXPECT_EQ(second.wait_exit(), 2);
  const std::string err = read_file(log2);
  EXPECT_NE(err.find("userspace CAN bus '" + bus + "' is already running"), std::string::npos)
      << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;

  first.signal(SIGINT);
  EXPECT_EQ(first.wait_exit(), 0);
  std::remove(log1.c_str());
  std::remove(log2.c_str());
}

}  // namespace
}  // namespace hil::can
