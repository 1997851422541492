// Probing WHO_AM_I: the MPU6050 passes, other InvenSense parts are named, a silent bus gives a
// message naming bus, address and register with the wiring/AD0 hint.
#include <gtest/gtest.h>

#include <cerrno>
#include <string>

#include "accelcal/error.hpp"
#include "sensor/invensense_parts.hpp"
#include "sensor_test_support.hpp"

namespace accelcal::sensor {
namespace {

using testing::Rig;

std::string probe_error(Rig& rig) {
  try {
    rig.driver.probe();
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

TEST(Mpu6050Probe, AcceptsAnMpu6050) {
  Rig rig;
  EXPECT_EQ(rig.driver.probe(), 0x68);
}

TEST(Mpu6050Probe, NamesOtherInvenSenseParts) {
  struct Case {
    std::uint8_t who_am_i;
    const char* name;
  };
  for (const Case& c : {Case{0x70, "MPU-6500"}, Case{0x71, "MPU-9250"}, Case{0x73, "MPU-9255"},
                        Case{0x12, "ICM-20602"}, Case{0xAF, "ICM-20608-G"}, Case{0x98, "ICM-20689"},
                        Case{0x47, "ICM-42688-P"}}) {
    Rig rig({}, {.who_am_i = c.who_am_i});
    const std::string message = probe_error(rig);
    EXPECT_NE(message.find(c.name), std::string::npos) << message;
    EXPECT_NE(message.find("sim address 0x68 register 0x75 (WHO_AM_I)"), std::string::npos)
        << message;
  }
}

TEST(Mpu6050Probe, UnknownWhoAmIIsReportedWithItsValue) {
  Rig rig({}, {.who_am_i = 0x00});
  const std::string message = probe_error(rig);
  EXPECT_NE(message.find("unknown device (WHO_AM_I 0x00"), std::string::npos) << message;
  EXPECT_NE(message.find("DS3231"), std::string::npos) << message;
}

TEST(Mpu6050Probe, NothingAtTheAddressNamesBusAddressRegisterAndAd0) {
  Rig rig({.address = 0x69});  // the chip answers at 0x68 only
  try {
    rig.driver.probe();
    FAIL() << "probe succeeded on an empty address";
  } catch (const SystemError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.errnum(), ENXIO);
    EXPECT_NE(message.find("sim address 0x69 register 0x75 (WHO_AM_I)"), std::string::npos)
        << message;
    EXPECT_NE(message.find("AD0"), std::string::npos) << message;
    EXPECT_NE(message.find("SDA pin 3"), std::string::npos) << message;
  }
}

TEST(Mpu6050Probe, DescribeNamesEveryKnownPartOnce) {
  for (int v = 0; v < 256; ++v) {
    const auto who = static_cast<std::uint8_t>(v);
    const std::string text = describe_who_am_i(who);
    if (identify_invensense(who))
      EXPECT_EQ(text.find("unknown"), std::string::npos) << text;
    else
      EXPECT_NE(text.find("unknown device"), std::string::npos) << text;
  }
}

TEST(Mpu6050Probe, WrongPartKeepsTheStateMachineFromStreaming) {
  Rig rig({}, {.who_am_i = 0x70});
  EXPECT_FALSE(rig.start(3 * testing::kS));
  EXPECT_GT(rig.driver.counters().wrong_who_am_i, 0u);
  EXPECT_NE(rig.driver.last_failure().find("MPU-6500"), std::string::npos)
      << rig.driver.last_failure();
}

TEST(Mpu6050Config, RejectsBadSettingsNamingTheField) {
  VirtualClock clock;
  SimChip chip(clock.source(), testing::wiggling_physics());
  EXPECT_THROW(Mpu6050(chip, {.accel_range_g = 3}), Error);
  EXPECT_THROW(Mpu6050(chip, {.gyro_range_dps = 300}), Error);
  EXPECT_THROW(Mpu6050(chip, {.rate_hz = 2000}), Error);
  EXPECT_THROW(Mpu6050(chip, {.rate_hz = 1}), Error);
  EXPECT_THROW(Mpu6050(chip, {.dlpf_cfg = 0}), Error);
  try {
    Mpu6050(chip, {.accel_range_g = 3});
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("accel range 3 g"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace accelcal::sensor
