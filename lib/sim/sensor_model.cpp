#include "sim/sensor_model.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <string>

#include "accelcal/error.hpp"
#include "accelcal/gravity.hpp"

namespace accelcal::sim {

double counts_per_g(int range_g) {
  switch (range_g) {
    case 2:
    case 4:
    case 8:
    case 16:
      return 32768.0 / range_g;
    default:
      throw Error("range_g " + std::to_string(range_g), "MPU6050 ranges are 2, 4, 8 or 16 g");
  }
}

UnitsAffine units_from_g(InputUnits units, int range_g, double gravity_mps2) {
  switch (units) {
    case InputUnits::kG:
      return {1.0, 0.0};
    case InputUnits::kMps2:
      // A perfect sensor read in m/s^2 then needs M = I.
      return {gravity_mps2, 0.0};
    case InputUnits::kCounts:
      return {counts_per_g(range_g), 0.0};
    case InputUnits::kRaw:
      // Offset-binary: two's-complement counts shifted by half the 16-bit span.
      return {counts_per_g(range_g), 32768.0};
  }
  return {1.0, 0.0};
}

Calibration correction_for_error(const Eigen::Matrix3d& sensitivity,
                                 const Eigen::Vector3d& offset_g, InputUnits units, int range_g,
                                 double gravity_mps2) {
  if (!(std::abs(sensitivity.determinant()) > 1e-12))
    throw Error("sensitivity matrix", "is singular");
  const UnitsAffine u = units_from_g(units, range_g, gravity_mps2);
  // reading_u = k (S f + o) + c and a = G f  =>  reading_u = (k/G) S a + (k o + c)
  Calibration c;
  c.model = Model::kFull;
  c.input_units = units;
  c.gravity_mps2 = gravity_mps2;
  c.matrix = (gravity_mps2 / u.scale) * sensitivity.inverse();
  c.bias = u.scale * offset_g + Eigen::Vector3d::Constant(u.offset);
  c.sensor.kind = "sim";
  c.sensor.range_g = range_g;
  return c;
}

Calibration random_mpu6050_error(std::uint64_t seed, InputUnits units, int range_g,
                                 double gravity_mps2, const Mpu6050Tolerance& tolerance) {
  Random rng = Random::derived(seed, 0xE770);
  // Upper-triangular: the solver's frame convention (x axis and xy plane fixed). A general
  // cross-axis matrix differs from this one only by a rotation, which no static method sees.
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  for (int axis = 0; axis < 3; ++axis)
    s(axis, axis) += rng.uniform(-tolerance.scale, tolerance.scale);
  for (int row = 0; row < 3; ++row)
    for (int col = row + 1; col < 3; ++col)
      s(row, col) = rng.uniform(-tolerance.cross_axis, tolerance.cross_axis);
  Eigen::Vector3d offset;
  for (int axis = 0; axis < 3; ++axis)
    offset[axis] = rng.uniform(-tolerance.offset_g[axis], tolerance.offset_g[axis]);
  Calibration c = correction_for_error(s, offset, units, range_g, gravity_mps2);
  if (tolerance.temperature) {
    Random trng = Random::derived(seed, 0xE771);
    TemperatureModel t;
    t.reference_c = tolerance.reference_c;
    const double units_per_g = units_from_g(units, range_g, gravity_mps2).scale;
    for (int axis = 0; axis < 3; ++axis) {
      t.bias_per_c[axis] = units_per_g * trng.uniform(-tolerance.offset_g_per_c[axis],
                                                      tolerance.offset_g_per_c[axis]);
      t.scale_per_c[axis] = trng.uniform(-tolerance.scale_per_c, tolerance.scale_per_c);
    }
    c.temperature = t;
  }
  c.sensor.source = "random_mpu6050_error seed " + std::to_string(seed);
  return c;
}

SensorModel::SensorModel(Calibration truth, SensorModelOptions options)
    : truth_(std::move(truth)), options_(std::move(options)) {
  if (!truth_.matrix.allFinite() || !truth_.bias.allFinite() ||
      !(std::abs(truth_.matrix.determinant()) > 0.0))
    throw Error("true calibration", "matrix must be finite and invertible, bias finite");
  if (!(options_.noise_g >= 0.0) || !std::isfinite(options_.noise_g))
    throw Error("sensor model noise_g", "must be finite and non-negative");
  if (const auto& t = truth_.temperature) {
    if (!std::isfinite(t->reference_c) || !t->bias_per_c.allFinite() ||
        !t->scale_per_c.allFinite() || (t->scale_per_c.array().abs() > 0.01).any())
      throw Error("true calibration temperature terms",
                  "reference and coefficients must be finite, scale terms below 1 %/C");
  }
  reading_per_mps2_ = truth_.matrix.inverse();
  const double range = options_.range_g;
  switch (truth_.input_units) {
    case InputUnits::kG:
      low_ = -range, high_ = range;
      break;
    case InputUnits::kMps2:
      low_ = -range * kStandardGravity, high_ = range * kStandardGravity;
      break;
    case InputUnits::kCounts:
      (void)counts_per_g(options_.range_g);  // validates the range
      low_ = -32768.0, high_ = 32767.0;
      break;
    case InputUnits::kRaw:
      (void)counts_per_g(options_.range_g);
      low_ = 0.0, high_ = 65535.0;
      break;
  }
}

Eigen::Vector3d SensorModel::ideal_reading(const Eigen::Vector3d& specific_force_g,
                                           double temp_c) const {
  const Eigen::Vector3d a = truth_.gravity_mps2 * specific_force_g;
  if (!truth_.temperature || !std::isfinite(temp_c))
    return reading_per_mps2_ * a + truth_.bias;
  // M(T)^-1 = M^-1 D(T)^-1 with D diagonal: no inverse per sample.
  const double dt = truth_.temperature->delta(temp_c);
  const Eigen::Vector3d d = Eigen::Vector3d::Ones() + truth_.temperature->scale_per_c * dt;
  return reading_per_mps2_ * a.cwiseQuotient(d) + truth_.bias_at(temp_c);
}

Eigen::Vector3d SensorModel::measure(const Eigen::Vector3d& specific_force_g, double temp_c,
                                     Random& rng, bool* saturated) const {
  Eigen::Vector3d p = ideal_reading(specific_force_g, temp_c);
  if (options_.noise_g > 0.0)
    p += reading_per_mps2_ * (truth_.gravity_mps2 * options_.noise_g * rng.normal3());
  const bool integer_units =
      truth_.input_units == InputUnits::kCounts || truth_.input_units == InputUnits::kRaw;
  bool clamped = false;
  for (int axis = 0; axis < 3; ++axis) {
    if (options_.quantize && integer_units)
      p[axis] = std::round(p[axis]);
    if (options_.saturate && (p[axis] < low_ || p[axis] > high_)) {
      p[axis] = std::clamp(p[axis], low_, high_);
      clamped = true;
    }
  }
  if (saturated)
    *saturated = clamped;
  return p;
}

}  // namespace accelcal::sim
