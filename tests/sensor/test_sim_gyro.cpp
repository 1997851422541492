// The simulated chip's gyro: the operator's true rotation through a true MPU6050-like gyro error
// and white noise, read by the real driver from 14-byte FIFO frames; the offline gyro solve
// (calib::solve_gyro) recovers that error from a 12-pose session (issue 14's target: scale and
// misalignment within 0.1 %, bias within 0.01 deg/s).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <vector>

#include "calib/gyro_calibration.hpp"
#include "calib/rate_integrator.hpp"
#include "sensor/sim_physics.hpp"
#include "sensor_test_support.hpp"
#include "sim/gyro_model.hpp"
#include "sim/script.hpp"

namespace accelcal::sensor {
namespace {

using testing::kS;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kRangeDps = 500;  // 180-degree turns in 1.5 s peak at 225 deg/s: 250 may clip
constexpr double kCountsPerDps = 65.5;

sim::SensorModelOptions chip_model_options() {
  sim::SensorModelOptions o;
  o.quantize = false;
  o.saturate = false;
  return o;
}

// One simulated session read through the driver: time stamps, accel samples, gyro counts.
struct Session {
  std::shared_ptr<sim::Operator> op;
  Calibration acc_truth;
  GyroCalibration gyro_truth;
  std::int64_t t0_ns = 0;
  std::vector<double> t_s;
  std::vector<Sample> acc;
  std::vector<Eigen::Vector3d> rates;  // counts
  std::uint64_t dropped = 0;
};

Session run_session(std::uint64_t seed, int rate_hz, const sim::MotionOptions& motion) {
  Session s;
  sim::OperatorScript script;
  script.poses = sim::random_poses(12, seed, 3.0, 1.5);
  script.motion = motion;
  script.seed = seed;
  s.op = std::make_shared<sim::Operator>(script);
  s.acc_truth = sim::random_mpu6050_error(seed);
  s.gyro_truth = sim::random_mpu6050_gyro_error(seed);
  testing::Rig rig(
      {.rate_hz = rate_hz, .accel_range_g = 2, .gyro_range_dps = kRangeDps, .fifo_gyro = true}, {},
      [](std::int64_t) { return PhysicsSample{}; });
  EXPECT_TRUE(rig.start());
  s.t0_ns = rig.clock.now_ns();
  rig.chip.set_physics(
      sim_physics(s.op, sim::SensorModel(s.acc_truth, chip_model_options()),
                  {.t0_ns = s.t0_ns, .noise_seed = seed, .gyro = sim::GyroModel(s.gyro_truth)}));
  rig.samples.clear();
  rig.run_until(s.t0_ns + static_cast<std::int64_t>((s.op->end_t_s() + 0.5) * 1e9));
  for (const RawSample& r : rig.samples) {
    EXPECT_TRUE(r.has_gyro);
    s.t_s.push_back(static_cast<double>(r.t_ns - s.t0_ns) * 1e-9);
    s.acc.push_back(to_sample(r));
    s.rates.emplace_back(r.gyro_counts[0], r.gyro_counts[1], r.gyro_counts[2]);
  }
  s.dropped = rig.driver.counters().dropped_samples;
  return s;
}

// The true still intervals (less a margin at each end) as gravity-direction holds.
std::vector<calib::GyroHold> true_holds(const Session& s) {
  std::vector<calib::GyroHold> holds;
  for (const sim::StillInterval& still : s.op->still_intervals()) {
    std::size_t first = s.t_s.size(), last = 0;
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      if (s.t_s[i] >= still.start_t_s + 0.2 && s.t_s[i] <= still.end_t_s - 0.2) {
        first = std::min(first, i);
        last = i;
      }
    }
    if (first < last)
      holds.push_back(calib::make_gyro_hold(s.acc, first, last, s.acc_truth));
  }
  return holds;
}

TEST(SimGyro, StillReadingIsTheTrueZeroRateOffsetWithTheDatasheetNoise) {
  // Lying still: the mean reading is the truth's bias; the per-sample spread is the noise
  // density scaled by the sample rate (0.005 deg/s/sqrt(Hz) at 200 Hz: 0.0707 deg/s).
  const Session s = run_session(5, 200, sim::MotionOptions::table());
  const calib::GyroHold first = true_holds(s).front();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  const double n = static_cast<double>(first.last - first.first + 1);
  for (std::size_t i = first.first; i <= first.last; ++i) {
    const Eigen::Vector3d dps = s.rates[i] / kCountsPerDps;
    sum += dps;
    sum2 += dps.cwiseProduct(dps);
  }
  const Eigen::Vector3d mean = sum / n;
  for (int axis = 0; axis < 3; ++axis) {
    const double sd = std::sqrt(sum2[axis] / n - mean[axis] * mean[axis]);
    EXPECT_NEAR(sd, 0.005 * std::sqrt(200.0), 0.1 * 0.005 * std::sqrt(200.0)) << "axis " << axis;
    EXPECT_NEAR(mean[axis], s.gyro_truth.bias[axis], 4.0 * sd / std::sqrt(n)) << "axis " << axis;
    EXPECT_GT(std::abs(s.gyro_truth.bias[axis]), 0.0);
    EXPECT_LE(std::abs(s.gyro_truth.bias[axis]), 20.0);
  }
}

TEST(SimGyro, TrueErrorIsWithinTheDatasheetAndDependsOnTheSeed) {
  const GyroCalibration a = sim::random_mpu6050_gyro_error(1);
  const GyroCalibration b = sim::random_mpu6050_gyro_error(2);
  EXPECT_GT((a.matrix - b.matrix).norm() / kDeg, 1e-3);
  const Eigen::Matrix3d sensitivity = (a.matrix / kDeg).inverse();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double e = sensitivity(r, c) - (r == c ? 1.0 : 0.0);
      EXPECT_LE(std::abs(e), r == c ? 0.03 : 0.02) << r << "," << c;
      EXPECT_GT(std::abs(e), 0.0) << r << "," << c;
    }
  }
}

TEST(SimGyro, PerfectRatesCarryOneHoldsGravityOntoTheNext) {
  // The true rate integrated over each turn (the integrator the solver uses, 1 kHz) carries the
  // specific force's direction at a time in one hold onto its direction at a time in the next,
  // wobble included (2 degrees here: leaving its rotation out would show as degrees).
  sim::OperatorScript script;
  script.poses = sim::random_poses(6, 9, 2.0, 1.0);
  script.motion = sim::MotionOptions::hand_held();
  script.motion.wobble_deg = 2.0;
  script.motion.tremor_g = 0.0;     // linear: no rotation, but it would move the direction
  script.motion.turn_peak_g = 0.0;  // the same
  script.seed = 9;
  const sim::Operator op(script);
  const double dt = 1e-3;
  std::vector<double> t;
  std::vector<Eigen::Vector3d> w;
  for (double x = 0.0; x < op.end_t_s(); x += dt) {
    t.push_back(x);
    w.push_back(op.angular_rate_rad_s(x));
  }
  ASSERT_EQ(op.holds().size(), 6u);
  for (std::size_t k = 0; k + 1 < op.holds().size(); ++k) {
    const auto from = static_cast<std::size_t>(std::lround((op.holds()[k].end_t_s - 0.5) / dt));
    const auto to = static_cast<std::size_t>(std::lround((op.holds()[k + 1].start_t_s + 0.5) / dt));
    const calib::IntegratedRotation r = calib::integrate_rates(
        t, w, from, to, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), false);
    const Eigen::Vector3d predicted = r.rotation.transpose() * op.specific_force_g(t[from]);
    const Eigen::Vector3d measured = op.specific_force_g(t[to]);
    const double angle_deg =
        std::atan2(predicted.cross(measured).norm(), predicted.dot(measured)) / kDeg;
    EXPECT_LT(angle_deg, 1e-3) << "turn " << k;
  }
}

struct Figures {
  double matrix_error = 0.0;  // max |N_est - N_true|, N = M / nominal scale
  double bias_error_dps = 0.0;
  double residual_rms_deg = 0.0;
};

Figures solve_and_compare(const Session& s) {
  EXPECT_EQ(s.dropped, 0u);
  const std::vector<calib::GyroHold> holds = true_holds(s);
  EXPECT_EQ(holds.size(), 12u);
  calib::GyroSolverOptions o;
  o.units = GyroUnits::kCounts;
  o.range_dps = kRangeDps;
  const calib::GyroSolveResult r = calib::solve_gyro(s.t_s, s.rates, holds, o);
  EXPECT_TRUE(r.accepted) << r.reason;
  // The truth in counts: w = M_dps (counts / 65.5 - b_dps) = (M_dps / 65.5) (counts - 65.5 b).
  const double nominal = calib::nominal_gyro_scale(GyroUnits::kCounts, kRangeDps);
  const Eigen::Matrix3d n_true = s.gyro_truth.matrix / kCountsPerDps / nominal;
  const Eigen::Matrix3d n_est = r.calibration.matrix / nominal;
  Figures f;
  f.matrix_error = (n_est - n_true).cwiseAbs().maxCoeff();
  f.bias_error_dps = (r.calibration.bias / kCountsPerDps - s.gyro_truth.bias).cwiseAbs().maxCoeff();
  f.residual_rms_deg = r.calibration.quality.residual_rms_deg;
  return f;
}

TEST(SimGyro, OfflineSolveRecoversTheTrueGyroFromTwelvePoses) {
  // Seen on this tree: table 0.9-4.3e-4 and 0.0005-0.0022 deg/s; hand-held 3.5-8.5e-4 (the
  // wobble moves gravity within a hold while the solver takes the hold's mean direction at its
  // ends) and 0.0004-0.0022 deg/s.
  struct Motion {
    const char* name;
    sim::MotionOptions options;
  };
  for (const Motion& motion : {Motion{"table", sim::MotionOptions::table()},
                               Motion{"hand-held", sim::MotionOptions::hand_held()}}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      for (int rate_hz : {200, 1000}) {
        const Session s = run_session(seed, rate_hz, motion.options);
        const Figures f = solve_and_compare(s);
        EXPECT_LT(f.matrix_error, 1e-3)
            << motion.name << " seed " << seed << " at " << rate_hz << " Hz";
        EXPECT_LT(f.bias_error_dps, 0.01)
            << motion.name << " seed " << seed << " at " << rate_hz << " Hz";
        std::printf(
            "%-9s seed %llu %4d Hz: matrix error %.2e, bias error %.5f deg/s, residual %.4f deg\n",
            motion.name, static_cast<unsigned long long>(seed), rate_hz, f.matrix_error,
            f.bias_error_dps, f.residual_rms_deg);
      }
    }
  }
}

}  // namespace
}  // namespace accelcal::sensor
