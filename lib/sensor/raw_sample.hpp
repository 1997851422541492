// One sample as the MPU6050 driver delivers it: counts as read, the range they were read in, a
// CLOCK_MONOTONIC time stamp and a sequence number. Conversions to g and degrees C are here so
// every user converts the same way.
#pragma once

#include <array>
#include <cstdint>

#include "accelcal/sample.hpp"

namespace accelcal::sensor {

struct RawSample {
  // +1 per sample; a jump of n+1 means the driver knows n samples were lost in between (FIFO
  // overflow, a missed data-ready). Counters::dropped_samples adds the jumps up.
  std::uint64_t seq = 0;
  std::int64_t t_ns = 0;  // CLOCK_MONOTONIC (or the injected clock) when the chip sampled it
  std::array<std::int16_t, 3> accel_counts{};
  std::array<std::int16_t, 3> gyro_counts{};  // zero when the FIFO carries no gyro
  std::int16_t temp_counts = 0;
  std::uint8_t accel_range_g = 2;  // 2, 4, 8, 16
  bool has_gyro = false;
};

// LSB per g for a range of 2, 4, 8 or 16 g (16384, 8192, 4096, 2048); 0 for another value.
double accel_counts_per_g(int range_g) noexcept;

// degrees C = raw / 340 + 36.53 (register map rev 4.2, section 4.18).
double temp_c_from_counts(std::int16_t raw) noexcept;

// Acceleration of one axis in nominal g.
double accel_g(const RawSample& s, int axis) noexcept;

// The calibration engine's sample: t in seconds (CLOCK_MONOTONIC origin), v in nominal g.
Sample to_sample(const RawSample& s) noexcept;

}  // namespace accelcal::sensor
