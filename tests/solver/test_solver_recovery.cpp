// The solver recovers known truths in every model and unit, and its gate says why it refuses.
#include <gtest/gtest.h>

#include <random>

#include "accelcal/error.hpp"
#include "calib/solver.hpp"
#include "sim_holds.hpp"

namespace accelcal::calib {
namespace {

using test::HoldNoise;
using test::Truth;

std::vector<Orientation> holds(const Truth& t, int n, std::mt19937_64& rng, HoldNoise noise = {},
                               double scale = 1.0,
                               Eigen::Vector3d offset = Eigen::Vector3d::Zero()) {
  std::vector<Orientation> out;
  for (int i = 0; i < n; ++i)
    out.push_back(test::make_hold(t, test::random_direction(rng), noise, rng, scale, offset));
  return out;
}

TEST(SolverRecovery, FullModelRecoversTruthInG) {
  std::mt19937_64 rng(1);
  const Truth t = test::random_mpu6050(rng);
  SolverOptions o;
  o.model = Model::kFull;
  const SolveResult r = solve(holds(t, 20, rng), o);
  ASSERT_TRUE(r.accepted) << r.reason;
  const Eigen::Matrix3d m_true = o.gravity_mps2 * t.n;
  EXPECT_LT((r.calibration.matrix - m_true).cwiseAbs().maxCoeff(), 1e-2);  // m/s^2 per g
  EXPECT_LT((r.calibration.bias - t.b).cwiseAbs().maxCoeff(), 1e-3);       // g
  ASSERT_EQ(r.calibration.parameter_names.size(), 9u);
  // Each error within 4.5 of the reported standard deviations (m00 m01 m02 m11 m12 m22 b0 b1 b2).
  const ParamVector truth_out = make_theta(m_true, t.b);
  const ParamVector est_out = make_theta(r.calibration.matrix, r.calibration.bias);
  for (int j = 0; j < 9; ++j)
    EXPECT_LT(std::abs(est_out(j) - truth_out(j)), 4.5 * r.calibration.parameter_std(j))
        << r.calibration.parameter_names[static_cast<std::size_t>(j)];
  EXPECT_TRUE(r.calibration.prior_dominated.empty());
  EXPECT_LT(r.calibration.quality.residual_rms_mg, 1.0);
  EXPECT_GT(r.calibration.quality.predicted_rms_error_mg, 0.0);
  EXPECT_TRUE(r.calibration.quality.converged);
}

TEST(SolverRecovery, RawOffsetBinaryCountsNeedNoUnits) {
  // The xsens-like case: ~32768-centred counts, ~414 counts per m/s^2.
  std::mt19937_64 rng(2);
  const Truth t = test::random_mpu6050(rng);
  const double counts_per_g = 414.0 * 9.80665;
  const Eigen::Vector3d centre(32768.0, 32700.0, 32900.0);
  SolverOptions o;
  o.units = InputUnits::kRaw;
  const SolveResult r = solve(holds(t, 20, rng, {}, counts_per_g, centre), o);
  ASSERT_TRUE(r.accepted) << r.reason;
  const Eigen::Matrix3d m_true = o.gravity_mps2 * t.n / counts_per_g;
  const Eigen::Vector3d b_true = t.b * counts_per_g + centre;
  EXPECT_LT(((r.calibration.matrix - m_true).array() / m_true(0, 0)).abs().maxCoeff(), 2e-3);
  EXPECT_LT((r.calibration.bias - b_true).cwiseAbs().maxCoeff(), 2.0);  // counts (~0.5 mg)
}

TEST(SolverRecovery, SignedCountsAndMps2) {
  std::mt19937_64 rng(3);
  const Truth t = test::random_mpu6050(rng);
  for (const auto& [units, scale] :
       {std::pair{InputUnits::kCounts, 16384.0}, std::pair{InputUnits::kMps2, 9.80665}}) {
    SolverOptions o;
    o.units = units;
    const SolveResult r = solve(holds(t, 15, rng, {}, scale), o);
    ASSERT_TRUE(r.accepted) << r.reason;
    const Eigen::Matrix3d m_true = o.gravity_mps2 * t.n / scale;
    EXPECT_LT(((r.calibration.matrix - m_true).array() / m_true(0, 0)).abs().maxCoeff(), 3e-3);
    EXPECT_LT((r.calibration.bias / scale - t.b).cwiseAbs().maxCoeff(), 5e-4);
  }
}

TEST(SolverRecovery, BiasScaleAndPaperModels) {
  std::mt19937_64 rng(4);
  Truth t;
  t.n = Eigen::Vector3d(1.02, 0.98, 1.01).asDiagonal();
  t.b = Eigen::Vector3d(0.03, -0.02, 0.05);
  SolverOptions o;
  o.model = Model::kBiasScale;
  SolveResult r = solve(holds(t, 12, rng), o);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.calibration.parameter_names.size(), 6u);
  EXPECT_NEAR(r.calibration.matrix(1, 1) / o.gravity_mps2, 0.98, 1e-3);
  EXPECT_EQ(r.calibration.matrix(0, 1), 0.0);
  EXPECT_NEAR(r.calibration.bias(2), 0.05, 3e-4);

  t.b.setZero();  // the paper's model has no offset
  o.model = Model::kPaper;
  r = solve(holds(t, 6, rng), o);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.calibration.parameter_names.size(), 3u);
  EXPECT_NEAR(r.calibration.matrix(2, 2) / o.gravity_mps2, 1.01, 1e-3);
  EXPECT_EQ(r.calibration.bias, Eigen::Vector3d::Zero());
}

TEST(SolverRecovery, BadHoldIsRejectedWithReason) {
  std::mt19937_64 rng(5);
  const Truth t = test::random_mpu6050(rng);
  std::vector<Orientation> in = holds(t, 16, rng);
  in[7].mean *= 1.05;  // a hold taken while moving: 50 mg too long
  SolverOptions o;
  o.model = Model::kFull;
  const SolveResult r = solve(in, o);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_TRUE(r.calibration.orientations[7].rejected);
  EXPECT_NE(r.calibration.orientations[7].reject_reason.find("sigma"), std::string::npos);
  EXPECT_GT(std::abs(r.calibration.orientations[7].residual_mg), 20.0);
  EXPECT_LE(r.calibration.quality.orientations, 15u);  // distinct ones among the 15 kept
  EXPECT_LT((r.calibration.bias - t.b).cwiseAbs().maxCoeff(), 3e-4);
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (i != 7) {
      EXPECT_FALSE(r.calibration.orientations[i].rejected) << i;
    }
  }
}

TEST(SolverRecovery, NonFiniteHoldRejectedWithReason) {
  std::mt19937_64 rng(6);
  const Truth t = test::random_mpu6050(rng);
  std::vector<Orientation> in = holds(t, 10, rng);
  in[2].mean.x() = std::numeric_limits<double>::quiet_NaN();
  in[3].samples = 0;
  const SolveResult r = solve(in);
  EXPECT_TRUE(r.calibration.orientations[2].rejected);
  EXPECT_EQ(r.calibration.orientations[2].reject_reason, "mean is not finite");
  EXPECT_EQ(r.calibration.orientations[3].reject_reason, "no samples");
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_LE(r.calibration.quality.orientations, 8u);
  EXPECT_GE(r.calibration.quality.orientations, 6u);
}

TEST(SolverGate, TooFewOrientations) {
  std::mt19937_64 rng(7);
  const Truth t = test::random_mpu6050(rng);
  SolverOptions o;
  o.model = Model::kFull;
  SolveResult r = solve(holds(t, 8, rng), o);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("too few distinct orientations: 8"), std::string::npos) << r.reason;
  o.model = Model::kAuto;
  r = solve(holds(t, 2, rng), o);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("needs at least 3"), std::string::npos) << r.reason;
  r = solve({}, o);
  EXPECT_FALSE(r.accepted);
}

TEST(SolverGate, ResidualTooLargeAndScaleOutOfRange) {
  std::mt19937_64 rng(8);
  Truth t = test::random_mpu6050(rng);
  HoldNoise loud;
  loud.sigma_g = 0.8;  // a hand-held shaking sensor: ~46 mg noise on every mean
  SolverOptions o;
  o.model = Model::kFull;
  SolveResult r = solve(holds(t, 30, rng, loud), o);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("residual too large"), std::string::npos) << r.reason;

  t.n(1, 1) = 1.0 / 1.3;  // the y axis reads 30 % high: not an MPU6050 at +-2 g
  o.units = InputUnits::kCounts;
  r = solve(holds(t, 20, rng, {}, 16384.0), o);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("scale of axis 1"), std::string::npos) << r.reason;
}

TEST(SolverOptionsValidation, ThrowsNamingTheField) {
  SolverOptions o;
  o.priors.sigma_per_tolerance = 0.5;
  try {
    solve({}, o);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sigma_per_tolerance"), std::string::npos);
  }
  o = {};
  o.gravity_mps2 = -1.0;
  EXPECT_THROW(solve({}, o), Error);
}

}  // namespace
}  // namespace accelcal::calib

namespace accelcal::calib {
namespace {

TEST(SolverGate, PosesInOnePlaneLeaveTheThirdAxisUndetermined) {
  // Holds with the z axis always horizontal say nothing about z's scale or offset.
  std::mt19937_64 rng(9);
  const Truth t = test::random_mpu6050(rng);
  std::vector<Orientation> in;
  for (int i = 0; i < 8; ++i) {
    const double phi = 2.0 * 3.141592653589793 * i / 8.0;
    Orientation o;
    o.mean = t.reading(Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0));
    o.variance = Eigen::Vector3d::Constant(0.0035 * 0.0035);
    o.samples = 300;
    in.push_back(o);
  }
  SolverOptions o;
  o.model = Model::kBiasScale;
  const SolveResult r = solve(in, o);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("rank-deficient"), std::string::npos) << r.reason;
  // With the priors (auto) the same holds are usable, and z rests on the prior.
  const SolveResult ra = solve(in);
  EXPECT_TRUE(ra.accepted) << ra.reason;
  const auto& pd = ra.calibration.prior_dominated;
  EXPECT_NE(std::find(pd.begin(), pd.end(), "m22"), pd.end());
  EXPECT_NE(std::find(pd.begin(), pd.end(), "b2"), pd.end());
  // The z offset's prior (80 mg) dominates the predicted error; the next pose must tilt z out
  // of the plane (any z component pins one combination of m22, b2 and the cross terms).
  EXPECT_GT(ra.calibration.quality.predicted_rms_error_mg, 50.0);
  EXPECT_GT(std::abs(ra.next_best_direction.z()), 0.05) << ra.next_best_direction;
  EXPECT_LT(ra.next_best_predicted_mg, 0.5 * ra.calibration.quality.predicted_rms_error_mg);
}

}  // namespace
}  // namespace accelcal::calib
