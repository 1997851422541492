#include "sensor/raw_sample.hpp"

#include <cstddef>

#include "sensor/mpu6050_registers.hpp"

namespace accelcal::sensor {

double accel_counts_per_g(int range_g) noexcept {
  for (std::size_t i = 0; i < mpu6050::kAccelRangesG.size(); ++i) {
    if (mpu6050::kAccelRangesG[i] == range_g)
      return mpu6050::kAccelCountsPerG[i];
  }
  return 0.0;
}

double temp_c_from_counts(std::int16_t raw) noexcept {
  return static_cast<double>(raw) / mpu6050::kTempCountsPerC + mpu6050::kTempOffsetC;
}

double accel_g(const RawSample& s, int axis) noexcept {
  return static_cast<double>(s.accel_counts[static_cast<std::size_t>(axis)]) /
         accel_counts_per_g(s.accel_range_g);
}

Sample to_sample(const RawSample& s) noexcept {
  Sample out;
  out.t_s = static_cast<double>(s.t_ns) * 1e-9;
  for (int axis = 0; axis < 3; ++axis)
    out.v[axis] = accel_g(s, axis);
  out.temp_c = temp_c_from_counts(s.temp_counts);
  return out;
}

}  // namespace accelcal::sensor
