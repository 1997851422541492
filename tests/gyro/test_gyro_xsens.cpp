// The real recording published with IMU-TK (../shared/data/xsens): with IMU-TK's own static
// intervals and our accelerometer calibration, our gyro calibration carries each hold's gravity
// direction onto the next one's better than IMU-TK's published gyro parameters on the same pairs;
// and with the holds our detector finds, too. Skips when the data is absent.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "calib/gyro_calibration.hpp"
#include "calib/solver.hpp"
#include "calib/static_detector.hpp"
#include "xsens/xsens_recording.hpp"

namespace accelcal::calib {
namespace {

using test::kXsensGravity;
using test::xsens_dir;

struct Xsens {
  std::vector<Sample> acc;
  std::vector<double> t;
  std::vector<Eigen::Vector3d> gyro;
  std::vector<Segment> segments;  // our detector's holds
  Calibration acc_cal;            // our accelerometer calibration
};

// Loads both files and calibrates the accelerometer as `accelcal solve` does (one orientation
// per hold, raw units); nullopt when the data is absent.
std::optional<Xsens> load_xsens() {
  Xsens x;
  x.acc = test::load_xsens_columns("xsens_acc.mat");
  const std::vector<Sample> g = test::load_xsens_columns("xsens_gyro.mat");
  if (x.acc.empty() || g.size() != x.acc.size())
    return std::nullopt;
  for (const Sample& s : g) {
    x.t.push_back(s.t_s);
    x.gyro.push_back(s.v);
  }
  x.segments = test::detect_holds(x.acc);
  SolverOptions o;
  o.units = InputUnits::kRaw;
  o.gravity_mps2 = kXsensGravity;
  const SolveResult r = solve(test::one_orientation_per_hold(x.segments), o);
  if (!r.accepted)
    return std::nullopt;
  x.acc_cal = r.calibration;
  return x;
}

// IMU-TK's published gyro parameters (imutk_params.json): w = T diag(s) (raw - b).
void imutk_gyro(Eigen::Matrix3d& m, Eigen::Vector3d& b) {
  std::ifstream in(xsens_dir() / "imutk_params.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  Eigen::Matrix3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      t(r, c) = j["gyro"]["misalignment"][r][c].get<double>();
  }
  Eigen::Vector3d s;
  for (int k = 0; k < 3; ++k) {
    s[k] = j["gyro"]["scale"][k].get<double>();
    b[k] = j["gyro"]["bias"][k].get<double>();
  }
  m = t * s.asDiagonal();
}

struct Score {
  double rms_deg = 0.0;
  double max_deg = 0.0;
};

Score score(const Xsens& x, const std::vector<GyroHold>& holds, const Eigen::Matrix3d& m,
            const Eigen::Vector3d& b) {
  Score s;
  for (std::size_t k = 0; k + 1 < holds.size(); ++k) {
    const double e = gyro_pair_residual_deg(x.t, x.gyro, holds[k], holds[k + 1], m, b);
    s.rms_deg += e * e;
    s.max_deg = std::max(s.max_deg, e);
  }
  s.rms_deg = std::sqrt(s.rms_deg / static_cast<double>(holds.size() - 1));
  return s;
}

// Our gyro solve on `holds`, and the score of ours and of IMU-TK's published parameters on the
// same pairs with the same integrator and gravity directions.
struct Comparison {
  GyroSolveResult result;
  Eigen::Matrix3d m_imutk;
  Score ours;
  Score imutk;
};

Comparison compare_with_imutk(const Xsens& x, const std::vector<GyroHold>& holds) {
  Comparison c;
  GyroSolverOptions o;
  o.units = GyroUnits::kRaw;
  c.result = solve_gyro(x.t, x.gyro, holds, o);
  Eigen::Vector3d b_imutk;
  imutk_gyro(c.m_imutk, b_imutk);
  c.ours = score(x, holds, c.result.calibration.matrix, c.result.calibration.bias);
  c.imutk = score(x, holds, c.m_imutk, b_imutk);
  return c;
}

TEST(GyroXsens, BeatsImuTkPublishedGyroOnItsOwnIntervals) {
  const auto x = load_xsens();
  if (!x)
    GTEST_SKIP() << "no xsens data under " << ACCELCAL_SHARED_DATA_DIR;
  std::ifstream in(xsens_dir() / "imutk_intervals.json");
  const nlohmann::json intervals = nlohmann::json::parse(in);
  std::vector<GyroHold> holds;
  for (const auto& iv : intervals["static_intervals"]) {
    holds.push_back(make_gyro_hold(x->acc, iv["start_idx"].get<std::size_t>(),
                                   iv["end_idx"].get<std::size_t>(), x->acc_cal));
  }
  ASSERT_EQ(holds.size(), 38u);

  const auto [r, m_imutk, ours, imutk] = compare_with_imutk(*x, holds);
  ASSERT_TRUE(r.accepted) << r.reason;
  std::printf(
      "xsens, IMU-TK's 38 intervals, 37 pairs: ours %.3f deg RMS (max %.3f), IMU-TK's "
      "parameters %.3f deg RMS (max %.3f) with our integrator and gravity directions; "
      "uncalibrated %.1f deg; %d iterations, %zu pairs rejected\n",
      ours.rms_deg, ours.max_deg, imutk.rms_deg, imutk.max_deg,
      r.calibration.quality.uncalibrated_rms_deg, r.calibration.quality.iterations,
      37 - r.calibration.quality.pairs);
  // IMU-TK's own figures on these pairs (README): 0.517 deg RMS, 1.005 deg max.
  EXPECT_LT(ours.rms_deg, 0.517);
  EXPECT_LT(ours.max_deg, 1.005);
  EXPECT_LT(ours.rms_deg, imutk.rms_deg);
  // Raw units: "uncalibrated" is the isotropic scale the solver starts from (its log-grid
  // search); the full matrix has to do much better than that.
  EXPECT_GT(r.calibration.quality.uncalibrated_rms_deg, 2.0 * ours.rms_deg);
  // The same physics as IMU-TK's: scales within 1 % of its, misalignment within 0.01.
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(r.calibration.matrix(k, k) / m_imutk(k, k), 1.0, 0.01) << k;
  EXPECT_LT((r.calibration.matrix * m_imutk.inverse() - Eigen::Matrix3d::Identity()).norm(), 0.03);
}

TEST(GyroXsens, OurOwnHoldsScoreBelowImuTkParametersOnTheSamePairs) {
  const auto x = load_xsens();
  if (!x)
    GTEST_SKIP() << "no xsens data under " << ACCELCAL_SHARED_DATA_DIR;
  std::vector<GyroHold> holds;
  for (const Segment& s : x->segments) {
    holds.push_back(make_gyro_hold(x->acc, s.first_index, s.first_index + s.count - 1, x->acc_cal));
  }
  ASSERT_GE(holds.size(), 30u);
  const auto [r, m_imutk, ours, imutk] = compare_with_imutk(*x, holds);
  ASSERT_TRUE(r.accepted) << r.reason;
  std::printf(
      "xsens, our %zu holds: ours %.3f deg RMS (max %.3f), IMU-TK's parameters %.3f deg "
      "RMS (max %.3f)\n",
      holds.size(), ours.rms_deg, ours.max_deg, imutk.rms_deg, imutk.max_deg);
  EXPECT_LT(ours.rms_deg, 0.517);
  EXPECT_LT(ours.rms_deg, imutk.rms_deg);
}

}  // namespace
}  // namespace accelcal::calib
