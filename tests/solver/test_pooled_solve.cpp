// A session solved with the holds kept from earlier sessions (calib::solve_pooled, issue 12
// item 3): kept holds at another temperature that agree with the new session's own solution
// join it and give the temperature model; kept holds of a sensor whose offset has moved since
// (knocked) disagree beyond their spread and are dropped with the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "calib/error_metric.hpp"
#include "calib/pooled_solve.hpp"
#include "sim/sensor_model.hpp"
#include "sim_holds.hpp"
#include "temperature_session.hpp"

namespace accelcal::calib {
namespace {

TEST(PooledSolve, KeptHoldsAtAnotherTemperatureJoinAndGiveTheTemperatureModel) {
  const Calibration truth = test::temperature_sensor(3);
  std::mt19937_64 rng(3);
  const std::vector<Orientation> kept = test::temperature_session(truth, 20.0, 12, rng);
  const std::vector<Orientation> fresh = test::temperature_session(truth, 40.0, 12, rng);
  const PooledSolve pooled = solve_pooled(fresh, kept, SolverOptions{});
  ASSERT_TRUE(pooled.result.accepted) << pooled.result.reason;
  EXPECT_EQ(pooled.kept_used, kept.size());
  ASSERT_EQ(pooled.kept.size(), kept.size());
  for (const auto& v : pooled.kept)
    EXPECT_TRUE(v.used) << v.reason;
  const auto& t = pooled.result.calibration.temperature;
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(t->min_seen_c, 20.0, 1e-9);
  EXPECT_NEAR(t->max_seen_c, 40.0, 1e-9);
  // The pooled calibration is right at 30 C; the new session's alone is not as good there.
  const Calibration alone = solve(fresh, SolverOptions{}).calibration;
  const double pooled_mg = achieved_rms_error_mg(pooled.result.calibration, truth, 30.0);
  const double alone_mg = achieved_rms_error_mg(alone, truth, 30.0);
  // Every kept hold joined: the same as solving both sessions at once (one sensor, one seed:
  // about 0.6 mg here; the RMS over sensors is in test_temperature.cpp).
  std::vector<Orientation> both = fresh;
  both.insert(both.end(), kept.begin(), kept.end());
  EXPECT_TRUE(pooled.result.calibration.bias.isApprox(solve(both).calibration.bias, 1e-9));
  EXPECT_LT(pooled_mg, 1.0);
  EXPECT_LT(pooled_mg, alone_mg / 4.0);
  std::printf("30 C: pooled %.3f mg, new session alone %.3f mg\n", pooled_mg, alone_mg);
}

TEST(PooledSolve, KeptHoldsOfAKnockedSensorAreDroppedWithTheReason) {
  const Calibration before = test::temperature_sensor(5);
  Calibration after = before;
  after.bias += Eigen::Vector3d(0.030, -0.020, 0.025);  // the offset moved by ~40 mg
  std::mt19937_64 rng(5);
  const std::vector<Orientation> kept = test::temperature_session(before, 25.0, 12, rng);
  const std::vector<Orientation> fresh = test::temperature_session(after, 25.0, 12, rng);
  const PooledSolve pooled = solve_pooled(fresh, kept, SolverOptions{});
  ASSERT_TRUE(pooled.result.accepted) << pooled.result.reason;
  std::size_t dropped = 0;
  for (const auto& v : pooled.kept) {
    if (v.used)
      continue;
    ++dropped;
    EXPECT_NE(v.reason.find("knocked"), std::string::npos) << v.reason;
    EXPECT_GT(std::abs(v.residual_mg), kKeptHoldConsistencySigmas * v.spread_mg);
  }
  // Holds whose direction happens to be nearly orthogonal to the offset change may agree.
  EXPECT_GE(dropped, 9u);
  EXPECT_LT(achieved_rms_error_mg(pooled.result.calibration, after, 25.0), 1.0);
}

TEST(PooledSolve, WithoutKeptHoldsItIsTheSessionsOwnSolve) {
  const Calibration truth = test::temperature_sensor(7);
  std::mt19937_64 rng(7);
  const std::vector<Orientation> fresh = test::temperature_session(truth, 25.0, 9, rng);
  const PooledSolve pooled = solve_pooled(fresh, {}, SolverOptions{});
  const SolveResult alone = solve(fresh, SolverOptions{});
  EXPECT_TRUE(pooled.kept.empty());
  EXPECT_EQ(pooled.result.calibration.bias, alone.calibration.bias);
  EXPECT_EQ(pooled.result.calibration.matrix, alone.calibration.matrix);
}

}  // namespace
}  // namespace accelcal::calib
