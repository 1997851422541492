#include "sensor/invensense_parts.hpp"

#include <fmt/format.h>

#include <array>

#include "sensor/mpu6050_registers.hpp"

namespace accelcal::sensor {

namespace {
constexpr const char* kOtherMap =
    "a different InvenSense part whose accelerometer configuration differs (ACCEL_CONFIG2, "
    "other FIFO layout); this driver supports the MPU-6050 only";

constexpr std::array<InvenSensePart, 15> kParts{{
    {mpu6050::kWhoAmIValue, "MPU-6050 (or MPU-6000, or the MPU-9150's MPU-6050 die)", "supported"},
    {0x70, "MPU-6500", kOtherMap},
    {0x71, "MPU-9250", kOtherMap},
    {0x73, "MPU-9255", kOtherMap},
    {0x74, "MPU-6515", kOtherMap},
    {0x72, "MPU-6050 clone (a WHO_AM_I often reported by unbranded GY-521 boards)",
     "may behave like an MPU-6050 but is not one; results are not guaranteed"},
    {0x11, "ICM-20600", kOtherMap},
    {0x12, "ICM-20602", kOtherMap},
    {0xAC, "ICM-20601", kOtherMap},
    {0xAE, "ICM-20608-D", kOtherMap},
    {0xAF, "ICM-20608-G", kOtherMap},
    {0x98, "ICM-20689 (also reported by some MPU-6050 clone boards)", kOtherMap},
    {0x20, "ICM-20690", kOtherMap},
    {0x47, "ICM-42688-P", "an ICM-42xxx part with an entirely different register map"},
    {0x42, "ICM-42605", "an ICM-42xxx part with an entirely different register map"},
}};
}  // namespace

std::optional<InvenSensePart> identify_invensense(std::uint8_t who_am_i) {
  for (const auto& part : kParts) {
    if (part.who_am_i == who_am_i)
      return part;
  }
  return std::nullopt;
}

std::string describe_who_am_i(std::uint8_t who_am_i) {
  if (auto part = identify_invensense(who_am_i)) {
    if (part->who_am_i == mpu6050::kWhoAmIValue)
      return part->name;
    return fmt::format("{} (WHO_AM_I 0x{:02x}): {}", part->name, who_am_i, part->note);
  }
  return fmt::format(
      "unknown device (WHO_AM_I 0x{:02x}, expected 0x{:02x}): not an InvenSense motion sensor "
      "this tool knows; 0x68 is also the address of DS1307/DS3231 real-time clocks",
      who_am_i, mpu6050::kWhoAmIValue);
}

}  // namespace accelcal::sensor
