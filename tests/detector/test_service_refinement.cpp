// In-service refinement (calib/service_refinement.hpp, issue 12 item 4) through the library
// pieces: a calibration made at 25 C, the sensor then lying still at 45 C. The health check's
// first still window there adds a temperature the kept holds lack; the re-solve from the kept
// holds plus it predicts less at 45 C, replaces the stored calibration, and is really better
// there against the simulator's truth. Windows that add nothing are not kept.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "calib/error_metric.hpp"
#include "calib/service_refinement.hpp"
#include "still_sensor.hpp"

namespace accelcal::calib {
namespace {

using namespace accelcal::calib::test;

// The truth's error along one direction at temp_c: | |a| - g | of the corrected reading, mg.
double error_along_mg(const Calibration& cal, const Calibration& truth, const Eigen::Vector3d& up,
                      double temp_c) {
  sim::SensorModelOptions so;
  so.quantize = false;
  so.saturate = false;
  const Eigen::Vector3d p = sim::SensorModel(truth, so).ideal_reading(up, temp_c);
  const double g = cal.gravity_mps2;
  return std::abs(cal.apply(p, temp_c).norm() - g) / g * 1000.0;
}

TEST(ServiceRefinement, AStillWindowAtANewTemperatureRefinesTheCalibrationThere) {
  RefineOptions o;
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    SCOPED_TRACE(seed);
    const Calibration truth = true_sensor(seed);
    std::vector<Orientation> kept = holds_at(truth, 25.0, seed);
    const SolveResult stored = solve(kept);
    ASSERT_TRUE(stored.accepted) << stored.reason;
    std::mt19937_64 rng(seed + 100);
    const Eigen::Vector3d up = random_direction(rng);
    const StillRun run = lie_still(
        truth, stored.calibration, up, sim::TemperatureProfile::constant(45.0), 35.0,
        [](double) { return 0.0; }, seed);
    ASSERT_GE(run.reports.size(), 2u);
    const Orientation& window = run.reports[0].hold;
    EXPECT_NEAR(window.temp_c, 45.0, 0.5);
    EXPECT_GT(window.samples, 900u);
    EXPECT_TRUE(adds_coverage(window, kept, o));
    kept.push_back(window);
    // The next window, same direction, same bucket: nothing new.
    EXPECT_FALSE(adds_coverage(run.reports[1].hold, kept, o));

    const SolveResult candidate = solve(kept);
    const RefineVerdict v = judge_refinement(candidate, stored.calibration, 45.0, o);
    EXPECT_TRUE(v.replace) << v.why;
    EXPECT_LT(v.candidate_mg, v.current_mg);
    // Against the truth: where the sensor lies the error falls to about the noise, and over
    // all directions at 45 C it does not grow.
    const double before_here = error_along_mg(stored.calibration, truth, up, 45.0);
    const double after_here = error_along_mg(candidate.calibration, truth, up, 45.0);
    const double before_all = achieved_rms_error_mg(stored.calibration, truth, 45.0);
    const double after_all = achieved_rms_error_mg(candidate.calibration, truth, 45.0);
    const double after_25 = achieved_rms_error_mg(candidate.calibration, truth, 25.0);
    const double before_25 = achieved_rms_error_mg(stored.calibration, truth, 25.0);
    std::printf(
        "seed %llu: predicted at 45 C %.2f -> %.2f mg; achieved here %.2f -> %.2f mg, all "
        "directions at 45 C %.2f -> %.2f mg, at 25 C %.3f -> %.3f mg\n",
        static_cast<unsigned long long>(seed), v.current_mg, v.candidate_mg, before_here,
        after_here, before_all, after_all, before_25, after_25);
    EXPECT_LT(after_here, 0.5);
    EXPECT_LT(after_all, before_all * 1.05);
    EXPECT_LT(after_25, before_25 * 1.5 + 0.05);
    EXPECT_LT(after_all, v.candidate_mg * 3.0);  // the new prediction stays honest
  }
}

TEST(ServiceRefinement, AKnownDirectionAtAKnownTemperatureAddsNothing) {
  RefineOptions o;
  const Calibration truth = true_sensor(7);
  const std::vector<Orientation> kept = holds_at(truth, 25.0, 7);
  Orientation same = kept[3];
  same.temp_c = 26.0;  // the same 25-30 C bucket
  EXPECT_FALSE(adds_coverage(same, kept, o));
  same.temp_c = 31.0;  // the next bucket
  EXPECT_TRUE(adds_coverage(same, kept, o));
  same.temp_c = std::numeric_limits<double>::quiet_NaN();  // unknown: in every bucket
  EXPECT_FALSE(adds_coverage(same, kept, o));
  // 15 degrees from kept[3] (distinct_angle_deg 10): new at 25 C unless another kept hold is near.
  Orientation turned = kept[3];
  const Eigen::Vector3d axis = turned.mean.unitOrthogonal();
  turned.mean = Eigen::AngleAxisd(15.0 * std::numbers::pi / 180.0, axis) * turned.mean;
  bool near_other = false;
  for (const Orientation& k : kept)
    near_other |=
        k.mean.normalized().dot(turned.mean.normalized()) > std::cos(10.0 * std::numbers::pi / 180);
  EXPECT_EQ(adds_coverage(turned, kept, o), !near_other);
  EXPECT_EQ(temperature_bucket(24.9, 5.0), 4);
  EXPECT_EQ(temperature_bucket(25.0, 5.0), 5);
  EXPECT_EQ(temperature_bucket(-0.1, 5.0), -1);
}

TEST(ServiceRefinement, ACandidateThatIsNotClearlyBetterOrFailedTheGateIsRefused) {
  RefineOptions o;
  const Calibration truth = true_sensor(8);
  const SolveResult stored = solve(holds_at(truth, 25.0, 8));
  ASSERT_TRUE(stored.accepted);
  // The same solution again: not 10 % lower.
  RefineVerdict v = judge_refinement(stored, stored.calibration, 25.0, o);
  EXPECT_FALSE(v.replace);
  EXPECT_NE(v.why.find("not 10 % lower"), std::string::npos) << v.why;
  SolveResult refused = stored;
  refused.accepted = false;
  refused.reason = "residual too large";
  v = judge_refinement(refused, stored.calibration, 25.0, o);
  EXPECT_FALSE(v.replace);
  EXPECT_NE(v.why.find("residual too large"), std::string::npos) << v.why;
  // A candidate predicting beyond the configured gate.
  o.max_predicted_error_mg = 1e-6;
  v = judge_refinement(stored, Calibration::nominal(InputUnits::kG), 25.0, o);
  EXPECT_FALSE(v.replace);
  EXPECT_NE(v.why.find("max_predicted_error_mg"), std::string::npos) << v.why;
}

}  // namespace
}  // namespace accelcal::calib
