// The real recording published with IMU-TK (../shared/data/xsens): our calibration of its hold
// means beats IMU-TK's published parameters on the same holds. Skips when the data is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "calib/solver.hpp"
#include "calib/static_detector.hpp"

namespace accelcal::calib {
namespace {

constexpr double kXsensGravity = 9.81744;  // its authors' local gravity

std::vector<Sample> load_xsens() {
  const std::filesystem::path path =
      std::filesystem::path(ACCELCAL_SHARED_DATA_DIR) / "xsens" / "xsens_acc.mat";
  std::vector<Sample> samples;
  std::ifstream in(path);
  Sample s;
  while (in >> s.t_s >> s.v.x() >> s.v.y() >> s.v.z())
    samples.push_back(s);
  return samples;
}

double rms_norm_error_mps2(const std::vector<Segment>& holds, const Eigen::Matrix3d& m,
                           const Eigen::Vector3d& b) {
  double ss = 0.0;
  for (const auto& h : holds)
    ss += std::pow((m * (h.mean - b)).norm() - kXsensGravity, 2);
  return std::sqrt(ss / static_cast<double>(holds.size()));
}

TEST(Xsens, BeatsImuTkPublishedParametersOnTheSameHolds) {
  const std::vector<Sample> samples = load_xsens();
  if (samples.empty())
    GTEST_SKIP() << "no xsens data under " << ACCELCAL_SHARED_DATA_DIR;
  ASSERT_GT(samples.size(), 50000u);

  StaticDetector detector;
  std::vector<Segment> holds;
  for (const auto& s : samples) {
    if (auto seg = detector.push(s))
      holds.push_back(*seg);
  }
  if (auto seg = detector.flush())
    holds.push_back(*seg);
  ASSERT_GE(holds.size(), 30u);

  // Every hold is its own residual: averaging revisits whose directions differ by a degree or
  // two would put the merged mean inside the sphere (cos 1 deg = 1 - 150e-6, 0.15 mg).
  std::vector<Orientation> in;
  for (const auto& h : holds) {
    Orientation x;
    x.mean = h.mean;
    x.variance = h.variance;
    x.samples = h.count;
    x.segments = 1;
    in.push_back(x);
  }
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
