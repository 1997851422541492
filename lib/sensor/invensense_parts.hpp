// What answers a WHO_AM_I read at 0x75: the MPU6050 this driver is for, or another InvenSense
// part (MPU-6500, MPU-9250, ICM-20xxx, ...) that a board seller may have fitted instead. Naming
// the part turns "wrong chip" into an answer the user can act on.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace accelcal::sensor {

struct InvenSensePart {
  std::uint8_t who_am_i = 0;
  const char* name = "";
  const char* note = "";  // what it means for accelcal
};

// The part known to answer `who_am_i` in register 0x75, if any.
std::optional<InvenSensePart> identify_invensense(std::uint8_t who_am_i);

// One line for the probe tool and for errors: "MPU-6050 (or MPU-6000/MPU-9150)", or
// "MPU-6500 (WHO_AM_I 0x70): a different register map; not supported by this driver",
// or "unknown device (WHO_AM_I 0x00): ...".
std::string describe_who_am_i(std::uint8_t who_am_i);

}  // namespace accelcal::sensor
