// lib/sim plugged into the chip: the driver reads the operator's poses through the true error,
// and the adapter refuses a sensor model that would quantise or saturate twice.
#include <gtest/gtest.h>

#include <memory>

#include "accelcal/error.hpp"
#include "sensor/sim_physics.hpp"
#include "sensor_test_support.hpp"
#include "sim/script.hpp"

namespace accelcal::sensor {
namespace {

using testing::kMs;
using testing::kS;

sim::SensorModelOptions chip_model_options() {
  sim::SensorModelOptions o;
  o.quantize = false;
  o.saturate = false;
  return o;
}

TEST(SimPhysics, DriverReadsTheOperatorsPoseThroughTheTrueError) {
  // Face up for 4 s, then +x up: the driver's mean reading in each hold is the model's ideal
  // reading of that pose (noise averages out).
  sim::OperatorScript script;
  script.poses = sim::poses_from_directions({{0, 0, 1}, {1, 0, 0}}, 4.0, 1.0);
  auto op = std::make_shared<sim::Operator>(script);
  const Calibration truth = sim::random_mpu6050_error(7);
  sim::SensorModel model(truth, chip_model_options());
  const sim::SensorModel reference(truth, chip_model_options());

  testing::Rig rig({.rate_hz = 200, .accel_range_g = 4}, {},
                   [](std::int64_t) { return PhysicsSample{}; });
  rig.chip.set_physics(sim_physics(op, model, {.t0_ns = rig.clock.now_ns()}));
  const std::int64_t t0 = rig.clock.now_ns();
  ASSERT_TRUE(rig.start());
  rig.run_until(t0 + 9 * kS);

  struct Hold {
    double from_s, to_s;
    Eigen::Vector3d up;
  };
  for (const Hold& hold : {Hold{1.0, 3.5, {0, 0, 1}}, Hold{5.5, 8.5, {1, 0, 0}}}) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (const auto& s : rig.samples) {
      const double t = static_cast<double>(s.t_ns - t0) * 1e-9;
      if (t < hold.from_s || t > hold.to_s)
        continue;
      sum += to_sample(s).v;
      ++n;
    }
    ASSERT_GT(n, 300);
    const Eigen::Vector3d mean = sum / n;
    const Eigen::Vector3d expected =
        reference.ideal_reading(hold.up, op->temperature_c(hold.from_s));
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_NEAR(mean[axis], expected[axis], 1e-3) << "axis " << axis;
  }
  EXPECT_EQ(rig.driver.counters().dropped_samples, 0u);
}

TEST(SimPhysics, TemperatureRegisterFollowsThePowerOnProfileAndTheTruthDrifts) {
  // A ramp 20 -> 40 C over 20 s from power-on, a truth with datasheet temperature terms: the
  // driver reads the profile through TEMP_OUT and the still reading moves as the truth says.
  sim::OperatorScript script;
  script.poses = sim::poses_from_directions({{0, 0, 1}}, 30.0, 1.0);
  auto op = std::make_shared<sim::Operator>(script);
  sim::Mpu6050Tolerance tol;
  tol.temperature = true;
  const Calibration truth = sim::random_mpu6050_error(11, InputUnits::kG, 2, 9.80665, tol);
  const sim::SensorModel model(truth, chip_model_options());
  testing::Rig rig({.rate_hz = 100, .accel_range_g = 2}, {},
                   [](std::int64_t) { return PhysicsSample{}; });
  const std::int64_t t0 = rig.clock.now_ns();
  const sim::TemperatureProfile ramp{sim::TemperatureShape::kRamp, 20.0, 40.0, 300.0, 20.0};
  rig.chip.set_physics(sim_physics(
      op, model, {.t0_ns = t0, .noise_seed = 3, .temperature = ramp, .temperature_t0_ns = t0}));
  ASSERT_TRUE(rig.start());
  rig.run_until(t0 + 25 * kS);
  ASSERT_GT(rig.samples.size(), 2000u);
  auto mean_between = [&](double from_s, double to_s, double& temp) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double temp_sum = 0.0;
    int n = 0;
    for (const auto& s : rig.samples) {
      const double t = static_cast<double>(s.t_ns - t0) * 1e-9;
      if (t < from_s || t > to_s)
        continue;
      const Sample x = to_sample(s);
      sum += x.v;
      temp_sum += x.temp_c;
      ++n;
    }
    temp = temp_sum / n;
    return Eigen::Vector3d(sum / n);
  };
  double cold_c = 0.0, warm_c = 0.0;
  const Eigen::Vector3d cold = mean_between(0.0, 1.0, cold_c);
  const Eigen::Vector3d warm = mean_between(21.0, 25.0, warm_c);
  EXPECT_NEAR(cold_c, 20.5, 0.1);  // the mean over the first second of the ramp
  EXPECT_NEAR(warm_c, 40.0, 0.01);
  // The truth's own inverse at each temperature explains the readings (noise 3.5 mg / sqrt(n)).
  const Eigen::Vector3d g_up(0.0, 0.0, 9.80665);
  EXPECT_LT((truth.apply(warm, 40.0) - g_up).norm() / 9.80665, 1e-3);
  const Eigen::Vector3d drift = warm - cold;
  EXPECT_GT(drift.norm(), 1e-3) << "the datasheet's drift over 20 C is several mg";
}

TEST(SimPhysics, RefusesAModelThatQuantisesOrIsNotInG) {
  sim::OperatorScript script;
  script.poses = sim::six_face_poses();
  auto op = std::make_shared<sim::Operator>(script);
  EXPECT_THROW(sim_physics(op, sim::SensorModel(sim::random_mpu6050_error(1))), Error);
  EXPECT_THROW(sim_physics(op, sim::SensorModel(sim::random_mpu6050_error(1, InputUnits::kCounts),
                                                chip_model_options())),
               Error);
  EXPECT_THROW(
      sim_physics(nullptr, sim::SensorModel(sim::random_mpu6050_error(1), chip_model_options())),
      Error);
}

}  // namespace
}  // namespace accelcal::sensor
