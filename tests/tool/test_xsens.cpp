// End to end on a real recording (IMU-TK's xsens_acc.mat, raw offset-binary counts): the holds
// are found without an initial still period, and our calibration fits |a| = g on those holds
// better than IMU-TK's published parameters (../shared/data/xsens/README.md).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <Eigen/Core>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/calibration_json.hpp"
#include "io/sample_reader.hpp"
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

namespace accelcal::tool::testing {
namespace {

const std::filesystem::path kXsensGyro =
    std::filesystem::path(ACCELCAL_SHARED_DATA_DIR) / "xsens" / "xsens_gyro.mat";

// The gyro too: `--gyro FILE` (IMU-TK's two-file layout) and the same data as seven columns in
// one file give the same gyro calibration, and it carries each hold's gravity direction onto
// the next one's better than IMU-TK's published gyro parameters do (0.517 deg RMS, README).
TEST(ToolXsens, SolvesTheGyroFromASecondFileOrFromColumns) {
  if (!std::filesystem::exists(kXsens) || !std::filesystem::exists(kXsensGyro))
    GTEST_SKIP() << kXsens << " absent (set ACCELCAL_SHARED_DATA_DIR)";
  Scratch s;
  const ToolRun two = s.run({"solve", "--units", "raw", "--gravity", "9.81744", "--gyro",
                             kXsensGyro.string(), "--gyro-units", "raw", kXsens.string()});
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const auto j = nlohmann::json::parse(two.out);
  ASSERT_TRUE(j.contains("gyro")) << two.out;
  const auto& g = j["gyro"];
  EXPECT_EQ(g["input_units"], "raw");
  EXPECT_LT(g["quality"]["residual_rms_deg"].get<double>(), 0.517);
  EXPECT_GE(g["pairs"].size(), 30u);
  EXPECT_EQ(g["parameters"]["covariance"].size(), 12u);
  EXPECT_NE(two.err.find("gyro accepted"), std::string::npos) << two.err;

  // t ax ay az gx gy gz in one file.
  std::ifstream acc(kXsens), gyro(kXsensGyro);
  std::string seven;
  double t = 0, ax = 0, ay = 0, az = 0, tg = 0, gx = 0, gy = 0, gz = 0;
  while (acc >> t >> ax >> ay >> az && gyro >> tg >> gx >> gy >> gz)
    seven += fmt::format("{} {} {} {} {} {} {}\n", t, ax, ay, az, gx, gy, gz);
  const auto combined = s.path() / "xsens7.txt";
  spit(combined, seven);
  const ToolRun one =
      s.run({"solve", "-q", "--units", "raw", "--gravity", "9.81744", "--gyro-units", "raw", "-o",
             (s.path() / "cal.json").string(), combined.string()});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto j1 = nlohmann::json::parse(slurp(s.path() / "cal.json"));
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(j1["gyro"]["matrix"][r][c].get<double>(), g["matrix"][r][c].get<double>(), 1e-9);
    }
  }

  // apply: the corrected rates at rest (the first 50 s are still) are near zero in rad/s.
  const ToolRun applied =
      s.run({"apply", "-c", (s.path() / "cal.json").string(), combined.string()});
  ASSERT_EQ(applied.exit_code, 0) << applied.err;
  const io::SampleFile out = io::parse_samples(applied.out, "apply stdout");
  ASSERT_EQ(out.gyro.size(), out.samples.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < out.samples.size() && out.samples[i].t_s < 45.0; ++i, ++n)
    mean += out.gyro[i];
  mean /= static_cast<double>(n);
  EXPECT_LT(mean.norm(), 0.002) << mean.transpose();  // rad/s: 0.1 deg/s
}

}  // namespace
}  // namespace accelcal::tool::testing
