// The simulated MPU6050 for the in-service tests (health, refinement): a true sensor with
// datasheet temperature coefficients, holds and calibrations made from it at one temperature,
// and runs of it lying still through a HealthMonitor, at 100 Hz, faster than real time.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/orientation.hpp"
#include "calib/health_monitor.hpp"
#include "calib/solver.hpp"
#include "sim/random.hpp"
#include "sim/sensor_model.hpp"
#include "sim/temperature_profile.hpp"

namespace accelcal::calib::test {

inline constexpr double kRateHz = 100.0;
inline constexpr double kNoiseG = 0.0035;

inline Calibration true_sensor(std::uint64_t seed) {
  sim::Mpu6050Tolerance tolerance;
  tolerance.temperature = true;
  return sim::random_mpu6050_error(seed, InputUnits::kG, 2, 9.80665, tolerance);
}

inline Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

// 12 random 3 s holds at temp_c (noise-free means plus the mean's noise).
inline std::vector<Orientation> holds_at(const Calibration& truth, double temp_c,
                                         std::uint64_t seed) {
  sim::SensorModelOptions so;
  so.quantize = false;
  so.saturate = false;
  const sim::SensorModel sensor(truth, so);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Orientation> holds;
  constexpr std::size_t n = 300;
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d p = sensor.ideal_reading(random_direction(rng), temp_c);
    Orientation o;
    for (int a = 0; a < 3; ++a)
      o.mean(a) = p(a) + kNoiseG / std::sqrt(static_cast<double>(n)) * g(rng);
    o.variance.setConstant(kNoiseG * kNoiseG);
    o.samples = n;
    o.segments = 1;
    o.temp_c = temp_c;
    holds.push_back(o);
  }
  return holds;
}

// The solver's calibration from holds_at(truth, temp_c, seed).
inline Calibration calibrate_at(const Calibration& truth, double temp_c, std::uint64_t seed) {
  const SolveResult r = solve(holds_at(truth, temp_c, seed));
  EXPECT_TRUE(r.accepted) << r.reason;
  return r.calibration;
}

struct StillRun {
  std::vector<HealthReport> reports;
};

// `seconds` of the sensor still with `up` up, at the profile's temperature, its reading offset
// by drift_g(t) along gravity.
template <typename Drift>
StillRun lie_still(const Calibration& truth, const Calibration& cal, const Eigen::Vector3d& up,
                   const sim::TemperatureProfile& profile, double seconds, Drift drift_g,
                   std::uint64_t seed) {
  sim::SensorModelOptions so;
  so.noise_g = kNoiseG;
  const sim::SensorModel sensor(truth, so);
  sim::Random rng(seed);
  HealthMonitor monitor;
  monitor.set_calibration(cal);
  StillRun run;
  const auto samples = static_cast<std::size_t>(seconds * kRateHz);
  for (std::size_t i = 0; i < samples; ++i) {
    Sample s;
    s.t_s = static_cast<double>(i) / kRateHz;
    s.temp_c = profile.at(s.t_s);
    const Eigen::Vector3d p = sensor.measure(up, s.temp_c, rng);
    s.v = p + drift_g(s.t_s) * p.normalized();
    if (auto r = monitor.push(s))
      run.reports.push_back(*r);
  }
  return run;
}

}  // namespace accelcal::calib::test
