// The real recording published with IMU-TK (../shared/data/xsens): our calibration of its hold
// means beats IMU-TK's published parameters on the same holds. Skips when the data is absent.
#include <gtest/gtest.h>

#include <cmath>

#include "calib/solver.hpp"
#include "calib/static_detector.hpp"
#include "xsens/xsens_recording.hpp"

namespace accelcal::calib {
namespace {

using test::kXsensGravity;

double rms_norm_error_mps2(const std::vector<Segment>& holds, const Eigen::Matrix3d& m,
                           const Eigen::Vector3d& b) {
  double ss = 0.0;
  for (const auto& h : holds)
    ss += std::pow((m * (h.mean - b)).norm() - kXsensGravity, 2);
  return std::sqrt(ss / static_cast<double>(holds.size()));
}

TEST(Xsens, BeatsImuTkPublishedParametersOnTheSameHolds) {
  const std::vector<Sample> samples = test::load_xsens_columns("xsens_acc.mat");
  if (samples.empty())
    GTEST_SKIP() << "no xsens data under " << ACCELCAL_SHARED_DATA_DIR;
  ASSERT_GT(samples.size(), 50000u);
  const std::vector<Segment> holds = test::detect_holds(samples);
  ASSERT_GE(holds.size(), 30u);
  const std::vector<Orientation> in = test::one_orientation_per_hold(holds);
  SolverOptions o;
  o.units = InputUnits::kRaw;
  o.gravity_mps2 = kXsensGravity;
  const SolveResult r = solve(in, o);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_GE(r.calibration.quality.orientations, 12u);  // distinct, of ~14 (README)
  EXPECT_LT(r.calibration.quality.orientations, 25u);

  // IMU-TK's published result (README): a = T K (raw - b).
  Eigen::Matrix3d t;
  t << 1, -0.0033593, -0.00890639, 0, 1, -0.0213341, 0, 0, 1;
  const Eigen::Matrix3d k = Eigen::Vector3d(0.00241278, 0.00242712, 0.00241168).asDiagonal();
  const Eigen::Vector3d b_imutk(33124.2, 33275.2, 32364.4);

  const double ours = rms_norm_error_mps2(holds, r.calibration.matrix, r.calibration.bias);
  const double imutk = rms_norm_error_mps2(holds, t * k, b_imutk);
  std::printf(
      "xsens: %zu holds, %zu distinct; RMS |a|-g over hold means: ours %.5f m/s^2, "
      "IMU-TK %.5f m/s^2; predicted error %.2f mg\n",
      holds.size(), r.calibration.quality.orientations, ours, imutk,
      r.calibration.quality.predicted_rms_error_mg);
  EXPECT_LT(ours, imutk);
  // Both describe the same sensor: scales agree to a fraction of a percent.
  EXPECT_LT(((r.calibration.matrix - t * k).array().abs() / k(0, 0)).maxCoeff(), 0.01);
}

}  // namespace
}  // namespace accelcal::calib
