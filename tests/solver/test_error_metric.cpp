// calib::achieved_rms_error_mg against answers derived by hand: a bias error is the same vector
// at every direction, a scale error on x grows with u_x (E[u_x^2] = 1/3 on the sphere), and a
// small parameter error dtheta gives the solver's predicted error with C = dtheta dtheta^T.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "calib/error_metric.hpp"
#include "calib/model_params.hpp"

namespace accelcal::calib {
namespace {

// A sensor in nominal g with cross-axis terms, scale and offset errors of MPU6050 size.
Calibration example_truth() {
  Calibration truth = Calibration::nominal(InputUnits::kG);
  Eigen::Matrix3d n;
  n << 1.02, 0.004, -0.003, 0.0, 0.97, 0.006, 0.0, 0.0, 1.01;
  truth.matrix = truth.gravity_mps2 * n;
  truth.bias = Eigen::Vector3d(0.03, -0.05, 0.08);
  return truth;
}

TEST(AchievedError, IsZeroForTheTruthItself) {
  const Calibration truth = example_truth();
  EXPECT_NEAR(achieved_rms_error_mg(truth, truth), 0.0, 1e-9);
}

TEST(AchievedError, ABiasErrorIsItsLengthAtEveryDirection) {
  // solved = M (p - b_s) = truth's output + M (b_t - b_s): choose b_s so that the offset is the
  // vector (1, 2, 2) mg, of length exactly 3 mg (the per-axis RMS would be sqrt(3) mg).
  const Calibration truth = example_truth();
  const double mg = truth.gravity_mps2 / 1000.0;
  Calibration solved = truth;
  solved.bias = truth.bias - truth.matrix.inverse() * Eigen::Vector3d(1.0, 2.0, 2.0) * mg;
  EXPECT_NEAR(achieved_rms_error_mg(solved, truth), 3.0, 1e-9);

  solved.bias = truth.bias - truth.matrix.inverse() * Eigen::Vector3d(1.0, 0.0, 0.0) * mg;
  EXPECT_NEAR(achieved_rms_error_mg(solved, truth), 1.0, 1e-9);
}

TEST(AchievedError, AScaleErrorOnXIsSTimesGOverRootThree) {
  // solved M = diag(1 + s, 1, 1) M_t: the error at direction u is s g u_x along x, and
  // E[u_x^2] = 1/3 for u uniform on the sphere, so the RMS is s g sqrt(1/3) = 1000 s / sqrt(3) mg.
  const Calibration truth = example_truth();
  constexpr double s = 2e-3;
  Calibration solved = truth;
  solved.matrix = Eigen::Vector3d(1.0 + s, 1.0, 1.0).asDiagonal() * truth.matrix;
  const double expected_mg = 1000.0 * s * std::sqrt(1.0 / 3.0);
  EXPECT_NEAR(achieved_rms_error_mg(solved, truth), expected_mg, 1e-4 * expected_mg);
}

TEST(AchievedError, ScaleAndBiasErrorsAddInQuadrature) {
  // e(u) = (s g u_x + c, 0, 0): E|e|^2 = s^2 g^2 / 3 + c^2 because E[u_x] = 0.
  const Calibration truth = example_truth();
  constexpr double s = 1e-3;
  constexpr double c_mg = 0.5;
  Calibration solved = truth;
  solved.matrix = Eigen::Vector3d(1.0 + s, 1.0, 1.0).asDiagonal() * truth.matrix;
  // Output = (1+s) a_x + (1+s) M_t,x (b_t - b_s): pick b_s so that the constant term is c.
  const double mg = truth.gravity_mps2 / 1000.0;
  solved.bias = truth.bias - solved.matrix.inverse() * Eigen::Vector3d(c_mg * mg, 0.0, 0.0);
  const double expected_mg = std::hypot(1000.0 * s / std::sqrt(3.0), c_mg);
  EXPECT_NEAR(achieved_rms_error_mg(solved, truth), expected_mg, 1e-4 * expected_mg);
}

TEST(AchievedError, IsTheQuantityTheSolverPredicts) {
  // For a small parameter error dtheta, the predicted error with the covariance
  // C = dtheta dtheta^T is sqrt(dtheta^T Q dtheta) (closed-form Q): the same measure to first
  // order, so the two agree to O(|dtheta|).
  const Calibration truth = example_truth();
  const double g = truth.gravity_mps2;
  const ParamVector theta = make_theta(truth.matrix / g, truth.bias);
  ParamVector dtheta = ParamVector::Zero();
  dtheta.head<kNumStaticParams>() << 4e-4, -3e-4, 2e-4, -5e-4, 1e-4, 3e-4, 6e-4, -2e-4, 4e-4;
  const ParamVector solved_theta = theta + dtheta;
  Calibration solved = truth;
  solved.matrix = g * n_matrix(solved_theta);
  solved.bias = beta_vector(solved_theta);

  const std::vector<int> all = free_indices(Model::kFull);
  ASSERT_EQ(all.size(), static_cast<std::size_t>(kNumStaticParams));
  const Eigen::MatrixXd c = dtheta * dtheta.transpose();
  const double predicted = predicted_rms_error_mg(theta, all, c);
  // (The per-axis convention would give predicted / sqrt(3), far outside this tolerance.)
  EXPECT_NEAR(achieved_rms_error_mg(solved, truth), predicted, 2e-3 * predicted);
}

}  // namespace
}  // namespace accelcal::calib
