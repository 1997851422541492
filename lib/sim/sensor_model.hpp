// The simulated sensor's physics: how a true specific force becomes a reading. The true error is
// given as the Calibration that would correct it exactly, temperature terms included, so a test
// can compare a solved calibration with the truth field by field:
//     reading = M(T)^-1 (a_mps2 + g noise) + b(T),        a_mps2 = gravity_mps2 * f_g
// with M(T) = diag(1 + k (T - T0)) M and b(T) = b + c (T - T0) the truth's (Calibration::
// matrix_at, bias_at; without truth.temperature the reading does not depend on T), in the truth's
// input units (g, m/s^2, counts for a range, raw offset-binary counts). Noise acts in the
// acceleration domain, in g whatever the output units; quantisation and saturation act on the
// reading.
//
// A register-level chip (lib/sensor) whose range the driver changes at run time: build the model
// with a truth in InputUnits::kG and quantize = saturate = false, then scale readings by
// counts_per_g(range), round and clamp to int16 itself.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "accelcal/calibration.hpp"
#include "sim/random.hpp"

namespace accelcal::sim {

// MPU6050 full-scale range in g (2, 4, 8, 16) -> LSB per g (16384, 8192, 4096, 2048).
// Throws accelcal::Error for another range.
double counts_per_g(int range_g);

// reading_units = scale * reading_g + offset (per axis, same for all axes), for a nominal sensor.
struct UnitsAffine {
  double scale = 1.0;
  double offset = 0.0;
};
UnitsAffine units_from_g(InputUnits units, int range_g = 2, double gravity_mps2 = 9.80665);

// The exact correction (M = g S^-1 converted to the units, b = offset in the units) of a sensor
// whose reading in g is  S f + offset_g  (S: sensitivity, upper-triangular as the solver's frame
// convention needs; f: specific force in local g).
Calibration correction_for_error(const Eigen::Matrix3d& sensitivity,
                                 const Eigen::Vector3d& offset_g, InputUnits units, int range_g = 2,
                                 double gravity_mps2 = 9.80665);

// MPU6050 datasheet tolerances (product specification rev 3.4, accelerometer section).
struct Mpu6050Tolerance {
  double scale = 0.03;                            // sensitivity +-3 %
  double cross_axis = 0.02;                       // +-2 %
  Eigen::Vector3d offset_g{0.050, 0.050, 0.080};  // zero-g offset +-50/50/80 mg
  // Temperature terms, drawn only when `temperature` is set: zero-g level change +-35 mg (x, y)
  // and +-60 mg (z) over 0..70 C, sensitivity change +-0.02 %/C; reference temperature T0.
  bool temperature = false;
  Eigen::Vector3d offset_g_per_c{0.035 / 70.0, 0.035 / 70.0, 0.060 / 70.0};
  double scale_per_c = 0.0002;
  double reference_c = 25.0;
};

// A random MPU6050-like true error, each term uniform within the tolerance, as the correction
// in `units` (model kFull, sensor.kind "sim"). Deterministic from the seed; the temperature
// terms come from a stream of their own, so the other terms do not depend on whether they are
// drawn.
Calibration random_mpu6050_error(std::uint64_t seed, InputUnits units = InputUnits::kG,
                                 int range_g = 2, double gravity_mps2 = 9.80665,
                                 const Mpu6050Tolerance& tolerance = {});

struct SensorModelOptions {
  double noise_g = 0.0035;  // white noise per sample per axis (MPU6050 at 100 Hz: ~3.5 mg)
  int range_g = 2;          // for saturation (and the counts scale of kCounts / kRaw truths)
  bool quantize = true;     // round to integers for kCounts and kRaw
  bool saturate = true;     // clamp to the range: int16 for kCounts, [0, 65535] for kRaw,
                            // +-range_g (in the units) for kG and kMps2
};

class SensorModel {
 public:
  // Throws accelcal::Error if truth.matrix is not invertible or an option is out of range.
  SensorModel(Calibration truth, SensorModelOptions options = {});

  // The exact reading at temp_c (NaN: the truth's reference temperature), without noise,
  // quantisation or saturation.
  Eigen::Vector3d ideal_reading(const Eigen::Vector3d& specific_force_g, double temp_c) const;
  // A full measurement: plus noise drawn from `rng`, quantised and saturated as configured.
  // `saturated` (if given) is set to whether any axis was clamped.
  Eigen::Vector3d measure(const Eigen::Vector3d& specific_force_g, double temp_c, Random& rng,
                          bool* saturated = nullptr) const;

  const Calibration& truth() const { return truth_; }
  const SensorModelOptions& options() const { return options_; }

 private:
  Calibration truth_;
  SensorModelOptions options_;
  Eigen::Matrix3d reading_per_mps2_;  // M^-1
  double low_ = 0.0, high_ = 0.0;     // saturation limits in the units
};

}  // namespace accelcal::sim
