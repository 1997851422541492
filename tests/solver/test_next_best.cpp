// Next-best orientation: from the six faces it asks for a tilted pose (the faces leave the
// cross-axis terms to the prior), and following its advice beats random poses.
#include <gtest/gtest.h>

#include <random>

#include "calib/solver.hpp"
#include "sim_holds.hpp"

namespace accelcal::calib {
namespace {

std::vector<Eigen::Vector3d> six_faces() {
  std::vector<Eigen::Vector3d> f;
  for (int a = 0; a < 3; ++a) {
    for (double s : {1.0, -1.0}) {
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      u(a) = s;
      f.push_back(u);
    }
  }
  return f;
}

TEST(NextBest, SixFacesAskForATiltedPose) {
  std::mt19937_64 rng(21);
  const test::Truth t = test::random_mpu6050(rng);
  std::vector<Orientation> holds;
  for (const auto& u : six_faces())
    holds.push_back(test::make_hold(t, u, {}, rng));
  const SolveResult r = solve(holds);  // auto
  ASSERT_TRUE(r.accepted) << r.reason;
  // The faces determine scales and offsets; the cross-axis terms still rest on the prior.
  const auto& pd = r.calibration.prior_dominated;
  for (const char* name : {"m01", "m02", "m12"})
    EXPECT_NE(std::find(pd.begin(), pd.end(), name), pd.end()) << name;
  for (const char* name : {"m00", "b0", "b2"})
    EXPECT_EQ(std::find(pd.begin(), pd.end(), name), pd.end()) << name;
  EXPECT_NEAR(r.next_best_direction.norm(), 1.0, 1e-9);
  EXPECT_LT(r.next_best_direction.cwiseAbs().maxCoeff(), 0.95) << r.next_best_direction;
  EXPECT_LT(r.next_best_predicted_mg, 0.9 * r.calibration.quality.predicted_rms_error_mg);
}

TEST(NextBest, FollowingTheAdviceBeatsRandomPoses) {
  // The next-best criterion for a fixed model: auto's model selection may switch to the 6-term
  // estimate from 9 distinct holds, and a switch moves the prediction (docs/solver.md).
  SolverOptions o;
  o.select_model = false;
  const auto solve = [&o](const std::vector<Orientation>& holds) { return calib::solve(holds, o); };
  std::mt19937_64 rng(22);
  double guided_sum = 0.0, random_sum = 0.0;
  constexpr int kTrials = 5, kExtra = 5;
  for (int trial = 0; trial < kTrials; ++trial) {
    const test::Truth t = test::random_mpu6050(rng);
    std::vector<Orientation> guided, random;
    for (const auto& u : six_faces()) {
      guided.push_back(test::make_hold(t, u, {}, rng));
      random.push_back(guided.back());
    }
    double previous = solve(guided).calibration.quality.predicted_rms_error_mg;
    for (int k = 0; k < kExtra; ++k) {
      const SolveResult r = solve(guided);
      guided.push_back(test::make_hold(t, r.next_best_direction, {}, rng));
      random.push_back(test::make_hold(t, test::random_direction(rng), {}, rng));
      const double now = solve(guided).calibration.quality.predicted_rms_error_mg;
      EXPECT_LT(now, previous);  // every hold it asks for helps
      EXPECT_NEAR(now, r.next_best_predicted_mg, 0.25 * r.next_best_predicted_mg);
      previous = now;
    }
    guided_sum += std::pow(solve(guided).calibration.quality.predicted_rms_error_mg, 2);
    random_sum += std::pow(solve(random).calibration.quality.predicted_rms_error_mg, 2);
  }
  std::printf("six faces + %d poses: guided %.3f mg, random %.3f mg predicted RMS error\n", kExtra,
              std::sqrt(guided_sum / kTrials), std::sqrt(random_sum / kTrials));
  EXPECT_LT(guided_sum, 0.8 * random_sum);
}

TEST(NextBest, PredictedErrorMatchesTheBoundAtTheTruth) {
  // The reported covariance (ceres::Covariance) gives the same predicted error as the Fisher
  // information at the truth.
  std::mt19937_64 rng(23);
  const test::Truth t = test::random_mpu6050(rng);
  const test::HoldNoise noise;
  std::vector<Eigen::Vector3d> dirs;
  std::vector<Orientation> holds;
  for (int i = 0; i < 20; ++i) {
    dirs.push_back(test::random_direction(rng));
    holds.push_back(test::make_hold(t, dirs.back(), noise, rng));
  }
  SolverOptions o;
  o.model = Model::kFull;
  const SolveResult r = solve(holds, o);
  ASSERT_TRUE(r.accepted) << r.reason;
  const Eigen::MatrixXd f = test::fisher_information(t, dirs, noise, Model::kFull, nullptr);
  const double bound = predicted_rms_error_mg(t.theta(), free_indices(Model::kFull), f.inverse());
  EXPECT_NEAR(r.calibration.quality.predicted_rms_error_mg, bound, 0.15 * bound);
}

}  // namespace
}  // namespace accelcal::calib
