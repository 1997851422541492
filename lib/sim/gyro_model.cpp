#include "sim/gyro_model.hpp"

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <string>

#include "accelcal/error.hpp"

namespace accelcal::sim {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::uint64_t kGyroTag = 0x6E70;
}  // namespace

GyroCalibration gyro_correction_for_error(const Eigen::Matrix3d& sensitivity,
                                          const Eigen::Vector3d& offset_dps) {
  if (!(std::abs(sensitivity.determinant()) > 1e-12))
    throw Error("gyro sensitivity matrix", "is singular");
  GyroCalibration g;
  g.input_units = GyroUnits::kDegPerS;
  g.matrix = kDeg * sensitivity.inverse();
  g.bias = offset_dps;
  return g;
}

GyroCalibration random_mpu6050_gyro_error(std::uint64_t seed,
                                          const Mpu6050GyroTolerance& tolerance) {
  Random rng = Random::derived(seed, kGyroTag);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col)
      s(row, col) += row == col ? rng.uniform(-tolerance.scale, tolerance.scale)
                                : rng.uniform(-tolerance.cross_axis, tolerance.cross_axis);
  Eigen::Vector3d offset;
  for (int axis = 0; axis < 3; ++axis)
    offset[axis] = rng.uniform(-tolerance.zero_rate_dps, tolerance.zero_rate_dps);
  return gyro_correction_for_error(s, offset);
}

GyroModel::GyroModel(GyroCalibration truth, double noise_dps_rthz)
    : truth_(std::move(truth)), noise_dps_rthz_(noise_dps_rthz) {
  if (truth_.input_units != GyroUnits::kDegPerS)
    throw Error("true gyro calibration",
                std::string("input units must be deg/s, not ") + to_string(truth_.input_units));
  if (!truth_.matrix.allFinite() || !truth_.bias.allFinite() ||
      !(std::abs(truth_.matrix.determinant()) > 0.0))
    throw Error("true gyro calibration", "matrix must be finite and invertible, bias finite");
  if (!std::isfinite(noise_dps_rthz_) || noise_dps_rthz_ < 0.0)
    throw Error("gyro noise density", "must be finite and non-negative");
  reading_per_rad_s_ = truth_.matrix.inverse();
}

Eigen::Vector3d GyroModel::ideal_reading_dps(const Eigen::Vector3d& omega_rad_s) const {
  return reading_per_rad_s_ * omega_rad_s + truth_.bias;
}

Eigen::Vector3d GyroModel::measure_dps(const Eigen::Vector3d& omega_rad_s, double dt_s,
                                       Random& rng) const {
  Eigen::Vector3d r = ideal_reading_dps(omega_rad_s);
  if (noise_dps_rthz_ > 0.0 && dt_s > 0.0)
    r += (noise_dps_rthz_ / std::sqrt(dt_s)) * rng.normal3();
  return r;
}

}  // namespace accelcal::sim
