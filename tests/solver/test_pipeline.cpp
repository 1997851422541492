// End to end on a simulated stream: lib/sim's operator and MPU6050 error model, the static
// detector, one orientation per hold, the solver. The achieved error over the sphere against
// the simulated truth must agree with the solver's own prediction.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "calib/error_metric.hpp"
#include "calib/solver.hpp"
#include "calib/static_detector.hpp"
#include "sim/simulated_accelerometer.hpp"

namespace accelcal::calib {
namespace {

TEST(Pipeline, SimulatedSessionMeetsItsPrediction) {
  double achieved_ss = 0.0, predicted_ss = 0.0;
  constexpr int kRuns = 4;
  for (std::uint64_t seed = 1; seed <= kRuns; ++seed) {
    sim::OperatorScript script;
    script.poses = sim::random_poses(14, seed);
    script.seed = seed;
    sim::SimulatedAccelerometer acc(sim::Operator(script),
                                    sim::SensorModel(sim::random_mpu6050_error(seed)));
    StaticDetector detector;
    std::vector<Orientation> holds;
    auto take = [&](const std::optional<Segment>& s) {
      if (!s)
        return;
      Orientation o;
      o.mean = s->mean;
      o.variance = s->variance;
      o.samples = s->count;
      o.segments = 1;
      holds.push_back(o);
    };
    while (!acc.finished())
      take(detector.push(acc.next()));
    take(detector.flush());
    ASSERT_GE(holds.size(), 12u) << "seed " << seed;

    const SolveResult r = solve(holds);
    ASSERT_TRUE(r.accepted) << r.reason;
    const double achieved = achieved_rms_error_mg(r.calibration, acc.truth());
    const double predicted = r.calibration.quality.predicted_rms_error_mg;
    std::printf("seed %llu: %zu holds, achieved %.3f mg, predicted %.3f mg\n",
                static_cast<unsigned long long>(seed), holds.size(), achieved, predicted);
    EXPECT_LT(achieved, 3.0) << "seed " << seed;
    achieved_ss += achieved * achieved;
    predicted_ss += predicted * predicted;
  }
  // Over the runs, the prediction is honest: neither far too optimistic nor too pessimistic.
  const double ratio = std::sqrt(achieved_ss / predicted_ss);
  EXPECT_LT(ratio, 2.0);
  EXPECT_GT(ratio, 0.4);
}

}  // namespace
}  // namespace accelcal::calib
