// calib::stored_uncertainty rebuilds the solver's uncertainty from what a calibration file
// stores: every figure it gives must equal the solver's own (which saw the internal
// parameters), also after the calibration went through its JSON text, in any input units.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "calib/error_metric.hpp"
#include "calib/next_best.hpp"
#include "calib/solver.hpp"
#include "calib/stored_uncertainty.hpp"
#include "io/calibration_json.hpp"
#include "sim_holds.hpp"

namespace accelcal::calib {
namespace {

struct Case {
  Model model;
  InputUnits units;
  int holds;
};

class StoredUncertaintyTest : public ::testing::TestWithParam<Case> {
 protected:
  SolveResult solve_case(const Case& c, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    const test::Truth truth = test::random_mpu6050(rng);
    std::vector<Orientation> holds;
    // g: as read; counts: 16384 per g; raw: offset-binary counts (no known zero).
    const double scale = c.units == InputUnits::kG ? 1.0 : 16384.0;
    const Eigen::Vector3d offset =
        c.units == InputUnits::kRaw ? Eigen::Vector3d::Constant(32768.0) : Eigen::Vector3d::Zero();
    for (int i = 0; i < c.holds; ++i)
      holds.push_back(test::make_hold(truth, test::random_direction(rng), {}, rng, scale, offset));
    SolverOptions o;
    o.model = c.model;
    o.units = c.units;
    return solve(holds, o);
  }
};

TEST_P(StoredUncertaintyTest, FiguresEqualTheSolversAfterTheFileRoundTrip) {
  SolveResult r = solve_case(GetParam(), 7);
  ASSERT_GT(r.calibration.covariance.size(), 0) << r.reason;
  r.calibration.sensor.kind = "sim";
  const Calibration cal = io::parse_calibration(io::calibration_to_text(r.calibration), "cal");
  const auto s = stored_uncertainty(cal);
  ASSERT_TRUE(s.has_value());
  const double stored = cal.quality.predicted_rms_error_mg;
  EXPECT_NEAR(predicted_rms_error_mg(*s), stored, 1e-6 * stored);

  // The map's directions average (in the mean square) to the figure over the sphere.
  double sum = 0.0;
  const auto points = fibonacci_sphere(kErrorMetricDirections);
  for (const auto& u : points)
    sum += std::pow(predicted_error_mg(*s, u), 2);
  EXPECT_NEAR(std::sqrt(sum / static_cast<double>(points.size())), stored, 1e-3 * stored);

  for (const OrientationRecord& o : cal.orientations) {
    const HoldFit fit = hold_fit(cal, o);
    EXPECT_NEAR(fit.residual_mg, o.residual_mg, 1e-6 + 1e-6 * std::abs(o.residual_mg));
    EXPECT_GT(fit.noise_mg, 0.0);
    EXPECT_NEAR(fit.up.norm(), 1.0, 1e-12);
  }

  const NextBestPose next = stored_next_best(cal, *s);
  EXPECT_GT(next.direction.dot(r.next_best_direction), 0.999)
      << next.direction.transpose() << " vs " << r.next_best_direction.transpose();
  EXPECT_NEAR(next.predicted_rms_mg, r.next_best_predicted_mg, 1e-3 * r.next_best_predicted_mg);
  EXPECT_NEAR(next.current_rms_mg, stored, 1e-6 * stored);
}

INSTANTIATE_TEST_SUITE_P(Models, StoredUncertaintyTest,
                         ::testing::Values(Case{Model::kAuto, InputUnits::kG, 6},
                                           Case{Model::kAuto, InputUnits::kCounts, 14},
                                           Case{Model::kFull, InputUnits::kRaw, 16},
                                           Case{Model::kBiasScale, InputUnits::kG, 8},
                                           Case{Model::kPaper, InputUnits::kG, 5}));

// A tilt-limited carrier (15 degrees): the stored next-best pose is a reachable one near the
// limit, and its figures are over the reachable directions, as the solver's were.
TEST(StoredUncertainty, ATiltLimitedCarriersNextBestIsReachableAsTheSolversWas) {
  std::mt19937_64 rng(11);
  const test::Truth truth = test::random_mpu6050(rng);
  std::vector<Orientation> holds;
  const Eigen::Vector3d rest = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < 7; ++i) {
    // Up within 15 degrees of rest: a small random tilt of +Z.
    const Eigen::Vector3d tilt = test::random_direction(rng).cross(rest);
    const Eigen::Vector3d up =
        (rest + std::tan(14.0 * std::numbers::pi / 180.0) * tilt.normalized() * (0.3 + 0.1 * i))
            .normalized();
    holds.push_back(test::make_hold(truth, up, {}, rng, 1.0, Eigen::Vector3d::Zero()));
  }
  SolverOptions o;
  o.reachable_tilt_deg = 15.0;
  const SolveResult r = solve(holds, o);
  ASSERT_TRUE(r.calibration.reachable) << r.reason;
  ASSERT_GT(r.calibration.covariance.size(), 0) << r.reason;
  const Calibration cal = io::parse_calibration(io::calibration_to_text(r.calibration), "cal");
  const auto s = stored_uncertainty(cal);
  ASSERT_TRUE(s.has_value());
  const NextBestPose next = stored_next_best(cal, *s);
  const double cap_cos = std::cos(15.0 * std::numbers::pi / 180.0);
  EXPECT_GE(next.direction.dot(cal.reachable->up), cap_cos - 1e-9) << next.direction.transpose();
  // ... in the cap's outer band, where a hold tells most (kGuidanceBand).
  EXPECT_LE(next.direction.dot(cal.reachable->up),
            std::cos(kGuidanceBand * 15.0 * std::numbers::pi / 180.0) + 1e-9)
      << next.direction.transpose();
  EXPECT_GT(next.direction.dot(r.next_best_direction), 0.999)
      << next.direction.transpose() << " vs " << r.next_best_direction.transpose();
  const double reachable = cal.reachable->predicted_rms_error_mg;
  EXPECT_NEAR(next.current_rms_mg, reachable, 1e-3 * reachable);
  EXPECT_NEAR(next.predicted_rms_mg, r.next_best_predicted_mg, 1e-3 * r.next_best_predicted_mg);
  EXPECT_LT(reachable, 0.5 * cal.quality.predicted_rms_error_mg);
}

// The tilt reading at rest of a carrier that tilts at most 15 degrees: its predicted error
// (the part of the corrected reading's error across the resting up) against the error achieved
// over 200 trials, each a truth drawn within the datasheet tolerances and 6 holds. The prediction
// is an RMS over the truth's prior as well as the noise (the datasheet tolerance as one standard
// deviation, wider than these uniform draws): it must cover the achieved RMS (by about 10 %
// here; 200 trials estimate that RMS to about 3.5 %) without being loose by more than a factor
// of two, and it must be far below the error over all directions.
TEST(StoredUncertainty, ATiltLimitedCarriersTiltErrorAtRestIsPredicted) {
  std::mt19937_64 rng(5);
  const Eigen::Vector3d rest = Eigen::Vector3d::UnitZ();
  constexpr int kTrials = 200;
  double achieved_sq = 0.0, predicted_sq = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const test::Truth truth = test::random_mpu6050(rng);
    const std::vector<Orientation> holds =
        test::rest_and_tilted_holds(truth, 5, 14.0, 0.3 * (trial % 3), rng);
    SolverOptions o;
    o.reachable_tilt_deg = 15.0;
    const SolveResult r = solve(holds, o);
    ASSERT_TRUE(r.calibration.reachable) << r.reason;
    ASSERT_GT(r.calibration.covariance.size(), 0) << r.reason;
    const Calibration& cal = r.calibration;
    const auto s = stored_uncertainty(cal);
    ASSERT_TRUE(s.has_value());
    const double tilt_mg = predicted_tilt_error_mg(*s, cal.reachable->up);
    const double total_mg = predicted_error_mg(*s, cal.reachable->up);
    EXPECT_GT(tilt_mg, 0.0);
    EXPECT_LT(tilt_mg, total_mg);
    EXPECT_LT(tilt_mg, 0.1 * cal.quality.predicted_rms_error_mg);
    // The corrected reading at rest, in g, against the true up (+Z in the truth's frame).
    const Eigen::Vector3d a =
        cal.matrix * (truth.reading(rest) - cal.bias) / cal.gravity_mps2 - rest;
    achieved_sq += 1e6 * a.head<2>().squaredNorm();
    predicted_sq += tilt_mg * tilt_mg;
  }
  const double achieved = std::sqrt(achieved_sq / kTrials);
  const double predicted = std::sqrt(predicted_sq / kTrials);
  EXPECT_LE(achieved, predicted) << "achieved " << achieved << " mg, predicted " << predicted;
  EXPECT_GE(achieved, predicted / 2.0) << "achieved " << achieved << " mg, predicted " << predicted;
}

TEST(StoredUncertainty, NoneWithoutACovariance) {
  Calibration cal = Calibration::nominal(InputUnits::kG);
  EXPECT_FALSE(stored_uncertainty(cal).has_value());
  cal.parameter_names = {"m00", "m11", "q22"};
  cal.covariance = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_FALSE(stored_uncertainty(cal).has_value()) << "an unknown parameter name";
}

}  // namespace
}  // namespace accelcal::calib
