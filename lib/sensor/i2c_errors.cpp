#include "sensor/i2c_errors.hpp"

#include <fmt/format.h>

#include <cerrno>

#include "accelcal/device_access.hpp"
#include "accelcal/error.hpp"
#include "sensor/register_names.hpp"

namespace accelcal::sensor {

std::string i2c_where(std::string_view bus, std::uint8_t address, std::optional<std::uint8_t> reg,
                      std::string_view register_name) {
  std::string where = fmt::format("{} address 0x{:02x}", bus, address);
  if (reg) {
    where += fmt::format(" register 0x{:02x}", *reg);
    if (!register_name.empty())
      where += fmt::format(" ({})", register_name);
  }
  return where;
}

std::string explain_transfer_errno(int errnum, std::uint8_t address) {
  switch (errnum) {
    case ENXIO:
    case EREMOTEIO:
      return fmt::format(
          "no device acknowledged address 0x{:02x}: check the wiring (Raspberry Pi: SDA pin 3, "
          "SCL pin 5, 3.3 V pin 1, GND pin 6) and the address, which the AD0 pin selects "
          "(AD0 low or open on most boards = 0x68, AD0 high = 0x69); `accelcal probe` lists "
          "what answers",
          address);
    case EIO:
      return "I/O error on the bus (a NACK in mid-transfer, noise, a loose wire or missing "
             "pull-up resistors): check the wiring and keep the wires short";
    case ETIMEDOUT:
      return "the bus timed out: SDA or SCL is held low (a hung device, a short, or no pull-ups): "
             "power-cycle the sensor and check the wiring";
    case EAGAIN:
      return "arbitration lost: another master is driving the bus";
    case EBUSY:
      return fmt::format(
          "address 0x{:02x} is claimed by a kernel driver (e.g. inv-mpu6050 from a device-tree "
          "overlay): remove the overlay or unbind the driver",
          address);
    case EOPNOTSUPP:
    case EPROTONOSUPPORT:
      return "the adapter does not support this transfer type (SMBus byte data and I2C-block "
             "reads are needed)";
    case EINVAL:
      return "invalid transfer (a block longer than 32 bytes, or a bad argument)";
    case ENODEV:
      return "the bus adapter went away (module unloaded or device unplugged)";
    default:
      return "transfer failed";
  }
}

std::string explain_open_errno(int errnum, std::string_view bus) {
  switch (errnum) {
    case ENOENT:
      return fmt::format(
          "no such I2C bus {}: enable I2C on the board (Raspberry Pi: `sudo raspi-config` -> "
          "Interface Options -> I2C, or dtparam=i2c_arm=on in /boot/firmware/config.txt, then "
          "reboot), load the i2c-dev module (`sudo modprobe i2c-dev`); `ls /dev/i2c-*` lists "
          "the buses",
          bus);
    case EACCES:
    case EPERM:
      return explain_device_refusal(errnum, std::string(bus), "char-i2c");
    case ENODEV:
    case ENXIO:
      return fmt::format("{} exists but no adapter is behind it (driver unloaded?)", bus);
    case ENOTTY:
      return fmt::format("{} is not an I2C adapter (no i2c-dev ioctls)", bus);
    default:
      return fmt::format("cannot open {}", bus);
  }
}

void throw_transfer_error(std::string_view bus, std::uint8_t address,
                          std::optional<std::uint8_t> reg, const std::string& action, int errnum) {
  const std::string name = reg ? mpu6050::register_name(*reg) : std::string();
  throw SystemError(i2c_where(bus, address, reg, name),
                    action + ": " + explain_transfer_errno(errnum, address), errnum);
}

}  // namespace accelcal::sensor
