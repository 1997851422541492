// A simulated sensor with temperature terms and its still holds at one temperature: what the
// temperature-model tests and the pooled-solve (kept holds) tests solve from.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/orientation.hpp"
#include "sim/sensor_model.hpp"
#include "sim_holds.hpp"

namespace accelcal::calib::test {

inline constexpr double kTemperatureNoiseG = 0.0035;  // per-sample noise of every axis
inline constexpr std::size_t kTemperatureHoldSamples = 300;

// A random MPU6050 error within the datasheet, temperature coefficients included.
inline Calibration temperature_sensor(std::uint64_t seed) {
  sim::Mpu6050Tolerance tolerance;
  tolerance.temperature = true;
  return sim::random_mpu6050_error(seed, InputUnits::kG, 2, 9.80665, tolerance);
}

// `poses` random holds of the sensor at temp_c: each mean carries the noise of
// kTemperatureHoldSamples samples, each variance is drawn as a sample variance would be.
inline std::vector<Orientation> temperature_session(const Calibration& truth, double temp_c,
                                                    int poses, std::mt19937_64& rng) {
  sim::SensorModelOptions so;
  so.noise_g = 0.0;
  so.quantize = false;
  so.saturate = false;
  const sim::SensorModel sensor(truth, so);
  std::normal_distribution<double> g(0.0, 1.0);
  const double n = static_cast<double>(kTemperatureHoldSamples);
  std::chi_squared_distribution<double> chi(n - 1.0);
  std::vector<Orientation> out;
  for (int i = 0; i < poses; ++i) {
    const Eigen::Vector3d p = sensor.ideal_reading(random_direction(rng), temp_c);
    Orientation o;
    for (int a = 0; a < 3; ++a) {
      o.mean(a) = p(a) + kTemperatureNoiseG / std::sqrt(n) * g(rng);
      o.variance(a) = kTemperatureNoiseG * kTemperatureNoiseG * chi(rng) / (n - 1.0);
    }
    o.samples = kTemperatureHoldSamples;
    o.segments = 1;
    o.temp_c = temp_c;
    out.push_back(o);
  }
  return out;
}

}  // namespace accelcal::calib::test
