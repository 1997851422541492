// The seed paper's own formulation (angles per orientation, gamma = 0, right-hand sides
// (0,0,g), (0,-g,0), (g,0,0)) gives the same k as the norm form |diag(k) p| = g.
#include <gtest/gtest.h>

#include <random>

#include "calib/seed_formulation.hpp"
#include "calib/solver.hpp"
#include "sim_holds.hpp"

namespace accelcal::calib {
namespace {

constexpr double kG = 9.80665;
const Eigen::Vector3d kTrueK(0.971, 1.005, 1.051);  // of the size the paper found

// Hold means in m/s^2 for corrected directions `dirs` (a = diag(k) p).
std::vector<Orientation> paper_holds(const std::vector<Eigen::Vector3d>& dirs, double sigma_mps2,
                                     std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Orientation> out;
  for (const auto& u : dirs) {
    Orientation o;
    o.mean = (kG * u.normalized()).cwiseQuotient(kTrueK);
    for (int a = 0; a < 3; ++a)
      o.mean(a) += sigma_mps2 / std::sqrt(300.0) * g(rng);
    // Noise variance sigma^2 / k_a^2 per axis makes every hold's norm residual equally noisy,
    // so the norm form's weights are equal, as in the seed form.
    o.variance = Eigen::Vector3d::Constant(std::max(sigma_mps2 * sigma_mps2, 1e-12))
                     .cwiseQuotient(kTrueK.cwiseAbs2());
    o.samples = 300;
    out.push_back(o);
  }
  return out;
}

std::vector<Eigen::Vector3d> means_of(const std::vector<Orientation>& holds) {
  std::vector<Eigen::Vector3d> m;
  for (const auto& h : holds)
    m.push_back(h.mean);
  return m;
}

Eigen::Vector3d norm_form_k(const std::vector<Orientation>& holds) {
  SolverOptions o;
  o.model = Model::kPaper;
  o.units = InputUnits::kMps2;
  const SolveResult r = solve(holds, o);
  EXPECT_TRUE(r.accepted) << r.reason;
  return r.calibration.matrix.diagonal();  // m/s^2 in, m/s^2 out: M = diag(k)
}

// The paper's experiment: z up, then turned about x until -y is up, then x up; three holds.
const std::vector<Eigen::Vector3d> kPaperPoses{
    {0.08, -0.12, 1.0}, {0.0, -1.0, 0.17}, {1.0, 0.1, -0.06}};

TEST(SeedFormulation, PaperExperimentGivesTheNormFormK) {
  std::mt19937_64 rng(11);
  const auto holds = paper_holds(kPaperPoses, 0.0, rng);
  const SeedFormulationResult seed = solve_seed_formulation(means_of(holds), kG);
  ASSERT_TRUE(seed.converged);
  EXPECT_LT(seed.final_cost, 1e-16);
  const Eigen::Vector3d k_norm = norm_form_k(holds);
  EXPECT_LT((seed.k - kTrueK).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((seed.k - k_norm).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(SeedFormulation, ManyNoisyPosesAgreeWithNormForm) {
  // With gamma = 0 the targets (0,0,g) and (g,0,0) reach every direction, so the seed form
  // minimises sum (|diag(k) p| - g)^2 like the (here equally weighted) norm form.
  std::mt19937_64 rng(12);
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 12; ++i)
    dirs.push_back(test::random_direction(rng));
  const auto holds = paper_holds(dirs, 0.0343, rng);  // 3.5 mg per sample
  std::vector<Eigen::Vector3d> targets;
  for (std::size_t i = 0; i < dirs.size(); ++i)
    targets.push_back(i % 2 == 0 ? Eigen::Vector3d(0, 0, kG) : Eigen::Vector3d(kG, 0, 0));
  const SeedFormulationResult seed = solve_seed_formulation(means_of(holds), kG, targets);
  ASSERT_TRUE(seed.converged);
  const Eigen::Vector3d k_norm = norm_form_k(holds);
  EXPECT_LT((seed.k - k_norm).cwiseAbs().maxCoeff(), 1e-7)
      << seed.k.transpose() << " vs " << k_norm.transpose();
  // k_a is fixed by the holds' projections on axis a: for random directions E[u_a^4] = 1/5,
  // so its standard error is (sigma of a hold mean / g) * sqrt(5 / N). Four of them.
  const double relative_sigma_of_mean = 0.0343 / std::sqrt(300.0) / kG;
  const double k_standard_error =
      relative_sigma_of_mean * std::sqrt(5.0 / static_cast<double>(dirs.size()));
  EXPECT_LT((seed.k - kTrueK).cwiseAbs().maxCoeff(), 4.0 * k_standard_error);
}

TEST(SeedFormulation, MinusYTargetWithGammaZeroOnlyReachesTheYZCircle) {
  // A finding, not a feature: Rx(alpha) Ry(beta) leaves (0,-g,0) in the y-z plane, so a hold
  // assigned (0,-g,0) whose reading has an x component cannot satisfy its equations.
  std::mt19937_64 rng(13);
  const auto holds = paper_holds({{0.0, 0.0, 1.0}, {0.3, -1.0, 0.0}, {1.0, 0.0, 0.2}}, 0.0, rng);
  const SeedFormulationResult seed = solve_seed_formulation(means_of(holds), kG);
  EXPECT_GT(seed.final_cost, 1e-3);  // (m/s^2)^2: far from solvable
}

}  // namespace
}  // namespace accelcal::calib
