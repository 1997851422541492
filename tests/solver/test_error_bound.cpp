// calib::error_bound_90, the 90 % quantile of the error whose mean square trace(Q C) the RMS
// prediction gives: against the chi-square's exact quantiles, against a Monte Carlo quantile of
// dtheta^T Q dtheta for dtheta ~ N(0, C), and, through the solver, as the reachable bound of a
// carrier that tilts at most 15 degrees: the achieved error over the cap stays below it on at
// least 90 % of trials.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "accelcal/error.hpp"
#include "calib/error_bound.hpp"
#include "calib/error_metric.hpp"
#include "calib/next_best.hpp"
#include "calib/solver.hpp"
#include "sim_holds.hpp"

namespace accelcal::calib {
namespace {

// One unseen combination (one eigenvalue): the quantile is chi2(1)'s, 2.7055 (|z| < 1.6449),
// which Wilson and Hilferty's approximation gives within 2.5 %.
TEST(ErrorBound, OneDegreeOfFreedomIsTheNormalsTwoSidedQuantile) {
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(4, 4), c = Eigen::MatrixXd::Identity(4, 4);
  q(2, 2) = 4.0;  // error 2 dtheta_2: RMS 2, 90 % below 2 * 1.6449
  EXPECT_NEAR(error_bound_90(q, c), 2.0 * 1.6449, 0.025 * 2.0 * 1.6449);
}

// Twelve equal ones: chi2(12)'s 90 % quantile is 18.549.
TEST(ErrorBound, ManyEqualDegreesOfFreedomConcentrateNearTheRms) {
  const Eigen::MatrixXd q = Eigen::MatrixXd::Identity(12, 12), c = 0.25 * q;
  const double rms = std::sqrt((q * c).trace());
  const double bound = error_bound_90(q, c);
  EXPECT_NEAR(bound, 0.5 * std::sqrt(18.549), 0.005 * bound);
  EXPECT_LT(bound / rms, 1.25);  // against 1.64 for one
}

// Random Q and C (12 parameters, eigenvalues spread over three decades, as a solve's are)
// against the empirical 90 % quantile of 40000 draws.
TEST(ErrorBound, MatchesTheMonteCarloQuantileOfTheQuadraticForm) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    Eigen::MatrixXd a(12, 12), b(12, 12);
    for (int i = 0; i < 12; ++i) {
      for (int j = 0; j < 12; ++j) {
        a(i, j) = normal(rng) * std::pow(10.0, -1.5 * i / 11.0);
        b(i, j) = normal(rng) * (trial % 2 == 0 ? std::pow(10.0, -1.5 * j / 11.0) : 1.0);
      }
    }
    const Eigen::MatrixXd c = a * a.transpose(), q = b.transpose() * b;
    const Eigen::MatrixXd l = c.llt().matrixL();
    std::vector<double> draws;
    for (int k = 0; k < 40000; ++k) {
      Eigen::VectorXd z(12);
      for (int i = 0; i < 12; ++i)
        z[i] = normal(rng);
      const Eigen::VectorXd d = l * z;
      draws.push_back(std::sqrt(d.dot(q * d)));
    }
    std::nth_element(draws.begin(), draws.begin() + 36000, draws.end());
    const double empirical = draws[36000];
    EXPECT_NEAR(error_bound_90(q, c), empirical, 0.04 * empirical) << "trial " << trial;
  }
}

TEST(ErrorBound, ZeroWithoutErrorAndRefusesMismatchedSizes) {
  EXPECT_EQ(error_bound_90(Eigen::MatrixXd::Zero(3, 3), Eigen::MatrixXd::Identity(3, 3)), 0.0);
  EXPECT_THROW(error_bound_90(Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(4, 4)),
               Error);
}

// The solver's reachable figures for a carrier that tilts at most 15 degrees, over 200 trials
// (a truth within the datasheet tolerances, a rest hold and 7 tilted ones): the error over the
// cap is below the 90 % bound on at least 90 % of them, while the RMS alone is exceeded more
// often than the 10 % a bound allows would be (the error over a cap does not concentrate).
TEST(ErrorBound, TheReachableBoundCoversNineTenthsOfTiltLimitedCalibrations) {
  std::mt19937_64 rng(23);
  const std::vector<Eigen::Vector3d> cap = fibonacci_cap(2000, Eigen::Vector3d::UnitZ(), 15.0);
  constexpr int kTrials = 200;
  int under_bound = 0, under_rms = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const test::Truth truth = test::random_mpu6050(rng);
    const std::vector<Orientation> holds =
        test::rest_and_tilted_holds(truth, 7, 14.5, 0.3 * (trial % 3), rng);
    SolverOptions o;
    o.reachable_tilt_deg = 15.0;
    const SolveResult r = solve(holds, o);
    ASSERT_TRUE(r.calibration.reachable) << r.reason;
    const Calibration& cal = r.calibration;
    const double rms_mg = cal.reachable->predicted_rms_error_mg;
    const double bound_mg = cal.reachable->predicted_bound_mg;
    ASSERT_GT(bound_mg, rms_mg);
    const double achieved_mg = achieved_rms_error_mg(
        cal, test::as_calibration(truth, cal.gravity_mps2), cap, std::nan(""));
    under_bound += achieved_mg <= bound_mg ? 1 : 0;
    under_rms += achieved_mg <= rms_mg ? 1 : 0;
  }
  std::printf("%d trials: achieved <= 90 %% bound on %d, <= RMS on %d\n", kTrials, under_bound,
              under_rms);
  EXPECT_GE(under_bound, 0.9 * kTrials) << under_rms << " under the RMS";
  EXPECT_LT(under_rms, under_bound);
}

}  // namespace
}  // namespace accelcal::calib
