// Tests of hil::bus_dds on a real Cyclone domain (loopback only, per-process domain id).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>
#include <set>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "bus/dds/topics.hpp"
#include "tests/bus/dds/test_util.hpp"

namespace hil::dds {
namespace {

using namespace std::chrono_literals;
using test::kTimeout;
using test::take_within;
using test::test_domain;
using test::unique_topic;

// ---- sample values and field-by-field comparison, one pair per message type -----------------

void fill(msg::SimClock& m) {
  m.t_ns = -123'456'789'012;
  m.tick = 0xFFFF'FFFF'0000'0001ULL;
  m.end = true;
}
void expect_same(const msg::SimClock& a, const msg::SimClock& b) {
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.end, b.end);
}

void fill(msg::TruthState& m) {
  m.t_ns = 1'000'000'007;
  m.tick = 42;
  m.q_BN = {0.5, -0.5, 0.5, -0.5};
  m.omega_BN_B = {1e-3, -2e-3, 3e-3};
  m.H_N = {0.1, 0.2, -0.3};
  m.wheel_count = 4;
  for (std::size_t i = 0; i < msg::kMaxWheels; ++i) {
    m.wheel_speed_rad_s[i] = 100.0 * static_cast<double>(i) + 0.25;
    m.wheel_h_Nms[i] = -0.01 * static_cast<double>(i);
  }
  m.joint_count = 4;
  for (std::size_t i = 0; i < msg::kMaxJoints; ++i) {
    m.joint_angle_rad[i] = 0.3 * static_cast<double>(i) - 1.0;
    m.joint_rate_rad_s[i] = 0.002 * static_cast<double>(i);
  }
  m.has_target = true;
  m.target_q_BN = {0.0, 0.6, 0.0, 0.8};
  m.attitude_error_rad = 2.5;
}
void expect_same(const msg::TruthState& a, const msg::TruthState& b) {
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.q_BN, b.q_BN);
  EXPECT_EQ(a.omega_BN_B, b.omega_BN_B);
  EXPECT_EQ(a.H_N, b.H_N);
  EXPECT_EQ(a.wheel_count, b.wheel_count);
  EXPECT_EQ(a.wheel_speed_rad_s, b.wheel_speed_rad_s);
  EXPECT_EQ(a.wheel_h_Nms, b.wheel_h_Nms);
  EXPECT_EQ(a.joint_count, b.joint_count);
  EXPECT_EQ(a.joint_angle_rad, b.joint_angle_rad);
  EXPECT_EQ(a.joint_rate_rad_s, b.joint_rate_rad_s);
  EXPECT_EQ(a.has_target, b.has_target);
  EXPECT_EQ(a.target_q_BN, b.target_q_BN);
  EXPECT_EQ(a.attitude_error_rad, b.attitude_error_rad);
}

void fill(msg::GyroSample& m) {
  m.t_ns = 77;
  m.tick = 7;
  m.omega_BN_B = {-0.1, 0.2, 1e-9};
  m.valid = true;
}
void expect_same(const msg::GyroSample& a, const msg::GyroSample& b) {
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.omega_BN_B, b.omega_BN_B);
  EXPECT_EQ(a.valid, b.valid);
}

void fill(msg::WheelCommand& m) {
  m.t_ns = 5'000'000;
  m.tick = 5;
  m.count = 8;
  for (std::size_t i = 0; i < msg::kMaxWheels; ++i)
    m.torque_Nm[i] = 0.001 * static_cast<double>(i + 1) * (i % 2 == 0 ? 1.0 : -1.0);
}
void expect_same(const msg::WheelCommand& a, const msg::WheelCommand& b) {
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.torque_Nm, b.torque_Nm);
}

void fill(msg::WheelTelemetry& m) {
  m.wheel = 3;
  m.t_ns = 9;
  m.tick = 10;
  m.speed_rad_s = 523.5;
  m.torque_Nm = -0.0125;
  m.status = 0xDEAD'BEEFu;
}
void expect_same(const msg::WheelTelemetry& a, const msg::WheelTelemetry& b) {
  EXPECT_EQ(a.wheel, b.wheel);
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.speed_rad_s, b.speed_rad_s);
  EXPECT_EQ(a.torque_Nm, b.torque_Nm);
  EXPECT_EQ(a.status, b.status);
}

void fill(msg::WheelEffect& m) {
  m.wheel = 7;
  m.t_ns = 11;
  m.tick = 12;
  m.torque_Nm = 0.02;
}
void expect_same(const msg::WheelEffect& a, const msg::WheelEffect& b) {
  EXPECT_EQ(a.wheel, b.wheel);
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.torque_Nm, b.torque_Nm);
}

void fill(msg::NodeHealth& m) {
  msg::set_text(m.node, "adcs");
  m.t_ns = 13;
  m.state = msg::NodeState::active;
  m.errors = 2;
  m.warnings = 5;
  msg::set_text(m.message, "gyro stale for 3 ticks");
}
void expect_same(const msg::NodeHealth& a, const msg::NodeHealth& b) {
  EXPECT_EQ(msg::get_text(a.node), msg::get_text(b.node));
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.errors, b.errors);
  EXPECT_EQ(a.warnings, b.warnings);
  EXPECT_EQ(msg::get_text(a.message), msg::get_text(b.message));
}

// Types added with the thruster, gimbal and star-tracker topics compare with the defaulted ==.
void fill(msg::AttitudeSample& m) {
  m.t_ns = 21;
  m.tick = 22;
  m.q_BN = {0.1, 0.2, 0.3, 0.927};
  m.valid = true;
}
void fill(msg::EncoderSample& m) {
  m.t_ns = 23;
  m.tick = 24;
  m.count = 4;
  for (std::size_t i = 0; i < msg::kMaxJoints; ++i) {
    m.angle_rad[i] = 0.1 * static_cast<double>(i) - 0.3;
    m.rate_rad_s[i] = -0.01 * static_cast<double>(i);
  }
  m.valid = true;
}
void fill(msg::ThrusterCommand& m) {
  m.t_ns = 25;
  m.tick = 26;
  m.count = 6;
  for (std::size_t i = 0; i < msg::kMaxThrusters; ++i) m.on_time_s[i] = 0.01 * static_cast<double>(i);
  m.isolate_mask = 0xA5;
}
void fill(msg::ThrusterEffect& m) {
  m.thruster = 5;
  m.t_ns = 27;
  m.tick = 28;
  m.on_time_s = 0.042;
  m.thrust_N = 1.5;
}
void fill(msg::ThrusterTelemetry& m) {
  m.thruster = 2;
  m.t_ns = 29;
  m.tick = 30;
  m.on_time_s = 0.02;
  m.cycles = 123456;
}
void fill(msg::GimbalCommand& m) {
  m.t_ns = 31;
  m.tick = 32;
  m.count = 4;
  for (std::size_t i = 0; i < msg::kMaxJoints; ++i) m.torque_Nm[i] = 0.5 - 0.1 * static_cast<double>(i);
}
void fill(msg::GimbalEffect& m) {
  m.joint = 3;
  m.t_ns = 33;
  m.tick = 34;
  m.torque_Nm = -0.25;
}
template <class Msg>
void expect_same(const Msg& a, const Msg& b) {
  EXPECT_TRUE(a == b);
}

/// Sends `in` from one participant to another on the same domain and returns what arrived.
template <class Msg>
Msg send_and_receive(const Msg& in, const std::string& topic) {
  Participant pub(test_domain());
  Participant sub(test_domain());
  Writer<Msg> w(pub, TopicTraits<Msg>::default_qos(), topic);
  Reader<Msg> r(sub, TopicTraits<Msg>::default_qos(), topic);
  EXPECT_TRUE(w.wait_matched(1, kTimeout));
  EXPECT_TRUE(w.write(in));
  Msg out{};
  EXPECT_TRUE(take_within(sub, r, out));
  EXPECT_EQ(w.written(), 1u);
  EXPECT_EQ(w.failures(), 0u);
  EXPECT_EQ(r.taken(), 1u);
  return out;
}

// ---- round trip of every message type --------------------------------------------------------

template <class Msg>
class DdsRoundTrip : public ::testing::Test {};

using AllMessages =
    ::testing::Types<msg::SimClock, msg::TruthState, msg::GyroSample, msg::WheelCommand,
                     msg::WheelTelemetry, msg::WheelEffect, msg::NodeHealth, msg::AttitudeSample,
                     msg::EncoderSample, msg::ThrusterCommand, msg::ThrusterEffect,
                     msg::ThrusterTelemetry, msg::GimbalCommand, msg::GimbalEffect>;
TYPED_TEST_SUITE(DdsRoundTrip, AllMessages);

TYPED_TEST(DdsRoundTrip, AllFieldsSurvive) {
  TypeParam in{};
  fill(in);
  const TypeParam out = send_and_receive(in, unique_topic(TopicTraits<TypeParam>::name));
  expect_same(in, out);
}

TYPED_TEST(DdsRoundTrip, DefaultTopicNameIsTheTypeName) {
  Participant p(test_domain());
  Writer<TypeParam> w(p);
  char name[64] = {};
  ASSERT_GE(dds_get_name(dds_get_topic(w.handle()), name, sizeof name), 0);
  EXPECT_STREQ(name, TopicTraits<TypeParam>::name);
}

TEST(DdsTopicTraits, DefaultQos) {
  const QosProfile s = TopicTraits<msg::SimClock>::default_qos();
  EXPECT_EQ(s.reliability, Reliability::reliable);
  EXPECT_EQ(s.durability, Durability::transient_local);
  EXPECT_FALSE(s.keep_all);
  EXPECT_EQ(s.depth, 32);
  EXPECT_EQ(s.deadline, std::chrono::nanoseconds::max());
  EXPECT_EQ(s.max_blocking, 100ms);
  const QosProfile h = TopicTraits<msg::NodeHealth>::default_qos();
  EXPECT_EQ(h.reliability, Reliability::reliable);
  EXPECT_EQ(h.durability, Durability::transient_local);
  EXPECT_FALSE(h.keep_all);
  EXPECT_EQ(h.depth, 1);
  const QosProfile e = QosProfile::event();
  EXPECT_EQ(e.reliability, Reliability::reliable);
  EXPECT_EQ(e.durability, Durability::volatile_);
  EXPECT_TRUE(e.keep_all);
}

// ---- bounded text and enum edges --------------------------------------------------------------

TEST(DdsNodeHealthWire, TextIsTruncatedToItsBoundWithNul) {
  msg::NodeHealth in{};
  in.node.fill('n');     // no NUL at all: 32 characters
  in.message.fill('m');  // 96 characters
  in.state = msg::NodeState::inactive;
  const msg::NodeHealth out = send_and_receive(in, unique_topic("NodeHealth"));
  EXPECT_EQ(msg::get_text(out.node), std::string(msg::kNameLen - 1, 'n'));
  EXPECT_EQ(msg::get_text(out.message), std::string(msg::kTextLen - 1, 'm'));
  EXPECT_EQ(out.node.back(), '\0');
  EXPECT_EQ(out.message.back(), '\0');
  EXPECT_EQ(out.state, msg::NodeState::inactive);
}

TEST(DdsNodeHealthWire, SetTextTruncatesLongStrings) {
  msg::NodeHealth in{};
  msg::set_text(in.node, std::string(100, 'x'));
  msg::set_text(in.message, "ok");
  const msg::NodeHealth out = send_and_receive(in, unique_topic("NodeHealth"));
  EXPECT_EQ(msg::get_text(out.node), std::string(msg::kNameLen - 1, 'x'));
  EXPECT_EQ(msg::get_text(out.message), "ok");
}

TEST(DdsNodeHealthWire, UnknownStateGoesOutAsError) {
  msg::NodeHealth in{};
  msg::set_text(in.node, "rw0");
  in.state = static_cast<msg::NodeState>(200);
  const msg::NodeHealth out = send_and_receive(in, unique_topic("NodeHealth"));
  EXPECT_EQ(out.state, msg::NodeState::error);
}

// ---- keyed instances -------------------------------------------------------------------------

TEST(DdsKeys, TwoWheelsAreTwoInstances) {
  Participant pub(test_domain());
  Participant sub(test_domain());
  const std::string topic = unique_topic("WheelTelemetry");
  Writer<msg::WheelTelemetry> w(pub, QosProfile::stream(), topic);
  Reader<msg::WheelTelemetry> r(sub, QosProfile::stream(), topic);
  ASSERT_TRUE(w.wait_matched(1, kTimeout));
  msg::WheelTelemetry t{};
  t.wheel = 0;
  t.speed_rad_s = 10.0;
  ASSERT_TRUE(w.write(t));
  t.wheel = 1;
  t.speed_rad_s = 20.0;
  ASSERT_TRUE(w.write(t));
  std::set<int> wheels;
  for (int i = 0; i < 2; ++i) {
    msg::WheelTelemetry got{};
    ASSERT_TRUE(take_within(sub, r, got));
    EXPECT_EQ(got.speed_rad_s, 10.0 * (got.wheel + 1));
    wheels.insert(got.wheel);
  }
  EXPECT_EQ(wheels, (std::set<int>{0, 1}));
}

TEST(DdsKeys, KeepLastOneKeepsTheLatestPerInstance) {
  Participant pub(test_domain());
  const std::string topic = unique_topic("WheelEffect");
  QosProfile q = QosProfile::state();
  Writer<msg::WheelEffect> w(pub, q, topic);
  msg::WheelEffect e{};
  e.wheel = 0;
  e.tick = 1;
  ASSERT_TRUE(w.write(e));
  e.wheel = 1;
  e.tick = 2;
  ASSERT_TRUE(w.write(e));
  e.wheel = 0;
  e.tick = 3;
  ASSERT_TRUE(w.write(e));

  // A late joiner receives the writer's history: one sample per instance, the latest.
  Participant sub(test_domain());
  Reader<msg::WheelEffect> r(sub, q, topic);
  std::set<std::pair<int, uint64_t>> got;
  msg::WheelEffect x{};
  while (got.size() < 2 && take_within(sub, r, x)) got.insert({x.wheel, x.tick});
  EXPECT_EQ(got, (std::set<std::pair<int, uint64_t>>{{0, 3}, {1, 2}}));
  EXPECT_FALSE(r.take(x));
}

// ---- QoS ---------------------------------------------------------------------------------------

/// Writes ticks 0..2 with `q`, then creates a reader with `q` and returns the ticks it gets
/// (waiting up to `first_timeout` for the first).
std::vector<uint64_t> late_joiner_ticks(const QosProfile& q,
                                        std::chrono::nanoseconds first_timeout = kTimeout) {
  Participant pub(test_domain());
  const std::string topic = unique_topic("SimClock");
  Writer<msg::SimClock> w(pub, q, topic);
  for (uint64_t k = 0; k < 3; ++k) {
    msg::SimClock c{};
    c.tick = k;
    EXPECT_TRUE(w.write(c));
  }
  Participant sub(test_domain());
  Reader<msg::SimClock> r(sub, q, topic);
  std::vector<uint64_t> ticks;
  msg::SimClock c{};
  if (take_within(sub, r, c, first_timeout)) ticks.push_back(c.tick);
  // The rest of the history arrives with the first sample; allow a short grace period.
  while (take_within(sub, r, c, std::chrono::milliseconds(200))) ticks.push_back(c.tick);
  return ticks;
}

TEST(DdsQos, TransientLocalLateJoinerGetsTheLastSample) {
  EXPECT_EQ(late_joiner_ticks(QosProfile::stream()), (std::vector<uint64_t>{2}));
}

TEST(DdsQos, LateJoinerDepthSelectsHowMuchHistoryIsReplayed) {
  QosProfile q = QosProfile::stream();
  q.late_joiner_depth = 3;
  EXPECT_EQ(late_joiner_ticks(q), (std::vector<uint64_t>{0, 1, 2}));
}

TEST(DdsQos, VolatileLateJoinerGetsNothing) {
  QosProfile q = QosProfile::stream();
  q.durability = Durability::volatile_;
  EXPECT_TRUE(late_joiner_ticks(q, std::chrono::milliseconds(300)).empty());
}

TEST(DdsQos, StateProfileLateJoinerGetsOnlyTheLatest) {
  Participant pub(test_domain());
  const std::string topic = unique_topic("NodeHealth");
  Writer<msg::NodeHealth> w(pub, QosProfile::state(), topic);
  msg::NodeHealth h{};
  msg::set_text(h.node, "dynamics");
  h.state = msg::NodeState::inactive;
  ASSERT_TRUE(w.write(h));
  h.state = msg::NodeState::active;
  ASSERT_TRUE(w.write(h));
  Participant sub(test_domain());
  Reader<msg::NodeHealth> r(sub, QosProfile::state(), topic);
  msg::NodeHealth got{};
  ASSERT_TRUE(take_within(sub, r, got));
  EXPECT_EQ(got.state, msg::NodeState::active);
  EXPECT_EQ(msg::get_text(got.node), "dynamics");
  EXPECT_FALSE(r.take(got));
}

TEST(DdsQos, BestEffortWriterDoesNotMatchReliableReader) {
  Participant pub(test_domain());
  Participant sub(test_domain());
  const std::string topic = unique_topic("GyroSample");
  QosProfile be = QosProfile::stream();
  be.reliability = Reliability::best_effort;
  be.durability = Durability::volatile_;
  QosProfile rel = QosProfile::stream();
  rel.durability = Durability::volatile_;
  Writer<msg::GyroSample> w(pub, be, topic);
  Reader<msg::GyroSample> r(sub, rel, topic);

  dds_requested_incompatible_qos_status_t st{};
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (std::chrono::steady_clock::now() < deadline) {
    ASSERT_EQ(dds_get_requested_incompatible_qos_status(r.handle(), &st), DDS_RETCODE_OK);
    if (st.total_count > 0) break;
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_GE(st.total_count, 1u);
  EXPECT_EQ(st.last_policy_id, static_cast<uint32_t>(DDS_RELIABILITY_QOS_POLICY_ID));
  EXPECT_EQ(w.matched(), 0u);
  EXPECT_EQ(r.matched(), 0u);
}

TEST(DdsQos, ReliableWriterMatchesBestEffortReader) {
  Participant pub(test_domain());
  Participant sub(test_domain());
  const std::string topic = unique_topic("GyroSample");
  QosProfile be = QosProfile::stream();
  be.reliability = Reliability::best_effort;
  be.durability = Durability::volatile_;
  Writer<msg::GyroSample> w(pub, QosProfile::stream(), topic);
  Reader<msg::GyroSample> r(sub, be, topic);
  EXPECT_TRUE(w.wait_matched(1, kTimeout));
  EXPECT_TRUE(r.wait_matched(1, kTimeout));
  EXPECT_EQ(r.lost(), 0u);
}

TEST(DdsQos, InvalidDepthThrowsNamingTheTopic) {
  Participant p(test_domain());
  QosProfile q = QosProfile::stream();
  q.depth = 0;
  try {
    Writer<msg::SimClock> w(p, q, "BadDepth");
    FAIL() << "expected std::system_error";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("create writer on topic BadDepth"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("DDS_RETCODE_"), std::string::npos) << e.what();
    EXPECT_EQ(&e.code().category(), &dds_category());
  }
}

// ---- several endpoints of one type in one participant -----------------------------------------

TEST(DdsEndpoints, TwoWritersAndTwoReadersOfOneTypeInOneParticipant) {
  Participant p(test_domain());
  const std::string topic = unique_topic("WheelCommand");
  Writer<msg::WheelCommand> w1(p, QosProfile::stream(), topic);
  Writer<msg::WheelCommand> w2(p, QosProfile::stream(), topic);
  Reader<msg::WheelCommand> r1(p, QosProfile::stream(), topic);
  Reader<msg::WheelCommand> r2(p, QosProfile::stream(), topic);
  ASSERT_TRUE(w1.wait_matched(2, kTimeout));
  ASSERT_TRUE(w2.wait_matched(2, kTimeout));
  msg::WheelCommand c{};
  c.tick = 1;
  ASSERT_TRUE(w1.write(c));
  c.tick = 2;
  ASSERT_TRUE(w2.write(c));
  for (Reader<msg::WheelCommand>* r : {&r1, &r2}) {
    std::set<uint64_t> ticks;
    msg::WheelCommand got{};
    while (ticks.size() < 2 && take_within(p, *r, got)) ticks.insert(got.tick);
    EXPECT_EQ(ticks, (std::set<uint64_t>{1, 2}));
  }
}

TEST(DdsEndpoints, MovedWriterKeepsWorking) {
  Participant p(test_domain());
  const std::string topic = unique_topic("SimClock");
  Writer<msg::SimClock> original(p, QosProfile::stream(), topic);
  Writer<msg::SimClock> w(std::move(original));
  Reader<msg::SimClock> r(p, QosProfile::stream(), topic);
  ASSERT_TRUE(w.wait_matched(1, kTimeout));
  msg::SimClock c{};
  c.tick = 99;
  ASSERT_TRUE(w.write(c));
  msg::SimClock got{};
  ASSERT_TRUE(take_within(p, r, got));
  EXPECT_EQ(got.tick, 99u);
}

TEST(DdsEndpoints, WriteAfterParticipantIsGoneFailsAndIsCounted) {
  auto p = std::make_unique<Participant>(test_domain());
  Writer<msg::SimClock> w(*p, QosProfile::stream(), unique_topic("SimClock"));
  Reader<msg::SimClock> r(*p, QosProfile::stream(), unique_topic("SimClock"));
  p.reset();  // deletes the writer and reader entities with it
  EXPECT_FALSE(w.write(msg::SimClock{}));
  EXPECT_EQ(w.failures(), 1u);
  EXPECT_EQ(w.written(), 0u);
  EXPECT_LT(w.last_error(), 0);
  msg::SimClock c{};
  EXPECT_FALSE(r.take(c));
  EXPECT_EQ(w.matched(), 0u);
}

TEST(DdsEndpoints, TakeOnEmptyReaderIsFalseAndLeavesOutUntouched) {
  Participant p(test_domain());
  Reader<msg::GyroSample> r(p, QosProfile::stream(), unique_topic("GyroSample"));
  msg::GyroSample g{};
  g.tick = 1234;
  EXPECT_FALSE(r.take(g));
  EXPECT_FALSE(r.read_latest(g));
  EXPECT_EQ(g.tick, 1234u);
  EXPECT_EQ(r.taken(), 0u);
}

TEST(DdsEndpoints, ReadLatestDrainsAndKeepsTheLast) {
  Participant p(test_domain());
  const std::string topic = unique_topic("TruthState");
  Writer<msg::TruthState> w(p, QosProfile::stream(), topic);
  Reader<msg::TruthState> r(p, QosProfile::stream(), topic);
  ASSERT_TRUE(w.wait_matched(1, kTimeout));
  for (uint64_t k = 1; k <= 5; ++k) {
    msg::TruthState s{};
    s.tick = k;
    ASSERT_TRUE(w.write(s));
  }
  // Wait for the last one to be there, then drain.
  msg::TruthState s{};
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  uint64_t last = 0;
  while (last < 5 && std::chrono::steady_clock::now() < deadline) {
    if (r.read_latest(s)) last = s.tick;
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(last, 5u);
  EXPECT_EQ(r.taken(), 5u);
  EXPECT_FALSE(r.read_latest(s));
}

TEST(DdsEndpoints, DisposeNotificationIsSkipped) {
  Participant p(test_domain());
  const std::string topic = unique_topic("WheelTelemetry");
  auto w1 = std::make_unique<Writer<msg::WheelTelemetry>>(p, QosProfile::stream(), topic);
  Reader<msg::WheelTelemetry> r(p, QosProfile::stream(), topic);
  ASSERT_TRUE(w1->wait_matched(1, kTimeout));
  msg::WheelTelemetry t{};
  t.wheel = 2;
  ASSERT_TRUE(w1->write(t));
  msg::WheelTelemetry got{};
  ASSERT_TRUE(take_within(p, r, got));

  // Deleting the writer disposes and unregisters wheel 2: the reader holds an invalid sample.
  w1.reset();
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (r.matched() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(1ms);
  void* loan[1] = {nullptr};
  dds_sample_info_t info{};
  ASSERT_EQ(dds_read(r.handle(), loan, &info, 1, 1), 1);
  EXPECT_FALSE(info.valid_data);
  (void)dds_return_loan(r.handle(), loan, 1);

  EXPECT_FALSE(r.take(got));  // only the notification: skipped, nothing with data
  Writer<msg::WheelTelemetry> w2(p, QosProfile::stream(), topic);
  ASSERT_TRUE(w2.wait_matched(1, kTimeout));
  t.wheel = 4;
  t.tick = 8;
  ASSERT_TRUE(w2.write(t));
  ASSERT_TRUE(take_within(p, r, got));
  EXPECT_EQ(got.wheel, 4u);
  EXPECT_EQ(got.tick, 8u);
  EXPECT_EQ(r.taken(), 2u);
}

// ---- waitset and guard condition --------------------------------------------------------------

TEST(DdsWaitSet, TimesOutWithoutData) {
  Participant p(test_domain());
  Reader<msg::SimClock> r(p, QosProfile::stream(), unique_topic("SimClock"));
  WaitSet ws(p);
  ws.attach(r);
  EXPECT_EQ(ws.wait(20ms), 0);
}

TEST(DdsWaitSet, WakesOnDataAndReportsTheReader) {
  Participant pub(test_domain());
  Participant sub(test_domain());
  const std::string topic = unique_topic("GyroSample");
  Writer<msg::GyroSample> w(pub, QosProfile::stream(), topic);
  Reader<msg::GyroSample> r(sub, QosProfile::stream(), topic);
  Reader<msg::GyroSample> other(sub, QosProfile::stream(), unique_topic("Other"));
  WaitSet ws(sub);
  ws.attach(r);
  ws.attach(other);
  ASSERT_TRUE(w.wait_matched(1, kTimeout));
  std::thread t([&] {
    std::this_thread::sleep_for(20ms);
    (void)w.write(msg::GyroSample{});
  });
  dds_attach_t triggered[4] = {};
  const int n = ws.wait(triggered, 5s);
  t.join();
  ASSERT_EQ(n, 1);
  EXPECT_EQ(triggered[0], static_cast<dds_attach_t>(r.handle()));
  msg::GyroSample g{};
  EXPECT_TRUE(r.take(g));
  EXPECT_EQ(ws.wait(10ms), 0);  // drained: the read condition is no longer triggered
}

TEST(DdsWaitSet, GuardConditionWakesItUntilReset) {
  Participant p(test_domain());
  GuardCondition g(p);
  WaitSet ws(p);
  ws.attach(g);
  EXPECT_EQ(ws.wait(10ms), 0);
  std::thread t([&] {
    std::this_thread::sleep_for(20ms);
    g.trigger();
  });
  dds_attach_t triggered[2] = {};
  const int n = ws.wait(triggered, 5s);
  t.join();
  ASSERT_EQ(n, 1);
  EXPECT_EQ(triggered[0], static_cast<dds_attach_t>(g.handle()));
  EXPECT_EQ(ws.wait(10ms), 1);  // level-triggered
  g.reset();
  EXPECT_EQ(ws.wait(10ms), 0);
  g.trigger();
  EXPECT_TRUE(g.take_triggered());
  EXPECT_FALSE(g.take_triggered());
  EXPECT_EQ(ws.wait(10ms), 0);
}

// ---- participant and configuration ------------------------------------------------------------

TEST(DdsParticipant, InvalidDomainThrowsNamingDomainAndRetcode) {
  try {
    Participant p(500);
    FAIL() << "expected std::system_error";
  } catch (const std::system_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("domain 500"), std::string::npos) << what;
    EXPECT_NE(what.find("DDS_RETCODE_"), std::string::npos) << what;
    EXPECT_LT(e.code().value(), 0);
    EXPECT_EQ(&e.code().category(), &dds_category());
  }
}

TEST(DdsErrors, RetcodeNamesAndCategoryText) {
  EXPECT_STREQ(retcode_name(DDS_RETCODE_OK), "DDS_RETCODE_OK");
  EXPECT_STREQ(retcode_name(DDS_RETCODE_TIMEOUT), "DDS_RETCODE_TIMEOUT");
  EXPECT_STREQ(retcode_name(DDS_RETCODE_NOT_ALLOWED_BY_SECURITY),
               "DDS_RETCODE_NOT_ALLOWED_BY_SECURITY");
  EXPECT_STREQ(retcode_name(-1000), "DDS_RETCODE_UNKNOWN");
  EXPECT_STREQ(retcode_name(7), "DDS_RETCODE_UNKNOWN");
  EXPECT_EQ(
      dds_category().message(DDS_RETCODE_BAD_PARAMETER),
      std::string("DDS_RETCODE_BAD_PARAMETER (") + dds_strretcode(DDS_RETCODE_BAD_PARAMETER) + ")");
  EXPECT_EQ(check(5, "anything"), 5);
  EXPECT_THROW((void)check(DDS_RETCODE_ERROR, "anything"), std::system_error);
}

TEST(DdsParticipant, MovedParticipantKeepsItsHandle) {
  Participant a(test_domain());
  const dds_entity_t h = a.handle();
  Participant b(std::move(a));
  EXPECT_EQ(b.handle(), h);
  EXPECT_EQ(b.domain_id(), test_domain());
  EXPECT_GT(dds_get_parent(b.handle()), 0);  // still alive: its domain
}

TEST(DdsParticipant, LoopbackDomainIsSharedAndDeletedWithTheLastParticipant) {
  ::unsetenv("CYCLONEDDS_URI");
  const uint32_t d = test_domain();
  {
    Participant a(d);
    Participant b(d);
    // The domain exists, created explicitly by this process: creating it again is refused.
    const dds_entity_t again = dds_create_domain(d, kLoopbackConfig);
    EXPECT_EQ(again, DDS_RETCODE_PRECONDITION_NOT_MET);
    if (again > 0) (void)dds_delete(again);
  }
  // Both participants gone: the domain went with them and can be created afresh.
  const dds_entity_t fresh = dds_create_domain(d, kLoopbackConfig);
  EXPECT_GT(fresh, 0);
  if (fresh > 0) (void)dds_delete(fresh);
}

/// A child process publishes ten SimClock samples; this process must receive them over the
/// network (loopback), proving the configuration in use carries traffic between processes.
void expect_traffic_between_processes(const std::string& topic) {
  const uint32_t d = test_domain();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int rc = 1;
    try {
      Participant p(d);
      Writer<msg::SimClock> w(p, QosProfile::stream(), topic);
      if (w.wait_matched(1, kTimeout)) {
        rc = 0;
        for (uint64_t k = 0; k < 10; ++k) {
          msg::SimClock c{};
          c.tick = k;
          if (!w.write(c)) rc = 2;
        }
        // Stay until the reader has gone (it leaves after taking everything).
        const auto deadline = std::chrono::steady_clock::now() + kTimeout;
        while (w.matched() > 0 && std::chrono::steady_clock::now() < deadline)
          std::this_thread::sleep_for(5ms);
      }
    } catch (...) {
      rc = 3;
    }
    std::_Exit(rc);
  }
  {
    Participant p(d);
    Reader<msg::SimClock> r(p, QosProfile::stream(), topic);
    msg::SimClock c{};
    for (uint64_t k = 0; k < 10; ++k) {
      ASSERT_TRUE(take_within(p, r, c)) << "sample " << k;
      EXPECT_EQ(c.tick, k);
    }
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(DdsParticipant, LoopbackConfigCarriesTrafficBetweenProcesses) {
  ::unsetenv("CYCLONEDDS_URI");
  expect_traffic_between_processes(unique_topic("SimClock"));
}

TEST(DdsParticipant, ShippedLoopbackXmlCarriesTrafficBetweenProcesses) {
  const std::string uri = std::string("file://") + HIL_SOURCE_DIR + "/config/dds/loopback.xml";
  ASSERT_EQ(::setenv("CYCLONEDDS_URI", uri.c_str(), 1), 0);
  expect_traffic_between_processes(unique_topic("SimClock"));
  ::unsetenv("CYCLONEDDS_URI");
}

TEST(DdsParticipant, BadConfigurationThrows) {
  ASSERT_EQ(
      ::setenv("CYCLONEDDS_URI", "<CycloneDDS><Domain><NoSuchElement/></Domain></CycloneDDS>", 1),
      0);
  EXPECT_THROW(Participant p(test_domain()), std::system_error);
  ::unsetenv("CYCLONEDDS_URI");
}

// ---- sequence numbers: samples lost between a writer and a reader -----------------------------

TEST(DdsSequence, EverySampleOfTwoWritersArrivesInSequence) {
  Participant p(test_domain());
  const std::string topic = unique_topic("WheelCommand");
  Writer<msg::WheelCommand> w1(p, QosProfile::stream(), topic);
  Writer<msg::WheelCommand> w2(p, QosProfile::stream(), topic);
  Reader<msg::WheelCommand> r(p, QosProfile::stream(), topic);
  ASSERT_TRUE(w1.wait_matched(1, kTimeout));
  ASSERT_TRUE(w2.wait_matched(1, kTimeout));
  msg::WheelCommand c{};
  for (uint64_t k = 1; k <= 10; ++k) {
    c.tick = k;
    ASSERT_TRUE(w1.write(c));
    ASSERT_TRUE(w2.write(c));
  }
  msg::WheelCommand got{};
  std::set<uint64_t> writers;
  while (r.taken() < 20 && take_within(p, r, got)) {
    EXPECT_EQ(r.last_meta().seq, got.tick);  // each writer's n-th write carries seq n
    writers.insert(r.last_meta().writer);
  }
  EXPECT_EQ(r.taken(), 20u);
  EXPECT_EQ(writers.size(), 2u);
  EXPECT_EQ(r.sequence().missing(), 0u);
  EXPECT_EQ(r.sequence().before_first(), 0u);
  EXPECT_EQ(r.sequence().out_of_order(), 0u);
}

// A keep-last 1 reader that does not take in time loses samples to its own history: the gap in
// the writer's sequence shows it (what a recorder falling behind would lose).
TEST(DdsSequence, SamplesOverwrittenInTheReadersHistoryAreMissing) {
  Participant p(test_domain());
  const std::string topic = unique_topic("NodeHealth");
  Writer<msg::NodeHealth> w(p, QosProfile::state(), topic);
  Reader<msg::NodeHealth> r(p, QosProfile::state(), topic);
  ASSERT_TRUE(w.wait_matched(1, kTimeout));
  msg::NodeHealth h{};
  h.t_ns = 1;
  ASSERT_TRUE(w.write(h));
  msg::NodeHealth got{};
  ASSERT_TRUE(take_within(p, r, got));
  EXPECT_EQ(r.last_meta().seq, 1u);
  for (int k = 2; k <= 5; ++k) {
    h.t_ns = k;
    ASSERT_TRUE(w.write(h));
  }
  std::this_thread::sleep_for(200ms);  // let them overwrite each other in the reader's history
  while (got.t_ns < 5 && take_within(p, r, got)) {
  }
  EXPECT_EQ(got.t_ns, 5);
  EXPECT_EQ(r.last_meta().seq, 5u);
  EXPECT_GE(r.sequence().missing(), 1u);
  EXPECT_EQ(r.taken() + r.sequence().missing(), 5u);  // every write was taken or counted missing
}

TEST(DdsSequence, CheckCountsGapsLateJoinsReordersAndOverflow) {
  SequenceCheck s;
  s.on_sample(7, 3);  // joined late: 1 and 2 were written before
  s.on_sample(7, 4);
  s.on_sample(7, 7);  // 5 and 6 not (yet) seen
  EXPECT_EQ(s.missing(), 2u);
  s.on_sample(7, 6);  // older than the newest: fills its gap (keyed topics arrive so)
  s.on_sample(7, 6);  // twice
  s.on_sample(9, 1);  // a second writer
  s.on_sample(9, 2);
  EXPECT_EQ(s.before_first(), 2u);
  EXPECT_EQ(s.missing(), 1u);
  EXPECT_EQ(s.out_of_order(), 1u);
  EXPECT_EQ(s.duplicates(), 1u);
  EXPECT_EQ(s.writers(), 2u);
  // Per writer: which one the missing sample is of.
  EXPECT_EQ(s.writer(0), 7u);
  EXPECT_EQ(s.missing_of(0), 1u);
  EXPECT_EQ(s.writer(1), 9u);
  EXPECT_EQ(s.missing_of(1), 0u);
  SequenceCheck full;
  for (uint64_t w = 1; w <= SequenceCheck::kWriters + 3; ++w) full.on_sample(w, 1);
  EXPECT_EQ(full.writers(), SequenceCheck::kWriters);
  EXPECT_EQ(full.untracked(), 3u);
}

// Gaps are counted whether they stay in the window or leave it, and a sample older than the
// window that still comes is taken back out of the count.
TEST(DdsSequence, GapsInAndBeyondTheWindow) {
  SequenceCheck s;
  s.on_sample(1, 1);
  s.on_sample(1, 10);    // 2..9 open
  EXPECT_EQ(s.missing(), 8u);
  s.on_sample(1, 200);   // 2..9 and 11..199 missing: 8 + 189
  EXPECT_EQ(s.missing(), 197u);
  s.on_sample(1, 264);   // 201..263 open, and the window moved by exactly 64
  EXPECT_EQ(s.missing(), 197u + 63u);
  for (uint32_t q = 201; q < 264; ++q) s.on_sample(1, q);  // every one comes after all
  EXPECT_EQ(s.missing(), 197u);
  s.on_sample(1, 5);     // long after: counted missing before, not now
  EXPECT_EQ(s.missing(), 196u);
  s.on_sample(2, 1);     // another writer, 3 missing of it, apart from the first's 196
  s.on_sample(2, 5);
  s.on_sample(2, 100);   // 2..4 left the window unfilled, 6..99 beyond it
  EXPECT_EQ(s.missing_of(0), 196u);
  EXPECT_EQ(s.missing_of(1), 3u + 94u);
  EXPECT_EQ(s.missing(), 196u + 97u);
  EXPECT_EQ(s.duplicates(), 0u);
  // Two instances of one writer taken in instance order: every sample arrives, out of order.
  SequenceCheck keyed;
  for (uint32_t q = 1; q <= 40; q += 2) keyed.on_sample(3, q);  // instance x: odd writes
  for (uint32_t q = 2; q <= 40; q += 2) keyed.on_sample(3, q);  // instance y: even writes
  EXPECT_EQ(keyed.missing(), 0u);
  EXPECT_EQ(keyed.out_of_order(), 19u);  // 2, 4, ..., 38 (40 is the newest when it comes)
}

}  // namespace
}  // namespace hil::dds
