// End to end on a real recording (IMU-TK's xsens_acc.mat, raw offset-binary counts): the holds
// are found without an initial still period, and our calibration fits |a| = g on those holds
// better than IMU-TK's published parameters (../shared/data/xsens/README.md).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/calibration_json.hpp"
#include "run_tool.hpp"

namespace accelcal::tool::testing {
namespace {

const std::filesystem::path kXsens =
    std::filesystem::path(ACCELCAL_SHARED_DATA_DIR) / "xsens" / "xsens_acc.mat";
constexpr double kXsensGravity = 9.81744;  // the recording authors' local gravity

// IMU-TK's result on this file: a = T K (raw - b).
Calibration imu_tk_calibration() {
  Eigen::Matrix3d t;
  t << 1, -0.0033593, -0.00890639, 0, 1, -0.0213341, 0, 0, 1;
  const Eigen::Vector3d k(0.00241278, 0.00242712, 0.00241168);
  Calibration c;
  c.input_units = InputUnits::kRaw;
  c.gravity_mps2 = kXsensGravity;
  c.matrix = t * k.asDiagonal();
  c.bias = Eigen::Vector3d(33124.2, 33275.2, 32364.4);
  return c;
}

double rms_norm_error(const Calibration& c, const std::vector<Eigen::Vector3d>& means) {
  double sum_sq = 0.0;
  for (const auto& p : means) {
    const double e = c.apply(p).norm() - kXsensGravity;
    sum_sq += e * e;
  }
  return std::sqrt(sum_sq / static_cast<double>(means.size()));
}

TEST(ToolXsens, FindsTheHoldsAndBeatsImuTkOnThem) {
  if (!std::filesystem::exists(kXsens))
    GTEST_SKIP() << kXsens << " absent (set ACCELCAL_SHARED_DATA_DIR)";
  Scratch s;
  const ToolRun seg = s.run({"segments", "--json", "--units", "raw", kXsens.string()});
  ASSERT_EQ(seg.exit_code, 0) << seg.err;
  const auto j = nlohmann::json::parse(seg.out);
  std::vector<Eigen::Vector3d> means;
  for (const auto& sj : j["segments"]) {
    means.emplace_back(sj["mean"][0].get<double>(), sj["mean"][1].get<double>(),
                       sj["mean"][2].get<double>());
  }
  EXPECT_GE(means.size(), 38u);
  EXPECT_GE(j["distinct_within_10_deg"].get<int>(), 12);

  const ToolRun solved =
      s.run({"solve", "--units", "raw", "--gravity", "9.81744", kXsens.string()});
  ASSERT_EQ(solved.exit_code, 0) << solved.err;
  const Calibration ours = io::parse_calibration(solved.out, "solve stdout");
  const double ours_rms = rms_norm_error(ours, means);
  const double imu_tk_rms = rms_norm_error(imu_tk_calibration(), means);
  RecordProperty("ours_rms_mps2", std::to_string(ours_rms));
  RecordProperty("imu_tk_rms_mps2", std::to_string(imu_tk_rms));
  EXPECT_LT(ours_rms, imu_tk_rms) << "ours " << ours_rms << " m/s^2, IMU-TK " << imu_tk_rms;
  // The zero-g offsets agree with IMU-TK's to 0.1 % of full scale.
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(ours.bias[axis], imu_tk_calibration().bias[axis], 33.0);
}

}  // namespace
}  // namespace accelcal::tool::testing
