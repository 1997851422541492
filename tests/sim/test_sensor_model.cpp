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

TEST(SensorModel, TemperatureShiftsOffsetAndScale) {
  SensorModelOptions o;
  o.offset_tempco_g_per_c = {0.0, 0.0, 0.0005};
  o.scale_tempco_per_c = 0.0002;
  const SensorModel model(Calibration::nominal(InputUnits::kG), o);
  const Eigen::Vector3d cold = model.ideal_reading(Eigen::Vector3d::UnitZ(), 25.0);
  const Eigen::Vector3d warm = model.ideal_reading(Eigen::Vector3d::UnitZ(), 35.0);
  EXPECT_NEAR(warm.z() - cold.z(), 10 * 0.0005 + 10 * 0.0002, 1e-12);
  EXPECT_EQ(model.ideal_reading(Eigen::Vector3d::UnitZ(), std::nan("")), cold);
}

TEST(SensorModel, RejectsASingularTruth) {
  Calibration c;
  c.matrix.setZero();
  EXPECT_THROW(SensorModel{c}, Error);
}

}  // namespace
}  // namespace accelcal::sim
