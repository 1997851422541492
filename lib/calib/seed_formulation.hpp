// The seed paper's own formulation (Kaplya, Savitsky, Masnikov): unknown scale factors k and,
// per orientation, rotation angles alpha_i, beta_i (gamma_i = 0) such that
//   Tc(alpha_i, beta_i, 0)^T diag(k) p_i = t_i,   Tc = Rx(alpha) Ry(beta) Rz(gamma),
// with the paper's right-hand sides t = (0,0,g), (0,-g,0), (g,0,0) (cycled for more than three
// orientations). Solved with Ceres LM. Kept as a cross-check of the norm form |diag(k) p| = g.
//
// Note: with gamma = 0, Rx(alpha) Ry(beta) maps (0,0,g) and (g,0,0) onto the whole sphere, but
// leaves (0,-g,0) on the y-z circle: an orientation assigned (0,-g,0) is consistent only if its
// corrected reading has no x component (the paper turns the sensor about x to reach it).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace accelcal::calib {

struct SeedFormulationResult {
  Eigen::Vector3d k = Eigen::Vector3d::Ones();  // scale factors: a = diag(k) p (p in m/s^2)
  std::vector<double> alpha_rad;
  std::vector<double> beta_rad;
  double final_cost = 0.0;  // 0.5 * sum of squared equation residuals, (m/s^2)^2
  bool converged = false;
};

// The paper's right-hand side for orientation i: (0,0,g), (0,-g,0), (g,0,0), cycled.
Eigen::Vector3d seed_paper_target(std::size_t i, double gravity_mps2);

// `means` in m/s^2 (the paper's p_i). `targets` empty = the paper's, cycled; otherwise one per
// orientation, each of norm g. Initial angles come from the readings' directions.
SeedFormulationResult solve_seed_formulation(const std::vector<Eigen::Vector3d>& means,
                                             double gravity_mps2,
                                             const std::vector<Eigen::Vector3d>& targets = {});

}  // namespace accelcal::calib
