// security_peer: one DDS participant of the DDS Security tests (security_test.cpp), one identity
// per process. It takes its Cyclone configuration the way a testbed node does: from
// CYCLONEDDS_URI (--config sets it before the participant is made), through hil::dds.
//
//   security_peer MODE [--config URI] [--domain N] [--topic T] [--seconds S] [--count N]
//                      [--base B] [--period-ms P]
// MODE:
//   participant  make the participant only
//   publish      make a writer on T and write every P ms (default 20) for S seconds; sample i
//                carries the marker B*1000000+i (tick, or the name of a FaultCommand)
//   subscribe    make a reader on T and take for S seconds or until N samples came
//   pong         echo LatencyPing samples onto LatencyPong for S seconds
//   ping         N round trips LatencyPing -> LatencyPong (after 200 warm-up ones)
// Output (stdout, one fact a line):
//   publish:    "created", then "published <n> matched <readers>"
//   subscribe:  "created", "base <B> <count>" per marker base seen, "received <n> matched_max <w>"
//   ping:       "rtt_us n <n> min <x> median <x> p90 <x> p99 <x> mean <x>"
// Exit status: 0 done; 3 writer/reader refused by access control (DDS_RETCODE_NOT_ALLOWED_BY_
// SECURITY); 4 participant refused; 5 other DDS error; 2 bad usage. Errors: one line on stderr.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "bus/dds/topics.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace hd = hil::dds;
namespace msg = hil::msg;

constexpr uint64_t kBaseScale = 1'000'000;

struct Options {
  std::string mode;
  std::string config;
  uint32_t domain = 180;
  std::string topic = "WheelCommand";
  double seconds = 5.0;
  long count = 0;
  uint64_t base = 1;
  int period_ms = 20;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr, "security_peer: %s\n", why);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  if (argc < 2) usage("no mode given");
  o.mode = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage(("option " + a + " needs a value").c_str());
    const char* v = argv[++i];
    if (a == "--config") o.config = v;
    else if (a == "--domain") o.domain = static_cast<uint32_t>(std::strtoul(v, nullptr, 10));
    else if (a == "--topic") o.topic = v;
    else if (a == "--seconds") o.seconds = std::strtod(v, nullptr);
    else if (a == "--count") o.count = std::strtol(v, nullptr, 10);
    else if (a == "--base") o.base = std::strtoull(v, nullptr, 10);
    else if (a == "--period-ms") o.period_ms = static_cast<int>(std::strtol(v, nullptr, 10));
    else usage(("unknown option " + a).c_str());
  }
  return o;
}

// Marker of a sample: tick for the command/sample types, the name text for a FaultCommand.
template <class Msg>
void stamp(Msg& m, uint64_t marker) {
  m.t_ns = 0;
  m.tick = marker;
}
template <>
void stamp(msg::FaultCommand& m, uint64_t marker) {
  std::snprintf(m.name.data(), m.name.size(), "%llu", static_cast<unsigned long long>(marker));
  std::snprintf(m.kind.data(), m.kind.size(), "%s", "security_test");
}
template <class Msg>
uint64_t marker_of(const Msg& m) {
  return m.tick;
}
template <>
uint64_t marker_of(const msg::FaultCommand& m) {
  return std::strtoull(m.name.data(), nullptr, 10);
}

[[noreturn]] void fail(const std::system_error& e, int refused_status) {
  std::fprintf(stderr, "security_peer: %s\n", e.what());
  std::fflush(stdout);
  std::exit(e.code().value() == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY ? refused_status : 5);
}

hd::Participant make_participant(const Options& o) {
  try {
    return hd::Participant(o.domain, hd::ParticipantOptions{.name = "security_peer " + o.mode});
  } catch (const std::system_error& e) {
    std::fprintf(stderr, "security_peer: participant refused: %s\n", e.what());
    std::exit(4);
  }
}

Clock::time_point deadline_of(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

template <class Msg>
int publish(hd::Participant& p, const Options& o) {
  std::optional<hd::Writer<Msg>> w;
  try {
    w.emplace(p, hd::TopicTraits<Msg>::default_qos(), o.topic);
  } catch (const std::system_error& e) {
    fail(e, 3);
  }
  std::printf("created\n");
  std::fflush(stdout);
  const auto end = deadline_of(o.seconds);
  uint64_t i = 0;
  uint32_t matched = 0;
  while (Clock::now() < end) {
    Msg m{};
    stamp(m, o.base * kBaseScale + ++i);
    (void)w->write(m);
    matched = std::max(matched, w->matched());
    std::this_thread::sleep_for(std::chrono::milliseconds(o.period_ms));
  }
  std::printf("published %llu matched %u\n", static_cast<unsigned long long>(w->written()), matched);
  return 0;
}

template <class Msg>
int subscribe(hd::Participant& p, const Options& o) {
  std::optional<hd::Reader<Msg>> r;
  try {
    r.emplace(p, hd::TopicTraits<Msg>::default_qos(), o.topic);
  } catch (const std::system_error& e) {
    fail(e, 3);
  }
  std::printf("created\n");
  std::fflush(stdout);
  hd::WaitSet ws(p);
  ws.attach(*r);
  std::map<uint64_t, long> bases;
  long n = 0;
  uint32_t matched_max = 0;
  const auto end = deadline_of(o.seconds);
  while (Clock::now() < end && (o.count <= 0 || n < o.count)) {
    (void)ws.wait(50ms);
    Msg m{};
    while (r->take(m)) {
      ++n;
      ++bases[marker_of(m) / kBaseScale];
    }
    matched_max = std::max(matched_max, r->matched());
  }
  for (const auto& [b, c] : bases) std::printf("base %llu %ld\n", static_cast<unsigned long long>(b), c);
  std::printf("received %ld matched_max %u\n", n, matched_max);
  return 0;
}

// Round-trip latency: ping writes WheelCommand samples on LatencyPing, pong echoes them on
// LatencyPong; reliable, volatile, keep-all (the event profile).
int pong(hd::Participant& p, const Options& o) {
  try {
    hd::Reader<msg::WheelCommand> in(p, hd::QosProfile::event(), "LatencyPing");
    hd::Writer<msg::WheelCommand> out(p, hd::QosProfile::event(), "LatencyPong");
    hd::WaitSet ws(p);
    ws.attach(in);
    std::printf("created\n");
    std::fflush(stdout);
    const auto end = deadline_of(o.seconds);
    msg::WheelCommand m{};
    while (Clock::now() < end) {
      (void)ws.wait(100ms);
      while (in.take(m)) {
        if (m.tick == UINT64_MAX) return 0;  // the pinger is done
        (void)out.write(m);
      }
    }
  } catch (const std::system_error& e) {
    fail(e, 3);
  }
  return 0;
}

int ping(hd::Participant& p, const Options& o) {
  try {
    hd::Writer<msg::WheelCommand> out(p, hd::QosProfile::event(), "LatencyPing");
    hd::Reader<msg::WheelCommand> in(p, hd::QosProfile::event(), "LatencyPong");
    hd::WaitSet ws(p);
    ws.attach(in);
    if (!out.wait_matched(1, std::chrono::seconds(20)) || !in.wait_matched(1, std::chrono::seconds(20))) {
      std::fprintf(stderr, "security_peer: ping: no pong matched within 20 s\n");
      return 5;
    }
    std::this_thread::sleep_for(200ms);  // let the remote side match both endpoints too
    const long n = o.count > 0 ? o.count : 2000;
    const long warmup = 200;
    std::vector<double> rtt_us;
    rtt_us.reserve(static_cast<size_t>(n));
    msg::WheelCommand m{};
    m.count = 4;
    for (long i = 0; i < warmup + n; ++i) {
      m.tick = static_cast<uint64_t>(i);
      const auto t0 = Clock::now();
      if (!out.write(m)) {
        std::fprintf(stderr, "security_peer: ping: write failed (%d)\n", out.last_error());
        return 5;
      }
      msg::WheelCommand r{};
      bool got = false;
      const auto give_up = t0 + 2s;
      while (!got && Clock::now() < give_up) {
        (void)ws.wait(100ms);
        while (in.take(r)) {
          if (r.tick == m.tick) got = true;
        }
      }
      const auto t1 = Clock::now();
      if (!got) {
        std::fprintf(stderr, "security_peer: ping: reply %ld lost\n", i);
        return 5;
      }
      if (i >= warmup) rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    m.tick = UINT64_MAX;
    (void)out.write(m);
    std::sort(rtt_us.begin(), rtt_us.end());
    double sum = 0;
    for (double x : rtt_us) sum += x;
    const auto at = [&](double q) { return rtt_us[static_cast<size_t>(q * static_cast<double>(rtt_us.size() - 1))]; };
    std::printf("rtt_us n %zu min %.1f median %.1f p90 %.1f p99 %.1f mean %.1f\n", rtt_us.size(), rtt_us.front(),
                at(0.5), at(0.9), at(0.99), sum / static_cast<double>(rtt_us.size()));
    std::this_thread::sleep_for(100ms);
  } catch (const std::system_error& e) {
    fail(e, 3);
  }
  return 0;
}

template <class Msg>
int run_endpoint(hd::Participant& p, const Options& o) {
  return o.mode == "publish" ? publish<Msg>(p, o) : subscribe<Msg>(p, o);
}

int run_typed(hd::Participant& p, const Options& o) {
  const std::string& t = o.topic;
  if (t == "WheelCommand") return run_endpoint<msg::WheelCommand>(p, o);
  if (t == "ThrusterCommand") return run_endpoint<msg::ThrusterCommand>(p, o);
  if (t == "GimbalCommand") return run_endpoint<msg::GimbalCommand>(p, o);
  if (t == "FaultCommand") return run_endpoint<msg::FaultCommand>(p, o);
  if (t == "GyroSample") return run_endpoint<msg::GyroSample>(p, o);
  usage(("topic " + t + " not supported (WheelCommand, ThrusterCommand, GimbalCommand, FaultCommand, GyroSample)").c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  if (!o.config.empty()) ::setenv("CYCLONEDDS_URI", o.config.c_str(), 1);
  if (o.mode != "participant" && o.mode != "publish" && o.mode != "subscribe" && o.mode != "ping" &&
      o.mode != "pong") {
    usage(("unknown mode " + o.mode).c_str());
  }
  hd::Participant p = make_participant(o);
  if (o.mode == "participant") {
    std::printf("created\n");
    return 0;
  }
  if (o.mode == "ping") return ping(p, o);
  if (o.mode == "pong") return pong(p, o);
  return run_typed(p, o);
}
