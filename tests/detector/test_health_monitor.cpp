// In-service health (calib::HealthMonitor, issue 12 item 4), faster than real time through the
// library pieces: the simulated MPU6050 lies still in one pose at 100 Hz, corrected by a
// calibration the solver made from simulated holds at 25 C.
//  - Its true offset drifts by 20 mg along gravity: the verdict leaves ok within 60 s of the
//    drift crossing 3x the expected spread, and says recalibrate before the drift ends.
//  - One hour warming 25 -> 32 C with datasheet temperature coefficients and no drift: never
//    recalibrate (the calibration's prediction at the temperature covers its error).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "calib/error_metric.hpp"
#include "calib/health_monitor.hpp"
#include "still_sensor.hpp"

namespace accelcal::calib {
namespace {

using namespace accelcal::calib::test;

TEST(HealthMonitor, LeavesOkWithinAMinuteOfADriftCrossingThreeSpreads) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const Calibration truth = true_sensor(seed);
    const Calibration cal = calibrate_at(truth, 25.0, seed);
    std::mt19937_64 rng(seed + 100);
    const Eigen::Vector3d up = random_direction(rng);
    // 20 mg along gravity, linearly over 10 minutes from t = 120 s.
    constexpr double kStart = 120.0, kRamp = 600.0, kDrift = 0.020;
    const auto drift = [&](double t) {
      return kDrift * std::clamp((t - kStart) / kRamp, 0.0, 1.0);
    };
    const StillRun run =
        lie_still(truth, cal, up, sim::TemperatureProfile::constant(25.0), 900.0, drift, seed);
    ASSERT_GT(run.reports.size(), 80u);
    // Before the drift: the expected spread the crossing is measured against.
    std::vector<double> spreads;
    for (const auto& r : run.reports) {
      if (r.t_s < kStart) {
        spreads.push_back(r.spread_mg);
        EXPECT_NE(r.verdict, HealthVerdict::kRecalibrate) << r.why;
      }
    }
    ASSERT_FALSE(spreads.empty());
    std::sort(spreads.begin(), spreads.end());
    const double spread = spreads[spreads.size() / 2];
    const double t_cross = kStart + 3.0 * spread / (kDrift * 1000.0) * kRamp;
    double t_left = -1.0, t_recal = -1.0;
    for (const auto& r : run.reports) {
      if (r.t_s >= t_cross && t_left < 0.0 && r.verdict != HealthVerdict::kOk)
        t_left = r.t_s;
      if (r.t_s >= kStart && t_recal < 0.0 && r.verdict == HealthVerdict::kRecalibrate)
        t_recal = r.t_s;
    }
    std::printf(
        "seed %llu: spread %.3f mg, crossing 3x at %.0f s, left ok at %.0f s (+%.0f s), "
        "recalibrate at %.0f s\n",
        static_cast<unsigned long long>(seed), spread, t_cross, t_left, t_left - t_cross, t_recal);
    ASSERT_GT(t_left, 0.0) << "never left ok";
    EXPECT_LE(t_left - t_cross, 60.0);
    EXPECT_GT(t_recal, 0.0) << "a 20 mg drift never said recalibrate";
    EXPECT_LT(t_recal, kStart + kRamp);
  }
}

TEST(HealthMonitor, NoFalseRecalibrateInAnHourOfWarmingUp) {
  for (std::uint64_t seed : {4, 5, 6}) {
    const Calibration truth = true_sensor(seed);
    const Calibration cal = calibrate_at(truth, 25.0, seed);
    std::mt19937_64 rng(seed + 100);
    const Eigen::Vector3d up = random_direction(rng);
    sim::TemperatureProfile warm_up;  // 25 -> 32 C, tau 300 s
    const StillRun run = lie_still(
        truth, cal, up, warm_up, 3600.0, [](double) { return 0.0; }, seed);
    ASSERT_GT(run.reports.size(), 300u);
    std::size_t degraded = 0, recalibrate = 0;
    for (const auto& r : run.reports) {
      degraded += r.verdict == HealthVerdict::kDegraded;
      recalibrate += r.verdict == HealthVerdict::kRecalibrate;
      EXPECT_NE(r.verdict, HealthVerdict::kRecalibrate) << "at " << r.t_s << " s: " << r.why;
      EXPECT_TRUE(std::isfinite(r.temp_c));
      EXPECT_GT(r.predicted_error_mg, 0.0);
    }
    std::printf("seed %llu: %zu checks, %zu degraded, %zu recalibrate; last: %s\n",
                static_cast<unsigned long long>(seed), run.reports.size(), degraded, recalibrate,
                run.reports.back().why.c_str());
  }
}

TEST(HealthMonitor, WithoutACalibrationItSaysRecalibrateAndWhileMovingNothing) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, kNoiseG);
  const auto noisy = [&](Eigen::Vector3d v) {
    return Eigen::Vector3d(v.x() + noise(rng), v.y() + noise(rng), v.z() + noise(rng));
  };
  HealthMonitor monitor;
  std::size_t reports = 0;
  for (int i = 0; i < 2000; ++i) {
    Sample s;
    s.t_s = i / kRateHz;
    s.v = noisy(Eigen::Vector3d(0.01, 0.02, 1.03));
    s.temp_c = 30.0;
    if (auto r = monitor.push(s)) {
      ++reports;
      EXPECT_EQ(r->verdict, HealthVerdict::kRecalibrate);
      EXPECT_NE(r->why.find("no calibration"), std::string::npos) << r->why;
    }
  }
  EXPECT_GE(reports, 1u);
  // Turning all the time: no still window, no check.
  HealthMonitor moving;
  moving.set_calibration(Calibration::nominal(InputUnits::kG));
  for (int i = 0; i < 6000; ++i) {
    Sample s;
    s.t_s = i / kRateHz;
    const double a = 0.5 * s.t_s;  // 0.5 rad/s
    s.v = noisy(Eigen::Vector3d(std::sin(a), 0.0, std::cos(a)));
    EXPECT_FALSE(moving.push(s).has_value()) << "at " << s.t_s;
  }
}

// A tilt-limited carrier's calibration predicts far more over all directions (the priors' error
// where it never points) than over those it rests in: the check uses the latter, so a good
// calibration is ok, not degraded by max_predicted_error_mg.
TEST(HealthMonitor, ATiltLimitedCarrierIsJudgedByThePredictionWhereItCanRest) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, kNoiseG);
  Calibration cal = Calibration::nominal(InputUnits::kG);
  cal.quality.predicted_rms_error_mg = 40.0;  // above max_predicted_error_mg (10)
  cal.reachable = ReachableDirections{15.0, Eigen::Vector3d::UnitZ(), 0.8};
  HealthMonitor monitor;
  monitor.set_calibration(cal);
  std::size_t reports = 0;
  for (int i = 0; i < 2000; ++i) {
    Sample s;
    s.t_s = i / kRateHz;
    s.v = Eigen::Vector3d(0.1 + noise(rng), noise(rng), std::sqrt(1.0 - 0.01) + noise(rng));
    s.temp_c = 30.0;
    if (auto r = monitor.push(s)) {
      ++reports;
      EXPECT_EQ(r->verdict, HealthVerdict::kOk) << r->why;
      EXPECT_DOUBLE_EQ(r->predicted_error_mg, 0.8);
    }
  }
  EXPECT_GE(reports, 1u);
  cal.reachable.reset();  // the same calibration for every direction: degraded by its prediction
  monitor.set_calibration(cal);
  std::size_t degraded = 0;
  for (int i = 2000; i < 4000; ++i) {
    Sample s;
    s.t_s = i / kRateHz;
    s.v = Eigen::Vector3d(0.1 + noise(rng), noise(rng), std::sqrt(1.0 - 0.01) + noise(rng));
    s.temp_c = 30.0;
    if (auto r = monitor.push(s)) {
      degraded += r->verdict == HealthVerdict::kDegraded ? 1 : 0;
      EXPECT_NE(r->why.find("predicted error 40.00 mg"), std::string::npos) << r->why;
    }
  }
  EXPECT_GE(degraded, 1u);
}

// Issue 14 item 4: with the gyro's corrected rates pushed beside the samples, each window
// reports their mean, the zero-rate offset the gyro calibration leaves (its drift while still).
TEST(HealthMonitor, WithRatesEachWindowReportsTheirMeanAndWithoutNone) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Eigen::Vector3d offset(1e-3, -2e-3, 5e-4);  // rad/s left after calibration
  HealthMonitor with_rates, without;
  with_rates.set_calibration(Calibration::nominal(InputUnits::kG));
  without.set_calibration(Calibration::nominal(InputUnits::kG));
  std::size_t reports = 0;
  for (int i = 0; i < 3000; ++i) {
    Sample s;
    s.t_s = i / kRateHz;
    s.v = Eigen::Vector3d(0.0, 0.0, 1.0) +
          kNoiseG * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    s.temp_c = 25.0;
    // 0.005 deg/s/sqrt(Hz) at 100 Hz: 8.7e-4 rad/s per sample.
    const Eigen::Vector3d w = offset + 8.7e-4 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (auto r = with_rates.push(s, &w)) {
      ++reports;
      for (int axis = 0; axis < 3; ++axis)
        EXPECT_NEAR(r->rate_mean[axis], offset[axis], 1.5e-4) << "axis " << axis;  // ~5 sigma
    }
    if (auto r = without.push(s)) {
      EXPECT_FALSE(r->rate_mean.allFinite());
    }
  }
  EXPECT_GE(reports, 2u);
}

}  // namespace
}  // namespace accelcal::calib
