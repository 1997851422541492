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
#include "calib/solver.hpp"
#include "sim/random.hpp"
#include "sim/sensor_model.hpp"
#include "sim/temperature_profile.hpp"

namespace accelcal::calib {
namespace {

constexpr double kRateHz = 100.0;
constexpr double kNoiseG = 0.0035;

Calibration true_sensor(std::uint64_t seed) {
  sim::Mpu6050Tolerance tolerance;
  tolerance.temperature = true;
  return sim::random_mpu6050_error(seed, InputUnits::kG, 2, 9.80665, tolerance);
}

Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

// The solver's calibration from 12 random 3 s holds at temp_c.
Calibration calibrate_at(const Calibration& truth, double temp_c, std::uint64_t seed) {
  sim::SensorModelOptions so;
  so.quantize = false;
  so.saturate = false;
  const sim::SensorModel sensor(truth, so);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Orientation> holds;
  constexpr std::size_t n = 300;
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d p = sensor.ideal_reading(random_direction(rng), temp_c);
    Orientation o;
    for (int a = 0; a < 3; ++a)
      o.mean(a) = p(a) + kNoiseG / std::sqrt(static_cast<double>(n)) * g(rng);
    o.variance.setConstant(kNoiseG * kNoiseG);
    o.samples = n;
    o.segments = 1;
    o.temp_c = temp_c;
    holds.push_back(o);
  }
  const SolveResult r = solve(holds);
  EXPECT_TRUE(r.accepted) << r.reason;
  return r.calibration;
}

struct StillRun {
  std::vector<HealthReport> reports;
};

// `seconds` of the sensor still with `up` up, at the profile's temperature, its reading offset
// by drift_g(t) along gravity.
template <typename Drift>
StillRun lie_still(const Calibration& truth, const Calibration& cal, const Eigen::Vector3d& up,
                   const sim::TemperatureProfile& profile, double seconds, Drift drift_g,
                   std::uint64_t seed) {
  sim::SensorModelOptions so;
  so.noise_g = kNoiseG;
  const sim::SensorModel sensor(truth, so);
  sim::Random rng(seed);
  HealthMonitor monitor;
  monitor.set_calibration(cal);
  StillRun run;
  const auto samples = static_cast<std::size_t>(seconds * kRateHz);
  for (std::size_t i = 0; i < samples; ++i) {
    Sample s;
    s.t_s = static_cast<double>(i) / kRateHz;
    s.temp_c = profile.at(s.t_s);
    const Eigen::Vector3d p = sensor.measure(up, s.temp_c, rng);
    s.v = p + drift_g(s.t_s) * p.normalized();
    if (auto r = monitor.push(s))
      run.reports.push_back(*r);
  }
  return run;
}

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

}  // namespace
}  // namespace accelcal::calib
