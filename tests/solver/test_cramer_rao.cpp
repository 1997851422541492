// Efficiency: the RMS error of the corrected acceleration over the sphere, averaged over
// Monte-Carlo repetitions with fixed seeds, against the Cramer-Rao bound of the same poses
// (Fisher information of the weighted norm residuals at the truth; for `auto` plus the prior's
// information: the Bayesian bound).
#include <gtest/gtest.h>

#include <random>

#include "calib/priors.hpp"
#include "calib/solver.hpp"
#include "sim_holds.hpp"

namespace accelcal::calib {
namespace {

// How the truth of each repetition is drawn.
enum class TruthDraw {
  kFixedPerPoseSet,   // one datasheet-uniform truth per pose set (the frequentist bound)
  kDatasheetUniform,  // a new truth within the datasheet tolerances every repetition
  kFromPrior,         // a new truth drawn from the solver's own Gaussian prior (Bayesian bound)
};

test::Truth draw_from_prior(const PriorTerms& prior, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  ParamVector theta = prior.mean;
  for (int j = 0; j < kNumParams; ++j)
    theta(j) += g(rng) / prior.inv_std(j);
  test::Truth t;
  t.n = n_matrix(theta);
  t.b = beta_vector(theta);
  return t;
}

// For each of `pose_sets` fixed sets of random poses: `reps` noise repetitions; the set's ratio
// is sqrt(mean squared error / mean squared bound); returns the mean ratio over the sets.
double mean_efficiency_ratio(Model model, int n_poses, TruthDraw draw, std::uint64_t seed,
                             int pose_sets = 4, int reps = 50) {
  std::mt19937_64 rng(seed);
  const test::HoldNoise noise;
  SolverOptions o;
  o.model = model;
  o.next_best_candidates = 0;  // not needed here
  const PriorTerms prior = datasheet_prior(o.priors, true);
  const bool bayesian = model == Model::kAuto;
  double ratio_sum = 0.0;
  for (int set = 0; set < pose_sets; ++set) {
    std::vector<Eigen::Vector3d> dirs;
    for (int i = 0; i < n_poses; ++i)
      dirs.push_back(test::random_direction(rng));
    const test::Truth fixed = test::random_mpu6050(rng);
    double mse_sum = 0.0;
    double bound_sum = 0.0;
    for (int rep = 0; rep < reps; ++rep) {
      const test::Truth t = draw == TruthDraw::kFixedPerPoseSet    ? fixed
                            : draw == TruthDraw::kDatasheetUniform ? test::random_mpu6050(rng)
                                                                   : draw_from_prior(prior, rng);
      std::vector<Orientation> holds;
      for (const auto& u : dirs)
        holds.push_back(test::make_hold(t, u, noise, rng));
      const SolveResult r = solve(holds, o);
      EXPECT_TRUE(r.calibration.quality.converged);
      mse_sum += test::sphere_mse(t, r.calibration.matrix, r.calibration.bias, o.gravity_mps2);
      const Eigen::MatrixXd f =
          test::fisher_information(t, dirs, noise, model, bayesian ? &prior : nullptr);
      const double bound_mg = predicted_rms_error_mg(t.theta(), free_indices(model), f.inverse());
      bound_sum += std::pow(bound_mg / 1000.0, 2);
    }
    ratio_sum += std::sqrt(mse_sum / bound_sum);
  }
  return ratio_sum / pose_sets;
}

TEST(CramerRao, FullModelWithin10PercentOfBoundFrom12Poses) {
  for (int n : {12, 16, 24, 40}) {
    const double ratio = mean_efficiency_ratio(Model::kFull, n, TruthDraw::kFixedPerPoseSet,
                                               1000 + static_cast<std::uint64_t>(n));
    std::printf("full N=%d: error / Cramer-Rao bound = %.3f\n", n, ratio);
    EXPECT_LT(ratio, 1.10) << "N = " << n;
    EXPECT_GT(ratio, 0.90) << "N = " << n << ": better than the bound, so the test is wrong";
  }
}

TEST(CramerRao, AutoModelWithin20PercentOfBayesianBoundFrom3Poses) {
  for (int n = 3; n <= 8; ++n) {
    // Truth drawn from the prior itself: the Bayesian bound is then a true lower bound.
    const double from_prior = mean_efficiency_ratio(Model::kAuto, n, TruthDraw::kFromPrior,
                                                    2000 + static_cast<std::uint64_t>(n));
    // Truth within the datasheet tolerances (narrower than the prior, which takes a tolerance
    // as one standard deviation): below the bound is expected here.
    const double datasheet = mean_efficiency_ratio(Model::kAuto, n, TruthDraw::kDatasheetUniform,
                                                   3000 + static_cast<std::uint64_t>(n));
    std::printf("auto N=%d: error / Bayesian bound = %.3f (truth from prior), %.3f (datasheet)\n",
                n, from_prior, datasheet);
    EXPECT_LT(from_prior, 1.20) << "N = " << n;
    EXPECT_GT(from_prior, 0.85) << "N = " << n;
    EXPECT_LT(datasheet, 1.20) << "N = " << n;
  }
}

}  // namespace
}  // namespace accelcal::calib
