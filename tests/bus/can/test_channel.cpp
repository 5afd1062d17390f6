// Channel specs: parsing, "auto" resolution on this kernel, and open_channel() errors.

#include <gtest/gtest.h>
#include <net/if.h>
#include <unistd.h>

#include <stdexcept>
#include <string>
#include <system_error>

#include "bus/can/channel.hpp"

namespace hil::can {
namespace {

void expect_invalid_spec(const std::string& spec, const std::string& why) {
  try {
    (void)open_channel(spec);
    ADD_FAILURE() << "no exception for '" << spec << "'";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'" + spec + "'"), std::string::npos) << what;
    EXPECT_NE(what.find(why), std::string::npos) << what;
    EXPECT_NE(what.find("'auto', 'socketcan:IFACE' or 'sim:NAME'"), std::string::npos) << what;
  }
  EXPECT_THROW((void)resolve_spec(spec), std::invalid_argument) << spec;
}

TEST(ChannelSpec, MalformedSpecsAreRejected) {
  expect_invalid_spec("", "unknown form");
  expect_invalid_spec("can0", "unknown form");
  expect_invalid_spec("vcan:vcan0", "unknown form");
  expect_invalid_spec("SIM:bus", "unknown form");
  expect_invalid_spec("sim:", "empty bus name");
  expect_invalid_spec("sim:bad name", "bus name must be");
  expect_invalid_spec("sim:a/b", "bus name must be");
  expect_invalid_spec("socketcan:", "empty interface name");
  expect_invalid_spec("socketcan:averyverylongname0", "interface name must be");
  expect_invalid_spec("socketcan:a/b", "interface name must be");
}

TEST(ChannelSpec, WellFormedSpecsResolveToThemselves) {
  EXPECT_EQ(resolve_spec("sim:hil0"), "sim:hil0");
  EXPECT_EQ(resolve_spec("sim:bus_1.a-b"), "sim:bus_1.a-b");
  EXPECT_EQ(resolve_spec("socketcan:vcan0"), "socketcan:vcan0");
}

TEST(ChannelSpec, AutoPicksVcanOnlyWhenTheKernelHasIt) {
  const bool vcan = kernel_has_socketcan() && ::if_nametoindex("vcan0") != 0;
  EXPECT_EQ(resolve_spec("auto"), vcan ? "socketcan:vcan0" : "sim:hil0");
}

TEST(ChannelSpec, SocketCanWithoutKernelSupportNamesTheFailingStep) {
  if (kernel_has_socketcan()) GTEST_SKIP() << "kernel has AF_CAN; covered by test_socketcan";
  try {
    (void)open_channel("socketcan:vcan0");
    ADD_FAILURE() << "no exception";
  } catch (const std::system_error& e) {
    EXPECT_EQ(e.code().value(), EAFNOSUPPORT);
    EXPECT_NE(std::string(e.what()).find("socketcan:vcan0: socket(AF_CAN)"), std::string::npos)
        << e.what();
  }
}

TEST(ChannelSpec, SimBusNotRunningTellsHowToStartIt) {
  const std::string bus = "absent" + std::to_string(::getpid());
  try {
    (void)open_channel("sim:" + bus);
    ADD_FAILURE() << "no exception";
  } catch (const std::system_error& e) {
    ADD_FAILURE() << "unexpected system_error: " << e.what();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "userspace CAN bus '" + bus +
                                         "' is not running: start `hil-canbus --bus " + bus +
                                         "` (hil run starts it for you)");
  }
}

}  // namespace
}  // namespace hil::can
