// `accelcal probe`: what answers on an I2C bus and what it is. Every 7-bit address is tried with
// an SMBus receive-byte (as `i2cdetect -r`); an answer at 0x68/0x69 is asked for WHO_AM_I and
// named (MPU-6050, or the other InvenSense part fitted instead).
#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "command.hpp"
#include "sensor/clock.hpp"
#include "sensor/i2c_errors.hpp"
#include "sensor/invensense_parts.hpp"
#include "sensor/linux_i2c_bus.hpp"
#include "sensor/mpu6050_registers.hpp"
#include "sensor/sim_chip.hpp"

namespace accelcal::tool {
namespace {

// Common parts at their usual addresses, to say what a non-InvenSense answer probably is.
const char* usual_suspect(std::uint8_t address) {
  constexpr std::array<std::pair<std::uint8_t, const char*>, 10> kKnown{{
      {0x0C, "AK8963 magnetometer (inside an MPU-9250)"},
      {0x1E, "HMC5883L magnetometer"},
      {0x3C, "SSD1306 OLED display"},
      {0x40, "INA219 / PCA9685"},
      {0x48, "ADS1115 ADC"},
      {0x50, "EEPROM (24Cxx)"},
      {0x57, "EEPROM on a DS3231 module"},
      {0x76, "BMP280 / BME280"},
      {0x77, "BMP180 / BMP280 / BME280"},
      {0x27, "PCF8574 (LCD backpack)"},
  }};
  for (const auto& [a, name] : kKnown) {
    if (a == address)
      return name;
  }
  return "unknown device";
}

int run_probe(const std::string& bus_path, bool use_sim) {
  std::unique_ptr<sensor::I2cBus> bus;
  if (use_sim)
    bus = std::make_unique<sensor::SimChip>(sensor::monotonic_now_ns, sensor::still_physics());
  else
    bus = std::make_unique<sensor::LinuxI2cBus>(bus_path);

  int found = 0;
  int mpu6050s = 0;
  for (std::uint8_t address = 0x03; address <= 0x77; ++address) {
    if (bus->probe(address) != 0)
      continue;
    ++found;
    std::string what;
    if (address == sensor::mpu6050::kAddressAd0Low || address == sensor::mpu6050::kAddressAd0High) {
      std::uint8_t who = 0;
      if (int err = bus->read_byte(address, sensor::mpu6050::WHO_AM_I, who)) {
        what = fmt::format("answers, but reading WHO_AM_I failed: {}",
                           sensor::explain_transfer_errno(err, address));
      } else {
        what = sensor::describe_who_am_i(who);
        if (who == sensor::mpu6050::kWhoAmIValue) {
          ++mpu6050s;
          what += fmt::format(" (AD0 {}): use --address 0x{:02x}",
                              address == sensor::mpu6050::kAddressAd0Low ? "low" : "high", address);
        }
      }
    } else {
      what = usual_suspect(address);
    }
    fmt::print("0x{:02x}  {}\n", address, what);
  }
  if (found == 0) {
    fmt::print(stderr,
               "{}: nothing answers on this bus. Check the wiring (Raspberry Pi: SDA pin 3, SCL "
               "pin 5, 3.3 V pin 1, GND pin 6) and that the sensor board has power.\n",
               bus->name());
    return kExitFailure;
  }
  if (mpu6050s == 0) {
    fmt::print(stderr, "{}: no MPU6050 found (expected at 0x68 or 0x69).\n", bus->name());
    return kExitFailure;
  }
  return kExitOk;
}

const bool registered = register_command(Command{
    "probe", "List what answers on an I2C bus and identify MPU6050 and other InvenSense parts",
    [](CLI::App& sub) -> std::function<int()> {
      auto bus = std::make_shared<std::string>("/dev/i2c-1");
      auto use_sim = std::make_shared<bool>(false);
      sub.add_option("--bus", *bus, "I2C bus device")->capture_default_str();
      sub.add_flag("--sim", *use_sim, "probe the simulated MPU6050 instead of a bus");
      return [bus, use_sim] { return run_probe(*bus, *use_sim); };
    }});

}  // namespace
}  // namespace accelcal::tool
