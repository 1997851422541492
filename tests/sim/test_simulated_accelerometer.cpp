#include "sim/simulated_accelerometer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "accelcal/error.hpp"

namespace accelcal::sim {
namespace {

OperatorScript script(std::uint64_t seed) {
  OperatorScript s;
  s.poses = random_poses(5, seed);
  s.seed = seed;
  return s;
}

TEST(SimulatedAccelerometer, StreamCoversTheSessionAtTheRate) {
  SamplingOptions so;
  so.rate_hz = 200.0;
  so.t0_s = 1000.0;
  SimulatedAccelerometer acc(Operator(script(1)), SensorModel(random_mpu6050_error(1)), so);
  const double duration = acc.op().end_t_s();
  const std::vector<Sample> samples = acc.generate_all();
  EXPECT_EQ(samples.size(), static_cast<std::size_t>(std::ceil(duration * 200.0 - 1e-9)));
  EXPECT_DOUBLE_EQ(samples.front().t_s, 1000.0);
  EXPECT_NEAR(samples[1].t_s - samples[0].t_s, 1.0 / 200.0, 1e-12);
  EXPECT_NEAR(samples.front().temp_c, MotionOptions{}.temperature.start_c, 1e-9);
  EXPECT_TRUE(acc.finished());
  EXPECT_EQ(acc.index(), samples.size());
}

TEST(SimulatedAccelerometer, DeterministicFromTheSeeds) {
  SimulatedAccelerometer a(Operator(script(4)), SensorModel(random_mpu6050_error(4)));
  SimulatedAccelerometer b(Operator(script(4)), SensorModel(random_mpu6050_error(4)));
  SamplingOptions other;
  other.seed = 2;
  SimulatedAccelerometer c(Operator(script(4)), SensorModel(random_mpu6050_error(4)), other);
  bool noise_differs = false;
  for (int i = 0; i < 1000; ++i) {
    const Sample x = a.next();
    EXPECT_EQ(x.v, b.next().v);
    noise_differs |= x.v != c.next().v;
  }
  EXPECT_TRUE(noise_differs);
}

TEST(SimulatedAccelerometer, HoldMeansRecoverTheTruth) {
  SimulatedAccelerometer acc(Operator(script(6)),
                             SensorModel(random_mpu6050_error(6, InputUnits::kRaw)));
  const std::vector<Sample> samples = acc.generate_all();
  for (const StillInterval& s : acc.op().still_intervals()) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int n = 0;
    for (const Sample& x : samples)
      if (x.t_s >= s.start_t_s && x.t_s <= s.end_t_s) {
        mean += x.v;
        ++n;
      }
    ASSERT_GT(n, 100);
    const Eigen::Vector3d a = acc.truth().apply(mean / n) / acc.truth().gravity_mps2;
    // 3.5 mg noise over ~300 samples (0.2 mg) plus 1/16384 g quantisation.
    EXPECT_LT((a - s.up_sensor).norm(), 0.002);
  }
}

TEST(SimulatedAccelerometer, ClosedLoopFollowsRequests) {
  OperatorScript s = script(3);
  s.closed_loop = true;
  s.max_duration_s = 60.0;
  SimulatedAccelerometer acc(Operator(s), SensorModel(Calibration::nominal(InputUnits::kG)));
  while (acc.time_s() < 30.0)
    acc.next();
  const Eigen::Vector3d wanted = Eigen::Vector3d(0, 1, 1).normalized();
  ASSERT_TRUE(acc.request_pose(wanted));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  while (!acc.finished()) {
    const Sample x = acc.next();
    if (x.t_s > 35.0) {
      mean += x.v;
      ++n;
    }
  }
  EXPECT_LT((mean / n - wanted).norm(), 0.002);  // readings in g
  SimulatedAccelerometer endless(Operator([&] {
                                   OperatorScript e = s;
                                   e.max_duration_s = std::numeric_limits<double>::infinity();
                                   return e;
                                 }()),
                                 SensorModel(Calibration::nominal(InputUnits::kG)));
  EXPECT_THROW(endless.generate_all(), Error);
}

TEST(SimulatedAccelerometer, CountsSaturatedSamples) {
  OperatorScript s = script(2);
  s.motion.jolt_probability = 1.0;
  s.motion.jolt_peak_g = 3.0;  // beyond the 2 g range
  SimulatedAccelerometer acc(Operator(s),
                             SensorModel(random_mpu6050_error(2, InputUnits::kCounts, 2)));
  const std::vector<Sample> samples = acc.generate_all();
  EXPECT_GT(acc.saturated_samples(), 0u);
  for (const Sample& x : samples)
    EXPECT_LE(x.v.cwiseAbs().maxCoeff(), 32768.0);
}

}  // namespace
}  // namespace accelcal::sim
