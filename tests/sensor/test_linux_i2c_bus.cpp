// The Linux i2c-dev bus's error paths, which need no I2C hardware: a missing bus, a file that is
// not an adapter (and closed again). Messages name the bus and say what to do.
#include <gtest/gtest.h>

#include <cerrno>
#include <filesystem>
#include <string>

#include "accelcal/error.hpp"
#include "sensor/i2c_errors.hpp"
#include "sensor/linux_i2c_bus.hpp"

namespace accelcal::sensor {
namespace {

TEST(LinuxI2cBus, MissingBusSaysEnableI2c) {
  try {
    LinuxI2cBus bus("/dev/i2c-99");
    FAIL() << "opened /dev/i2c-99";
  } catch (const SystemError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.errnum(), ENOENT);
    EXPECT_EQ(e.where(), "/dev/i2c-99");
    EXPECT_NE(message.find("dtparam=i2c_arm=on"), std::string::npos) << message;
    EXPECT_NE(message.find("modprobe i2c-dev"), std::string::npos) << message;
  }
}

TEST(LinuxI2cBus, NotAnAdapterIsSaidSo) {
  try {
    LinuxI2cBus bus("/dev/null");
    FAIL() << "/dev/null accepted as an I2C adapter";
  } catch (const SystemError& e) {
    EXPECT_EQ(e.errnum(), ENOTTY);
    EXPECT_NE(std::string(e.what()).find("not an I2C adapter"), std::string::npos) << e.what();
  }
}

std::size_t open_fds() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd"))
    ++n;
  return n;
}

// The device is opened before it is checked: a refused one must not stay open (UniqueFd).
TEST(LinuxI2cBus, ARefusedDeviceIsClosedAgain) {
  const std::size_t before = open_fds();
  for (int i = 0; i < 16; ++i)
    EXPECT_ANY_THROW(LinuxI2cBus("/dev/null"));
  EXPECT_EQ(open_fds(), before);
}

TEST(I2cErrors, ExplanationsPointAtTheCause) {
  // File permissions (EACCES) and a device policy (EPERM, systemd's DeviceAllow=) need
  // different fixes: the group owning the node, or the unit's drop-in.
  const std::string eacces = explain_open_errno(EACCES, "/dev/null");
  EXPECT_NE(eacces.find("usermod -aG root"), std::string::npos) << eacces;  // /dev/null: root
  EXPECT_EQ(eacces.find("DeviceAllow"), std::string::npos) << eacces;
  const std::string eperm = explain_open_errno(EPERM, "/dev/i2c-0");
  EXPECT_NE(eperm.find("DeviceAllow=char-i2c rw"), std::string::npos) << eperm;
  EXPECT_NE(eperm.find("systemctl edit accelcald.service"), std::string::npos) << eperm;
  EXPECT_EQ(eperm.find("usermod"), std::string::npos) << eperm;
  EXPECT_NE(explain_transfer_errno(ENXIO, 0x68).find("0x69"), std::string::npos);
  EXPECT_NE(explain_transfer_errno(EREMOTEIO, 0x69).find("AD0"), std::string::npos);
  EXPECT_NE(explain_transfer_errno(ETIMEDOUT, 0x68).find("timed out"), std::string::npos);
  EXPECT_NE(explain_transfer_errno(EBUSY, 0x68).find("kernel driver"), std::string::npos);
  EXPECT_EQ(i2c_where("/dev/i2c-1", 0x68, 0x75, "WHO_AM_I"),
            "/dev/i2c-1 address 0x68 register 0x75 (WHO_AM_I)");
  EXPECT_EQ(i2c_where("/dev/i2c-1", 0x69), "/dev/i2c-1 address 0x69");
}

TEST(I2cErrors, ThrownTransferErrorNamesBusAddressAndRegister) {
  try {
    throw_transfer_error("/dev/i2c-1", 0x68, 0x3B, "reading data", EREMOTEIO);
  } catch (const SystemError& e) {
    EXPECT_EQ(e.errnum(), EREMOTEIO);
    EXPECT_EQ(e.where(), "/dev/i2c-1 address 0x68 register 0x3b (ACCEL_XOUT_H)");
    EXPECT_NE(std::string(e.what()).find("reading data: no device acknowledged"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace accelcal::sensor
