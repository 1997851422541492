#include "sim/sensor_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>

#include "accelcal/error.hpp"

namespace accelcal::sim {
namespace {

constexpr InputUnits kAllUnits[] = {InputUnits::kG, InputUnits::kMps2, InputUnits::kCounts,
                                    InputUnits::kRaw};

TEST(SensorModel, TheTruthCorrectsTheIdealReadingExactly) {
  for (const InputUnits units : kAllUnits) {
    const Calibration truth = random_mpu6050_error(5, units, 4);
    const SensorModel model(truth);
    for (const Eigen::Vector3d& f : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.6, -0.8, 0.0),
                                     Eigen::Vector3d(-0.3, 0.2, -0.93)}) {
      const Eigen::Vector3d a = truth.apply(model.ideal_reading(f, 25.0));
      EXPECT_LT((a - truth.gravity_mps2 * f).norm(), 1e-9) << to_string(units);
    }
  }
}

TEST(SensorModel, RandomErrorsStayWithinDatasheetTolerance) {
  const Mpu6050Tolerance tol;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const Calibration c = random_mpu6050_error(seed, InputUnits::kG);
    EXPECT_EQ(c.matrix(1, 0), 0.0);
    EXPECT_EQ(c.matrix(2, 0), 0.0);
    EXPECT_EQ(c.matrix(2, 1), 0.0);
    const Eigen::Matrix3d s = c.gravity_mps2 * c.matrix.inverse();  // reading_g = S f + b
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(s(i, i) - 1.0), tol.scale);
      EXPECT_LE(std::abs(c.bias[i]), tol.offset_g[i]);
      for (int j = i + 1; j < 3; ++j)
        EXPECT_LE(std::abs(s(i, j)), tol.cross_axis + 1e-12);
    }
  }
  EXPECT_NE(random_mpu6050_error(1).bias, random_mpu6050_error(2).bias);
  EXPECT_EQ(random_mpu6050_error(1).bias, random_mpu6050_error(1).bias);
}

TEST(SensorModel, UnitsOfAPerfectSensor) {
  EXPECT_DOUBLE_EQ(counts_per_g(2), 16384.0);
  EXPECT_DOUBLE_EQ(counts_per_g(16), 2048.0);
  EXPECT_THROW(counts_per_g(3), Error);
  const Calibration raw = correction_for_error(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
                                               InputUnits::kRaw, 2);
  EXPECT_EQ(raw.bias, Eigen::Vector3d::Constant(32768.0));
  EXPECT_NEAR(raw.matrix(0, 0), 9.80665 / 16384.0, 1e-15);
  const Calibration mps2 =
      correction_for_error(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), InputUnits::kMps2);
  EXPECT_TRUE(mps2.matrix.isApprox(Eigen::Matrix3d::Identity()));
}

TEST(SensorModel, NoiseHasTheRequestedSigma) {
  const SensorModel model(Calibration::nominal(InputUnits::kG));
  Random rng(3);
  const int n = 100000;
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d =
        model.measure(Eigen::Vector3d::UnitZ(), 25.0, rng) - Eigen::Vector3d::UnitZ();
    sum_sq += d.cwiseProduct(d);
  }
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(std::sqrt(sum_sq[axis] / n), 0.0035, 0.0035 * 5 / std::sqrt(2.0 * n));
}

TEST(SensorModel, QuantisesAndSaturatesCounts) {
  SensorModelOptions o;
  o.noise_g = 0.0;
  const SensorModel model(correction_for_error(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
                                               InputUnits::kCounts, 2),
                          o);
  Random rng(1);
  bool saturated = false;
  const Eigen::Vector3d p = model.measure({0.5, 2.5, -3.0}, 25.0, rng, &saturated);
  EXPECT_TRUE(saturated);
  EXPECT_EQ(p, Eigen::Vector3d(8192.0, 32767.0, -32768.0));
  const Eigen::Vector3d q = model.measure({1e-5, 0.0, 1.0}, 25.0, rng, &saturated);
  EXPECT_FALSE(saturated);
  EXPECT_EQ(q[0], std::round(1e-5 * 16384.0));
}

TEST(SensorModel, TemperatureTermsOfTheTruthAreInvertedExactly) {
  for (const InputUnits units : {InputUnits::kG, InputUnits::kMps2, InputUnits::kCounts}) {
    Mpu6050Tolerance tol;
    tol.temperature = true;
    const Calibration truth = random_mpu6050_error(7, units, 2, 9.81, tol);
    ASSERT_TRUE(truth.temperature.has_value());
    const SensorModel model(truth, {.noise_g = 0.0, .quantize = false, .saturate = false});
    const Eigen::Vector3d f = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    for (const double temp : {-10.0, 25.0, 60.0}) {
      const Eigen::Vector3d p = model.ideal_reading(f, temp);
      EXPECT_LT((truth.apply(p, temp) - 9.81 * f).norm(), 1e-9) << temp;
    }
    // Temperature changes the reading; at the reference (or unknown) it is the plain truth.
    const Eigen::Vector3d warm = model.ideal_reading(f, 60.0);
    const Eigen::Vector3d ref = model.ideal_reading(f, truth.temperature->reference_c);
    EXPECT_GT(std::abs(truth.apply(warm).norm() - 9.81), 1e-4);
    EXPECT_EQ(model.ideal_reading(f, std::nan("")), ref);
  }
}

TEST(SensorModel, TemperatureCoefficientsAreDrawnWithinTheDatasheet) {
  Mpu6050Tolerance tol;
  tol.temperature = true;
  Eigen::Vector3d largest_offset = Eigen::Vector3d::Zero();
  double largest_scale = 0.0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const Calibration truth = random_mpu6050_error(seed, InputUnits::kG, 2, 9.80665, tol);
    const TemperatureModel& t = *truth.temperature;
    EXPECT_EQ(t.reference_c, 25.0);
    largest_offset = largest_offset.cwiseMax(t.bias_per_c.cwiseAbs());
    largest_scale = std::max(largest_scale, t.scale_per_c.cwiseAbs().maxCoeff());
    // The other terms do not depend on whether temperature terms are drawn.
    const Calibration plain = random_mpu6050_error(seed, InputUnits::kG);
    EXPECT_EQ(plain.matrix, truth.matrix);
    EXPECT_FALSE(plain.temperature.has_value());
  }
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LE(largest_offset[axis], tol.offset_g_per_c[axis]);
    EXPECT_GT(largest_offset[axis], 0.8 * tol.offset_g_per_c[axis]);  // spread over the range
  }
  EXPECT_LE(largest_scale, tol.scale_per_c);
  EXPECT_GT(largest_scale, 0.8 * tol.scale_per_c);
}

TEST(SensorModel, RejectsASingularTruth) {
  Calibration c;
  c.matrix.setZero();
  EXPECT_THROW(SensorModel{c}, Error);
}

}  // namespace
}  // namespace accelcal::sim
