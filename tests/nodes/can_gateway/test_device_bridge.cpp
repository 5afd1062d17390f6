// The gateway's side of the device protocol: PDO layouts read from EDS files, device profiles
// checked at load time, and command / telemetry frames exchanged with a real canopen::Node
// built from the same EDS (so the mapping from configuration is what the device decodes).
#include <gtest/gtest.h>

#include "bus/canopen/eds.hpp"
#include "bus/canopen/node.hpp"
#include "nodes/can_gateway/device_bridge.hpp"
#include "nodes/common/yaml_reader.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hil;
namespace co = hil::canopen;

namespace {

const std::filesystem::path kDevices = HIL_DEVICES_DIR;

config::GatewayDevice wheel_device(const std::filesystem::path& profile, uint8_t node) {
  config::GatewayDevice d;
  d.kind = config::DeviceKind::reaction_wheel;
  d.wheel = "rw_x";
  d.wheel_index = 0;
  d.node_id = node;
  d.profile_file = profile;
  d.profile = config::load_device_profile(profile, d.kind, node, 1);
  return d;
}

// The device side: copies the torque command into "applied torque" and reports a fixed speed.
class EchoWheel : public co::NodeApplication {
 public:
  explicit EchoWheel(co::ObjectDictionary*& od) : od_(od) {}
  void on_sync(uint8_t, int64_t) noexcept override {
    (void)od_->set<int32_t>(0x2101, 0, od_->get<int32_t>(0x2001, 0).value_or(-1));
    (void)od_->set<int32_t>(0x2100, 0, 12345);
  }

 private:
  co::ObjectDictionary*& od_;
};

std::vector<can_frame> drain(co::Node& n) {
  std::vector<can_frame> v;
  can_frame f{};
  while (n.tx().pop(f)) v.push_back(f);
  return v;
}

can_frame nmt_start(uint8_t node) {
  can_frame f = co::make_frame(0x000, 2);
  f.data[0] = 0x01;
  f.data[1] = node;
  return f;
}

}  // namespace

TEST(PdoLayout, ReactionWheelEdsGivesTheDocumentedFrames) {
  const auto eds = co::parse_eds(kDevices / "reaction_wheel.eds");
  const auto layouts = co::pdo_layouts_from_eds(eds, 0x11);
  ASSERT_EQ(layouts.size(), 4u);
  const auto& r1 = layouts[0];
  EXPECT_EQ(r1.direction, co::PdoDirection::receive);
  EXPECT_EQ(r1.cob_id, 0x211u);
  EXPECT_TRUE(r1.valid);
  EXPECT_EQ(r1.transmission, 1);
  EXPECT_EQ(r1.dlc, 8);
  ASSERT_EQ(r1.entries.size(), 2u);
  EXPECT_EQ(r1.entries[0].index, 0x2001);
  EXPECT_EQ(r1.entries[0].bytes, 4);
  EXPECT_TRUE(r1.entries[1].dummy);
  EXPECT_EQ(r1.entries[1].byte_offset, 4);
  EXPECT_FALSE(layouts[1].valid) << "RPDO2 is not valid by default";
  EXPECT_EQ(layouts[2].direction, co::PdoDirection::transmit);
  EXPECT_EQ(layouts[2].cob_id, 0x191u);
  ASSERT_NE(layouts[2].find(0x2101, 0), nullptr);
  EXPECT_EQ(layouts[2].find(0x2101, 0)->byte_offset, 4);
  EXPECT_EQ(layouts[3].cob_id, 0x291u);
  EXPECT_EQ(layouts[3].transmission, 0xFE);
}

TEST(PdoLayout, EncodeSaturatesAndRoundsDecodeReadsBack) {
  co::PdoEntry e;
  e.type = co::DataType::integer16;
  e.bytes = 2;
  e.byte_offset = 1;
  can_frame f = co::make_frame(0x201, 3);
  EXPECT_TRUE(co::encode_entry(e, -2.6, std::span<uint8_t, 8>(f.data, 8)));
  EXPECT_EQ(f.data[1], 0xFD);
  EXPECT_EQ(f.data[2], 0xFF);
  EXPECT_EQ(*co::decode_entry(e, f), -3.0);
  EXPECT_FALSE(co::encode_entry(e, 40000.0, std::span<uint8_t, 8>(f.data, 8)));
  EXPECT_EQ(*co::decode_entry(e, f), 32767.0);
  f.can_dlc = 2;
  EXPECT_FALSE(co::decode_entry(e, f).has_value()) << "frame shorter than the entry";
}

TEST(DeviceProfile, StandardProfilesLoad) {
  EXPECT_NO_THROW((void)config::load_device_profile(kDevices / "reaction_wheel.yaml",
                                                    config::DeviceKind::reaction_wheel, 1, 1));
  EXPECT_NO_THROW((void)config::load_device_profile(kDevices / "thruster_valve.yaml",
                                                    config::DeviceKind::thruster_valve, 2, 8));
  EXPECT_NO_THROW((void)config::load_device_profile(kDevices / "examples/cia402_style_wheel.yaml",
                                                    config::DeviceKind::reaction_wheel, 3, 1));
}

TEST(DeviceProfile, MistakesAreNamedWithFileLineAndKey) {
  test::TempDir dir;
  std::filesystem::copy_file(kDevices / "reaction_wheel.eds", dir.path() / "rw.eds");
  const std::string head = "eds: rw.eds\nidentity: {vendor_id: 0, product_code: 1}\n";
  struct Case {
    std::string body, expect;
  };
  const Case cases[] = {
      {"commands:\n  torque_Nm: {index: 0x2002, sub: 0, scale: 1.0e-6}\ntelemetry: {}\n",
       "object 0x2002sub0 is not carried by any valid RPDO of rw.eds"},
      {"commands:\n  thrust: {index: 0x2001, sub: 0}\ntelemetry: {}\n", "unknown field 'thrust'"},
      {"commands: {}\ntelemetry:\n  speed_rad_s: {index: 0x2100, sub: 0, sub_first: 1}\n",
       "exactly one of 'sub' or 'sub_first'"},
      {"commands: {}\ntelemetry: {}\nconfigure:\n  - {index: 0x2100, sub: 0, value: 1}\n", "read-only"},
      {"commands: {}\ntelemetry: {}\nconfigure:\n  - {index: 0x2999, value: 1}\n", "is not in rw.eds"},
      {"commands: {}\ntelemetry: {}\nheartbeat_consumer: 5\n", "heartbeat_consumer"},
  };
  for (const auto& c : cases) {
    const auto p = dir.write("p.yaml", head + c.body);
    try {
      (void)config::load_device_profile(p, config::DeviceKind::reaction_wheel, 1, 1);
      ADD_FAILURE() << "accepted: " << c.body;
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("p.yaml:"), std::string::npos) << e.what();
    }
  }
  const auto bad_eds = dir.write("q.yaml", "eds: missing.eds\nidentity: {vendor_id: 0, product_code: 1}\n"
                                           "commands: {}\ntelemetry: {}\n");
  EXPECT_THROW((void)config::load_device_profile(bad_eds, config::DeviceKind::reaction_wheel, 1, 1),
               config::ConfigError);
}

TEST(DeviceBridge, WheelCommandAndTelemetryRoundTripThroughANodeFromTheEds) {
  const auto d = wheel_device(kDevices / "reaction_wheel.yaml", 0x11);
  can_gateway::DeviceBridge bridge(d);
  co::ObjectDictionary* od = nullptr;
  EchoWheel app(od);
  co::NodeConfig nc;
  nc.node_id = 0x11;
  co::Node node(co::load_object_dictionary(d.profile.eds_file, 0x11), nc, &app);
  od = &node.od();
  node.boot(0);
  (void)drain(node);
  ASSERT_EQ(node.on_frame(nmt_start(0x11), 1), co::RxResult::handled);
  (void)drain(node);

  can_gateway::ChannelCommands cmd{};
  cmd.torque_Nm[0] = -0.0123456;
  const auto& frames = bridge.encode_commands(cmd);
  ASSERT_EQ(frames.size(), 1u) << "only RPDO1 carries a bound command";
  EXPECT_EQ(frames[0].can_id, 0x211u);
  EXPECT_EQ(frames[0].can_dlc, 8);
  for (const auto& f : frames) EXPECT_EQ(node.on_frame(f, 2), co::RxResult::handled);
  EXPECT_FALSE(bridge.tick_complete());
  EXPECT_EQ(bridge.sets(), 0u);
  (void)node.on_frame(co::make_frame(0x080, 0), 3);
  int tpdos = 0;
  for (const auto& f : drain(node)) {
    if (bridge.owns(f.can_id & CAN_SFF_MASK)) {
      EXPECT_TRUE(bridge.on_tpdo(f));
      ++tpdos;
    }
  }
  EXPECT_GE(tpdos, 1);
  EXPECT_TRUE(bridge.tick_complete());
  using TF = can_gateway::TelemetryField;
  EXPECT_DOUBLE_EQ(bridge.telemetry().get(TF::torque_Nm, 0), -12346 * 1e-6) << "1e-6 N m, rounded";
  EXPECT_DOUBLE_EQ(bridge.telemetry().get(TF::speed_rad_s, 0), 12.345);
  // A frame shorter than its mapping changes nothing.
  can_frame short_tpdo = co::make_frame(0x191, 4);
  EXPECT_FALSE(bridge.on_tpdo(short_tpdo));
  EXPECT_DOUBLE_EQ(bridge.telemetry().get(TF::speed_rad_s, 0), 12.345);
}

TEST(DeviceBridge, AnotherDevicesProfileChangesTheFramesNotTheCode) {
  const auto d = wheel_device(kDevices / "examples/cia402_style_wheel.yaml", 0x22);
  can_gateway::DeviceBridge bridge(d);
  can_gateway::ChannelCommands cmd{};
  cmd.torque_Nm[0] = 0.05;  // half the 0.1 N m rated torque = 500 per mille
  const auto& frames = bridge.encode_commands(cmd);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].can_id, 0x222u);
  ASSERT_EQ(frames[0].can_dlc, 2);
  EXPECT_EQ(frames[0].data[0], 0xF4);
  EXPECT_EQ(frames[0].data[1], 0x01);
  cmd.torque_Nm[0] = 10.0;  // beyond INTEGER16 per mille: saturates, counted
  (void)bridge.encode_commands(cmd);
  EXPECT_EQ(bridge.saturated(), 1u);
  can_frame t = co::make_frame(0x1A2, 6);
  t.data[0] = 0x39;  // 12345 = 0x3039 [1e-3 rad/s]
  t.data[1] = 0x30;
  t.data[4] = 0x0C;  // -500 per mille = 0xFE0C
  t.data[5] = 0xFE;
  ASSERT_TRUE(bridge.on_tpdo(t));
  EXPECT_TRUE(bridge.tick_complete());
  using TF = can_gateway::TelemetryField;
  EXPECT_DOUBLE_EQ(bridge.telemetry().get(TF::speed_rad_s, 0), 12.345);
  EXPECT_NEAR(bridge.telemetry().get(TF::torque_Nm, 0), -0.05, 1e-15);
}

TEST(DeviceBridge, ValveBankSpreadsChannelsOverItsRpdos) {
  config::GatewayDevice d;
  d.kind = config::DeviceKind::thruster_valve;
  d.thrusters = {"a", "b", "c", "d", "e", "f"};
  d.thruster_indices = {0, 1, 2, 3, 4, 5};
  d.node_id = 0x30;
  d.profile = config::load_device_profile(kDevices / "thruster_valve.yaml", d.kind, d.node_id, 6);
  can_gateway::DeviceBridge bridge(d);
  can_gateway::ChannelCommands cmd{};
  for (std::size_t v = 0; v < 6; ++v) cmd.on_time_s[v] = 0.001 * static_cast<double>(v + 1);
  const auto& frames = bridge.encode_commands(cmd);
  ASSERT_EQ(frames.size(), 3u) << "valves 1-2, 3-4, 5-6";
  EXPECT_EQ(frames[0].can_id, 0x230u);
  EXPECT_EQ(frames[1].can_id, 0x330u);
  EXPECT_EQ(frames[2].can_id, 0x430u);
  // Valve 6 (frame 3, bytes 4-7) = 6000 us.
  EXPECT_EQ(frames[2].data[4] | frames[2].data[5] << 8, 6000);
  EXPECT_EQ(bridge.tpdo_ids().size(), 3u);

  // Telemetry: three synchronous TPDOs per SYNC. The first SYNC's set loses its third frame:
  // the next SYNC's first frame gives it up, and the second set completes as set 1.
  auto tpdo = [](uint32_t id) { return co::make_frame(id, 8); };
  EXPECT_TRUE(bridge.on_tpdo(tpdo(0x1B0)));
  EXPECT_TRUE(bridge.on_tpdo(tpdo(0x2B0)));
  EXPECT_FALSE(bridge.tick_complete());
  EXPECT_TRUE(bridge.on_tpdo(tpdo(0x1B0)));
  EXPECT_EQ(bridge.incomplete_sets(), 1u);
  EXPECT_EQ(bridge.sets(), 1u);
  EXPECT_TRUE(bridge.on_tpdo(tpdo(0x2B0)));
  EXPECT_TRUE(bridge.on_tpdo(tpdo(0x3B0)));
  EXPECT_TRUE(bridge.tick_complete());
  bridge.next_set();
  EXPECT_EQ(bridge.sets(), 2u);
  EXPECT_FALSE(bridge.tick_complete());
}
