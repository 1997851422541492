// MPU6050 register names for messages ("WHO_AM_I"); empty for an address the map leaves out.
#pragma once

#include <cstdint>
#include <string>

namespace accelcal::sensor::mpu6050 {

std::string register_name(std::uint8_t reg);

}  // namespace accelcal::sensor::mpu6050
