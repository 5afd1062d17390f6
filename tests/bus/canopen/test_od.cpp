// Object dictionary: definition checks, typed little-endian storage, the order of write checks
// and their abort codes, hooks, defaults.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "bus/canopen/object_dictionary.hpp"
#include "tests/bus/canopen/canopen_test_util.hpp"

using namespace hil::canopen;
using hil::canopen::test::spec;

namespace {

ObjectDictionary od_under_test() {
  ObjectDictionary od;
  hil::canopen::test::add_communication_objects(od, 5);
  hil::canopen::test::add_application_objects(od);
  return od;
}

}  // namespace

TEST(Od, ValuesAreLittleEndianTypedBytes) {
  ObjectDictionary od = od_under_test();
  ASSERT_EQ(od.set<int32_t>(0x2001, 0, -2), AbortCode::none);
  const SubObject* s = od.find(0x2001, 0);
  ASSERT_NE(s, nullptr);
  const std::vector<uint8_t> want = {0xFE, 0xFF, 0xFF, 0xFF};
  EXPECT_EQ(std::vector<uint8_t>(s->value().begin(), s->value().end()), want);
  EXPECT_EQ(od.get<int32_t>(0x2001, 0), -2);
  EXPECT_EQ(od.get<uint32_t>(0x2003, 0), 0x01020304u);
  EXPECT_EQ(s->default_value().size(), 4u);
  EXPECT_EQ(od.get<uint16_t>(0x2001, 0), std::nullopt);  // wrong size
  EXPECT_EQ(od.get<uint8_t>(0x3000, 0), std::nullopt);   // missing
}

TEST(Od, Real32AndBooleanRoundTrip) {
  ObjectDictionary od;
  od.add_var(0x2100, "real", DataType::real32, Access::rw, 1.5);
  od.add_var(0x2101, "flag", DataType::boolean, Access::rw, 1);
  EXPECT_EQ(od.get<float>(0x2100, 0), 1.5f);
  EXPECT_EQ(od.get<bool>(0x2101, 0), true);
  EXPECT_EQ(od.set<float>(0x2100, 0, -0.25f), AbortCode::none);
  EXPECT_EQ(od.get<float>(0x2100, 0), -0.25f);
  const uint8_t two[1] = {2};
  EXPECT_EQ(od.write(0x2101, 0, two, WriteOrigin::sdo), AbortCode::value_range);
  EXPECT_DOUBLE_EQ(decode_numeric(DataType::real32, od.find(0x2100, 0)->value()), -0.25);
}

TEST(Od, WriteChecksInOrder) {
  ObjectDictionary od = od_under_test();
  const uint8_t four[4] = {1, 0, 0, 0};
  const uint8_t two[2] = {0xC8, 0x00};  // 200
  EXPECT_EQ(od.write(0x3000, 0, four, WriteOrigin::sdo), AbortCode::no_object);
  EXPECT_EQ(od.write(0x2000, 1, four, WriteOrigin::sdo), AbortCode::no_sub);
  EXPECT_EQ(od.write(0x2003, 0, four, WriteOrigin::sdo), AbortCode::read_only);
  EXPECT_EQ(od.write(0x2006, 0, two, WriteOrigin::sdo), AbortCode::read_only);  // const
  EXPECT_EQ(od.write(0x2007, 0, two, WriteOrigin::sdo), AbortCode::length_mismatch);
  EXPECT_EQ(od.write(0x2002, 0, two, WriteOrigin::sdo), AbortCode::value_range);
  const uint8_t minus100[2] = {0x9C, 0xFF};
  EXPECT_EQ(od.write(0x2002, 0, minus100, WriteOrigin::sdo), AbortCode::none);
  EXPECT_EQ(od.get<int16_t>(0x2002, 0), -100);
  const std::vector<uint8_t> big(41, 'x');
  EXPECT_EQ(od.write(0x2004, 0, big, WriteOrigin::sdo), AbortCode::length_too_high);
  // The device itself may write its read-only measurements.
  EXPECT_EQ(od.write(0x2003, 0, four, WriteOrigin::local), AbortCode::none);
  EXPECT_EQ(od.get<uint32_t>(0x2003, 0), 1u);
}

TEST(Od, ReadChecks) {
  ObjectDictionary od = od_under_test();
  EXPECT_EQ(od.read(0x3000, 0, WriteOrigin::sdo).code, AbortCode::no_object);
  EXPECT_EQ(od.read(0x1018, 9, WriteOrigin::sdo).code, AbortCode::no_sub);
  EXPECT_EQ(od.read(0x2005, 0, WriteOrigin::sdo).code, AbortCode::write_only);
  EXPECT_EQ(od.read(0x2005, 0, WriteOrigin::local).code, AbortCode::none);
  const ReadResult r = od.read(0x2004, 0, WriteOrigin::sdo);
  EXPECT_EQ(std::string(r.data.begin(), r.data.end()), "hello world!");
}

TEST(Od, HookSeesProposedValueAndMayRefuse) {
  ObjectDictionary od = od_under_test();
  uint32_t seen = 0;
  od.set_write_hook(0x2008, [&](const WriteRequest& r) {
    seen = detail::load_le(r.data);
    return seen == 13 ? AbortCode::cannot_transfer : AbortCode::none;
  });
  const uint8_t v7[4] = {7, 0, 0, 0};
  const uint8_t v13[4] = {13, 0, 0, 0};
  EXPECT_EQ(od.write(0x2008, 0, v7, WriteOrigin::sdo), AbortCode::none);
  EXPECT_EQ(seen, 7u);
  EXPECT_EQ(od.get<uint32_t>(0x2008, 0), 7u);
  EXPECT_EQ(od.write(0x2008, 0, v13, WriteOrigin::pdo), AbortCode::cannot_transfer);
  EXPECT_EQ(od.get<uint32_t>(0x2008, 0), 7u);  // not committed
  seen = 0;
  EXPECT_EQ(od.set<uint32_t>(0x2008, 0, 13), AbortCode::none);  // local writes skip hooks
  EXPECT_EQ(seen, 0u);
  EXPECT_THROW(od.set_write_hook(0x3000, {}), std::invalid_argument);
}

TEST(Od, RestoreDefaultsByRange) {
  ObjectDictionary od = od_under_test();
  ASSERT_EQ(od.set<uint32_t>(0x1005, 0, 0x81), AbortCode::none);
  ASSERT_EQ(od.set<uint8_t>(0x2000, 0, 9), AbortCode::none);
  const std::string s = "abc";
  ASSERT_EQ(od.write(0x2004, 0, std::span(reinterpret_cast<const uint8_t*>(s.data()), s.size()),
                     WriteOrigin::local),
            AbortCode::none);
  od.restore_defaults(0x1000, 0x1FFF);
  EXPECT_EQ(od.get<uint32_t>(0x1005, 0), 0x80u);
  EXPECT_EQ(od.get<uint8_t>(0x2000, 0), 9);
  od.restore_defaults(0x0000, 0xFFFF);
  EXPECT_EQ(od.get<uint8_t>(0x2000, 0), 0);
  EXPECT_EQ(od.find(0x2004, 0)->size(), 12u);
}

TEST(Od, DefinitionErrorsNameTheObject) {
  ObjectDictionary od;
  od.add_var(0x2000, "a", DataType::unsigned8, Access::rw);
  try {
    od.add_var(0x2000, "again", DataType::unsigned8, Access::rw);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0x2000"), std::string::npos) << e.what();
  }
  EXPECT_THROW(od.add_var(0x2001, "x", DataType::unsigned8, Access::rw, 300),
               std::invalid_argument);
  EXPECT_THROW(od.add_var(0x2001, "x", DataType::integer8, Access::rw, 0, false, 5, 10),
               std::invalid_argument);  // default below LowLimit
  EXPECT_THROW(od.add(0x2002, "arr", ObjectType::array,
                      {spec(1, "no sub0", DataType::unsigned8, Access::rw)}),
               std::invalid_argument);
  EXPECT_THROW(od.add(0x2003, "dup", ObjectType::record,
                      {spec(0, "n", DataType::unsigned8, Access::ro, 1),
                       spec(1, "a", DataType::unsigned8, Access::ro),
                       spec(1, "b", DataType::unsigned8, Access::ro)}),
               std::invalid_argument);
  SubObjectSpec bad = spec(0, "v", DataType::unsigned16, Access::rw);
  bad.default_value = {1};
  EXPECT_THROW(od.add(0x2004, "short default", ObjectType::var, {bad}), std::invalid_argument);
  od.freeze();
  EXPECT_THROW(od.add_var(0x2005, "late", DataType::unsigned8, Access::rw), std::logic_error);
}

TEST(Od, ObjectsAndSubsAreSortedAndSized) {
  ObjectDictionary od = od_under_test();
  const auto& objs = od.objects();
  for (std::size_t i = 1; i < objs.size(); ++i) EXPECT_LT(objs[i - 1].index(), objs[i].index());
  const Object* id = od.find_object(0x1018);
  ASSERT_NE(id, nullptr);
  EXPECT_EQ(id->type(), ObjectType::record);
  EXPECT_EQ(od.subs_of(*id).size(), 5u);
  EXPECT_EQ(od.max_value_size(), 40u);
}

TEST(Od, EncodeHelpers) {
  EXPECT_EQ(encode_integer(DataType::unsigned8, 256), std::nullopt);
  EXPECT_EQ(encode_integer(DataType::integer8, -128)->at(0), 0x80);
  EXPECT_EQ(encode_integer(DataType::unsigned32, 0xFFFFFFFFll)->at(3), 0xFF);
  EXPECT_EQ(encode_numeric(DataType::integer16, 1.5), std::nullopt);
  EXPECT_EQ(encode_numeric(DataType::real32, std::nan("")), std::nullopt);
  const uint8_t b[2] = {0x00, 0x80};
  EXPECT_DOUBLE_EQ(decode_numeric(DataType::integer16, b), -32768.0);
  EXPECT_DOUBLE_EQ(decode_numeric(DataType::unsigned16, b), 32768.0);
}
