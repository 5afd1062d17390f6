// EDS (CiA 306): the three device files parse, build dictionaries a Node accepts, and match
// what they document; every parse error names file, line and section; the OD-vs-EDS check.
#include <gtest/gtest.h>

#include "bus/canopen/eds.hpp"
#include "bus/canopen/node.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hil::canopen;
using hil::test::source_path;

namespace {

/// A small valid EDS; tests break one line of it.
const char* kMinimal = R"(; minimal device
[FileInfo]
FileName=min.eds
EDSVersion=4.0

[DeviceInfo]
VendorName=Test
VendorNumber=0x1234
ProductNumber=7
RevisionNumber=0x00010000
BaudRate_1000=1
Granularity=8
NrOfRXPDO=0
NrOfTXPDO=0

[MandatoryObjects]
SupportedObjects=3
1=0x1000
2=0x1001
3=0x1018

[ManufacturerObjects]
SupportedObjects=1
1=0x2000

[1000]
ParameterName=Device type
DataType=0x0007
AccessType=ro
DefaultValue=0x00010000

[1001]
ParameterName=Error register
ObjectType=0x7
DataType=0x0005
AccessType=ro
DefaultValue=0
PDOMapping=1

[1018]
ParameterName=Identity object
ObjectType=0x9
SubNumber=2

[1018sub0]
ParameterName=Highest sub-index supported
DataType=0x0005
AccessType=const
DefaultValue=1

[1018sub1]
ParameterName=Vendor-ID
DataType=0x0007
AccessType=ro
DefaultValue=$NODEID+0x100

[2000]
ParameterName=Value
DataType=0x0004
AccessType=rw
DefaultValue=-5
LowLimit=-10
HighLimit=10
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

/// Parses `text` and returns the EdsError (fails when it parses).
EdsError parse_error(const std::string& text, uint8_t node_id = 1, bool build = false) {
  try {
    const Eds e = parse_eds_text(text, "bad.eds");
    if (build) (void)build_object_dictionary(e, node_id);
  } catch (const EdsError& e) {
    return e;
  }
  ADD_FAILURE() << "no EdsError";
  return EdsError("", 0, "", "");
}

}  // namespace

TEST(Eds, MinimalParsesAndResolvesNodeId) {
  const Eds eds = parse_eds_text(kMinimal, "min.eds");
  EXPECT_EQ(eds.device_info.vendor_number, 0x1234u);
  EXPECT_EQ(eds.device_info.baud_rates_kbit, (std::vector<unsigned>{1000}));
  ASSERT_EQ(eds.objects.size(), 4u);
  const ObjectDictionary od = build_object_dictionary(eds, 0x22);
  EXPECT_EQ(od.get<uint32_t>(0x1018, 1), 0x122u);
  EXPECT_EQ(od.get<int32_t>(0x2000, 0), -5);
  EXPECT_EQ(od.find(0x2000, 0)->low_limit(), -10.0);
  EXPECT_EQ(od.find(0x1001, 0)->pdo_mappable(), true);
  EXPECT_EQ(od.find(0x1018, 0)->access(), Access::constant);
}

TEST(Eds, Integers) {
  int64_t v = 0;
  ASSERT_TRUE(parse_eds_integer("0x1A", 1, v));
  EXPECT_EQ(v, 26);
  ASSERT_TRUE(parse_eds_integer("-5", 1, v));
  EXPECT_EQ(v, -5);
  ASSERT_TRUE(parse_eds_integer("017", 1, v));  // octal
  EXPECT_EQ(v, 15);
  ASSERT_TRUE(parse_eds_integer("$NODEID+0x180", 0x11, v));
  EXPECT_EQ(v, 0x191);
  ASSERT_TRUE(parse_eds_integer(" 0x600 + $nodeid ", 0x7F, v));
  EXPECT_EQ(v, 0x67F);
  ASSERT_TRUE(parse_eds_integer("0", 1, v));
  EXPECT_EQ(v, 0);
  EXPECT_FALSE(parse_eds_integer("0x", 1, v));
  EXPECT_FALSE(parse_eds_integer("08", 1, v));
  EXPECT_FALSE(parse_eds_integer("12abc", 1, v));
  EXPECT_FALSE(parse_eds_integer("", 1, v));
  EXPECT_FALSE(parse_eds_integer("$NODE+1", 1, v));
}

// --- The three device files ----------------------------------------------------------------

struct DeviceFile {
  const char* file;
  uint32_t device_type;
  uint32_t product;
  unsigned rpdos;
  unsigned tpdos;
};

class DeviceEds : public ::testing::TestWithParam<DeviceFile> {};

TEST_P(DeviceEds, ParsesBuildsAndBootsAsANode) {
  const DeviceFile& d = GetParam();
  const Eds eds = parse_eds(source_path(std::string("config/devices/") + d.file));
  EXPECT_EQ(eds.file_info.at("FileName"), d.file);
  EXPECT_EQ(eds.file_info.at("EDSVersion"), "4.0");
  EXPECT_EQ(eds.device_info.product_number, d.product);
  EXPECT_EQ(eds.device_info.nr_rx_pdo, d.rpdos);
  EXPECT_EQ(eds.device_info.nr_tx_pdo, d.tpdos);
  EXPECT_EQ(eds.device_info.granularity, 8u);
  EXPECT_FALSE(eds.device_info.baud_rates_kbit.empty());
  EXPECT_FALSE(eds.comments.empty());
  EXPECT_EQ(eds.mandatory_objects, (std::vector<uint16_t>{0x1000, 0x1001, 0x1018}));
  EXPECT_FALSE(eds.manufacturer_objects.empty());
  const uint8_t id = 0x21;
  Node n(build_object_dictionary(eds, id), NodeConfig{id, 64});
  EXPECT_EQ(n.device_type(), d.device_type);
  EXPECT_EQ(n.identity().product_code, d.product);
  EXPECT_EQ(n.pdo().rpdo_count(), d.rpdos);
  EXPECT_EQ(n.pdo().tpdo_count(), d.tpdos);
  EXPECT_FALSE(n.device_name().empty());
  EXPECT_EQ(n.od().get<uint32_t>(0x1014, 0), 0x80u + id);
  EXPECT_EQ(n.od().get<uint32_t>(0x1200, 1), 0x600u + id);
  EXPECT_EQ(n.od().get<uint32_t>(0x1400, 1).value_or(0) & 0x7FF, 0x200u + id);
  EXPECT_EQ(n.od().get<uint32_t>(0x1800, 1), 0x180u + id);
  n.boot(0);
  const auto out = hil::canopen::test::drain(n.tx());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(hil::canopen::test::FrameIs(out[0], 0x700 + id, {0x00}));
  // Its own dictionary agrees with it, for any node id.
  EXPECT_TRUE(check_against_eds(n.od(), eds, id).empty());
}

INSTANTIATE_TEST_SUITE_P(ConfigDevices, DeviceEds,
                         ::testing::Values(DeviceFile{"reaction_wheel.eds", 0x00010000, 1, 2, 2},
                                           DeviceFile{"thruster_valve.eds", 0x00020000, 2, 4, 5},
                                           DeviceFile{"gimbal_motor.eds", 0x00030000, 3, 3, 4}),
                         [](const auto& param_info) {
                           std::string s = param_info.param.file;
                           return s.substr(0, s.find('.'));
                         });

TEST(Eds, ReactionWheelObjects) {
  const ObjectDictionary od =
      load_object_dictionary(source_path("config/devices/reaction_wheel.eds"), 0x11);
  EXPECT_EQ(od.find(0x2001, 0)->type(), DataType::integer32);
  EXPECT_TRUE(od.find(0x2001, 0)->pdo_mappable());
  EXPECT_EQ(od.find(0x2001, 0)->access(), Access::rww);
  EXPECT_EQ(od.find(0x2100, 0)->type(), DataType::integer32);
  EXPECT_EQ(od.find(0x2102, 0)->type(), DataType::integer16);
  EXPECT_EQ(od.find(0x2103, 0)->type(), DataType::integer16);
  EXPECT_EQ(od.get<int32_t>(0x2200, 0), 100000);  // 0.1 N m
  EXPECT_EQ(od.get<int32_t>(0x2201, 0), 600000);  // 600 rad/s
  EXPECT_EQ(od.get<uint8_t>(0x1600, 0), 2);
  EXPECT_EQ(od.get<uint32_t>(0x1600, 1), 0x20010020u);
  EXPECT_EQ(od.get<uint32_t>(0x1600, 2), 0x00070020u);  // reserved bytes 4-7
  EXPECT_EQ(od.get<uint32_t>(0x1A00, 1), 0x21000020u);
  EXPECT_EQ(od.get<uint32_t>(0x1A00, 2), 0x21010020u);
  EXPECT_EQ(od.get<uint8_t>(0x1400, 2), 1);
  EXPECT_EQ(od.get<uint8_t>(0x1800, 2), 1);
  EXPECT_EQ(od.get<uint32_t>(0x1401, 1), 0x80000311u);  // RPDO2 not valid by default
}

TEST(Eds, ThrusterAndGimbalObjects) {
  const ObjectDictionary tv =
      load_object_dictionary(source_path("config/devices/thruster_valve.eds"), 0x30);
  const Object* cmd = tv.find_object(0x2000);
  ASSERT_NE(cmd, nullptr);
  EXPECT_EQ(cmd->type(), ObjectType::array);
  EXPECT_EQ(tv.subs_of(*cmd).size(), 9u);
  EXPECT_EQ(tv.find(0x2000, 8)->high_limit(), 1000000.0);
  EXPECT_EQ(tv.get<uint32_t>(0x1603, 2), 0x20000820u);  // RPDO4: valves 7 and 8
  EXPECT_EQ(tv.get<uint32_t>(0x1804, 1), 0x80000000u);  // TPDO5: no COB-ID assigned
  const ObjectDictionary gm =
      load_object_dictionary(source_path("config/devices/gimbal_motor.eds"), 0x31);
  EXPECT_EQ(gm.find(0x2100, 2)->type(), DataType::integer32);
  EXPECT_EQ(gm.get<uint8_t>(0x1802, 2), 10);  // TPDO3 every 10th SYNC
  EXPECT_EQ(gm.find(0x2001, 1)->low_limit(), -3141593.0);
}

// --- Errors name file, line and section ------------------------------------------------------

TEST(EdsErrors, MissingSectionForAListedObject) {
  const std::string bad =
      replace(kMinimal, "SupportedObjects=1\n1=0x2000", "SupportedObjects=2\n1=0x2000\n2=0x2001");
  const EdsError e = parse_error(bad);
  EXPECT_EQ(e.file(), "bad.eds");
  EXPECT_EQ(e.line(), 25);
  EXPECT_EQ(e.section(), "ManufacturerObjects");
  EXPECT_NE(std::string(e.what()).find("bad.eds:25: [ManufacturerObjects] missing section [2001]"),
            std::string::npos)
      << e.what();
}

TEST(EdsErrors, MissingRequiredSection) {
  const std::string bad = replace(kMinimal, "[DeviceInfo]", "[DeviceInformation]");
  const EdsError e = parse_error(bad);
  EXPECT_EQ(e.line(), 0);
  EXPECT_NE(std::string(e.what()).find("bad.eds: [DeviceInfo] missing section"), std::string::npos)
      << e.what();
}

TEST(EdsErrors, BadNumber) {
  const EdsError e = parse_error(replace(kMinimal, "DataType=0x0004", "DataType=0x00G4"));
  EXPECT_EQ(e.line(), 59);
  EXPECT_EQ(e.section(), "2000");
  EXPECT_NE(std::string(e.what()).find("bad number '0x00G4' for DataType"), std::string::npos)
      << e.what();
  const EdsError d = parse_error(replace(kMinimal, "DefaultValue=-5", "DefaultValue=five"));
  EXPECT_EQ(d.line(), 61);
  EXPECT_NE(std::string(d.what()).find("bad.eds:61: [2000] bad number 'five' for DefaultValue"),
            std::string::npos)
      << d.what();
}

TEST(EdsErrors, UnknownDataType) {
  const EdsError e = parse_error(replace(kMinimal, "DataType=0x0004", "DataType=0x0099"));
  EXPECT_EQ(e.line(), 59);
  EXPECT_NE(std::string(e.what()).find("bad.eds:59: [2000] unknown DataType 0x0099"),
            std::string::npos)
      << e.what();
}

TEST(EdsErrors, OtherDefects) {
  struct Case {
    std::string from, to;
    int line;
    const char* text;
  };
  const Case cases[] = {
      {"AccessType=rw\nDefaultValue=-5", "AccessType=readwrite\nDefaultValue=-5", 60,
       "unknown AccessType 'readwrite'"},
      {"SubNumber=2", "SubNumber=3", 43, "SubNumber=3 but 2 sub-sections"},
      {"NrOfRXPDO=0", "NrOfRXPDO=1", 13, "NrOfRXPDO=1 but 0 RPDO"},
      {"[1018sub1]\nParameterName=Vendor-ID\n", "[1018sub1]\n", 51, "missing key ParameterName"},
      {"EDSVersion=4.0", "EDSVersion=4.0\nEDSVersion=4.1", 5, "key EDSVersion given twice"},
      {"[2000]\n", "[2000]\nnot a key value line\n", 58, "expected key=value"},
      {"PDOMapping=1", "PDOMapping=2", 38, "PDOMapping must be 0 or 1"},
      {"ObjectType=0x9", "ObjectType=0x5", 42, "unsupported ObjectType"},
      {"3=0x1018", "3=0x1008", 20, "missing section [1008]"},
      {"HighLimit=10\n",
       "HighLimit=10\n\n[2005]\nParameterName=x\nDataType=0x0005\nAccessType=ro\n", 65,
       "not listed"},
  };
  for (const auto& c : cases) {
    const EdsError e = parse_error(replace(kMinimal, c.from, c.to));
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.text), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.eds:"), std::string::npos) << e.what();
  }
}

TEST(EdsErrors, ValuesCheckedWhenBuilding) {
  const EdsError e =
      parse_error(replace(kMinimal, "DefaultValue=-5", "DefaultValue=0x1FFFFFFFF"), 1, true);
  EXPECT_EQ(e.line(), 61);
  EXPECT_EQ(e.section(), "2000");
  EXPECT_NE(std::string(e.what()).find("does not fit INTEGER32"), std::string::npos) << e.what();
  const EdsError lim =
      parse_error(replace(kMinimal, "DefaultValue=-5", "DefaultValue=11"), 1, true);
  EXPECT_NE(std::string(lim.what()).find("outside [LowLimit, HighLimit]"), std::string::npos)
      << lim.what();
}

TEST(EdsErrors, UnreadableFile) {
  try {
    (void)parse_eds("/nonexistent/dir/x.eds");
    FAIL();
  } catch (const EdsError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.eds"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(EdsErrors, FileNameAndLineFromDisk) {
  hil::test::TempDir dir;
  const auto p = dir.write("dev.eds", replace(kMinimal, "DataType=0x0004", "DataType=0x0099"));
  try {
    (void)parse_eds(p);
    FAIL();
  } catch (const EdsError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_NE(std::string(e.what()).find(p.string() + ":59:"), std::string::npos) << e.what();
  }
}

// --- OD vs EDS check -----------------------------------------------------------------------

TEST(EdsCheck, ReportsEveryKindOfDifference) {
  const Eds eds = parse_eds_text(kMinimal, "min.eds");
  ObjectDictionary od;
  od.add_var(0x1000, "Device type", DataType::unsigned32, Access::ro, 0x00020000);  // default
  od.add_var(0x1001, "Error register", DataType::unsigned8, Access::rw, 0, true);   // access
  od.add(0x1018, "Identity", ObjectType::record,
         {hil::canopen::test::spec(0, "n", DataType::unsigned8, Access::constant, 1),
          hil::canopen::test::spec(1, "vendor", DataType::unsigned16, Access::ro, 0x101)});  // type
  od.add_var(0x2000, "Value", DataType::integer32, Access::rw, -5, true, -10, 20);  // pdo, limit
  od.add_var(0x2100, "Extra", DataType::unsigned8, Access::ro);                     // not in EDS
  const auto diff = check_against_eds(od, eds, 1);
  auto has = [&](const std::string& s) {
    for (const auto& d : diff) {
      if (d.find(s) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(has("0x1000sub0: DefaultValue: EDS 00000100, dictionary 00000200")) << diff.size();
  EXPECT_TRUE(has("0x1001sub0: AccessType: EDS ro, dictionary rw"));
  EXPECT_TRUE(has("0x1018sub1: DataType: EDS UNSIGNED32, dictionary UNSIGNED16"));
  EXPECT_TRUE(has("0x2000sub0: PDOMapping"));
  EXPECT_TRUE(has("0x2000sub0: HighLimit: EDS 10, dictionary 20"));
  EXPECT_TRUE(has("0x2100: in the dictionary but not in the EDS"));
  EXPECT_EQ(diff.size(), 6u);
  ObjectDictionary empty;
  EXPECT_EQ(check_against_eds(empty, eds, 1).size(), 4u);  // every object missing
}

TEST(EdsCheck, NodeIdMattersForNodeIdDefaults) {
  const Eds eds = parse_eds_text(kMinimal, "min.eds");
  const ObjectDictionary od = build_object_dictionary(eds, 0x22);
  EXPECT_TRUE(check_against_eds(od, eds, 0x22).empty());
  const auto diff = check_against_eds(od, eds, 0x23);
  ASSERT_EQ(diff.size(), 1u);
  EXPECT_EQ(diff[0], "0x1018sub1: DefaultValue: EDS 23010000, dictionary 22010000");
}
