// The simulated gyroscope's physics: how the sensor's true angular rate becomes a rate reading.
// The true error is given as the GyroCalibration that corrects it exactly (in deg/s input
// units), so a test compares a solved gyro calibration with the truth field by field:
//     reading_dps = M^-1 omega_rad_s + b + noise,      omega = M (reading - b)
// The noise is white, `noise_dps_rthz` (deg/s/sqrt(Hz)) per axis, scaled by the sample
// interval: sigma per sample = density / sqrt(dt), which keeps the angle random walk
// (density * sqrt(T) after T seconds of integration) the same at every sample rate.
//
// A register-level chip scales readings by its range's counts per deg/s, rounds and clamps.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "accelcal/gyro_calibration.hpp"
#include "sim/random.hpp"

namespace accelcal::sim {

// MPU6050 datasheet, gyroscope section (product specification rev 3.4).
struct Mpu6050GyroTolerance {
  double scale = 0.03;            // sensitivity scale factor tolerance +-3 %
  double cross_axis = 0.02;       // cross-axis sensitivity +-2 %
  double zero_rate_dps = 20.0;    // initial ZRO tolerance +-20 deg/s
  double noise_dps_rthz = 0.005;  // rate noise spectral density
};

// The correction (GyroUnits::kDegPerS) of a gyro reading S omega + offset in deg/s: M = (pi/180)
// S^-1, b = offset. S is general (every off-diagonal term a cross-axis sensitivity): the
// misalignment between the gyro and accelerometer triads is part of it. Throws accelcal::Error
// for a singular S.
GyroCalibration gyro_correction_for_error(const Eigen::Matrix3d& sensitivity,
                                          const Eigen::Vector3d& offset_dps);

// A random MPU6050-like gyro error, each term uniform within the tolerance; deterministic from
// the seed, from a stream of its own (the accelerometer's random_mpu6050_error(seed) does not
// change with it).
GyroCalibration random_mpu6050_gyro_error(std::uint64_t seed,
                                          const Mpu6050GyroTolerance& tolerance = {});

class GyroModel {
 public:
  // Throws accelcal::Error unless truth is in deg/s with a finite invertible matrix and a
  // finite bias, and the noise density finite and non-negative.
  explicit GyroModel(GyroCalibration truth, double noise_dps_rthz = 0.005);

  Eigen::Vector3d ideal_reading_dps(const Eigen::Vector3d& omega_rad_s) const;
  // Plus white noise for a sample `dt_s` after the previous one.
  Eigen::Vector3d measure_dps(const Eigen::Vector3d& omega_rad_s, double dt_s, Random& rng) const;

  const GyroCalibration& truth() const { return truth_; }
  double noise_dps_rthz() const { return noise_dps_rthz_; }

 private:
  GyroCalibration truth_;
  double noise_dps_rthz_ = 0.0;
  Eigen::Matrix3d reading_per_rad_s_;  // M^-1
};

}  // namespace accelcal::sim
