#include "calib/seed_formulation.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <numbers>

namespace accelcal::calib {

namespace {

// Ry(beta)^T Rx(alpha)^T v: the paper's Tc(alpha, beta, 0)^T applied to v.
template <typename T>
void rotate_to_gravity_frame(const T& alpha, const T& beta, const T* v, T* out) {
  using std::cos;
  using std::sin;
  const T ca = cos(alpha), sa = sin(alpha), cb = cos(beta), sb = sin(beta);
  const T w1 = ca * v[1] + sa * v[2];  // Rx(alpha)^T
  const T w2 = -sa * v[1] + ca * v[2];
  out[0] = cb * v[0] - sb * w2;  // Ry(beta)^T
  out[1] = w1;
  out[2] = sb * v[0] + cb * w2;
}

// Tc(alpha_i, beta_i, 0)^T diag(k) p_i - t_i: three residuals, m/s^2.
struct SeedEquation {
  SeedEquation(const Eigen::Vector3d& p, const Eigen::Vector3d& t) : p_(p), t_(t) {}

  template <typename T>
  bool operator()(const T* k, const T* angles, T* residual) const {
    const T q[3] = {k[0] * T(p_.x()), k[1] * T(p_.y()), k[2] * T(p_.z())};
    T r[3];
    rotate_to_gravity_frame(angles[0], angles[1], q, r);
    for (int a = 0; a < 3; ++a)
      residual[a] = r[a] - T(t_(a));
    return true;
  }

 private:
  Eigen::Vector3d p_;
  Eigen::Vector3d t_;
};

// Initial angles: the best of a coarse grid (the map from angles to directions has no simple
// inverse for an arbitrary target).
std::array<double, 2> initial_angles(const Eigen::Vector3d& p, const Eigen::Vector3d& t) {
  constexpr int kSteps = 36;
  const Eigen::Vector3d q = p.normalized() * t.norm();
  std::array<double, 2> best{0.0, 0.0};
  double best_err = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kSteps; ++i) {
    for (int j = 0; j < kSteps; ++j) {
      const double a = -std::numbers::pi + 2.0 * std::numbers::pi * i / kSteps;
      const double b = -std::numbers::pi + 2.0 * std::numbers::pi * j / kSteps;
      double r[3];
      rotate_to_gravity_frame(a, b, q.data(), r);
      const double err = (Eigen::Vector3d(r[0], r[1], r[2]) - t).squaredNorm();
      if (err < best_err) {
        best_err = err;
        best = {a, b};
      }
    }
  }
  return best;
}

}  // namespace

Eigen::Vector3d seed_paper_target(std::size_t i, double gravity_mps2) {
  switch (i % 3) {
    case 0:
      return {0.0, 0.0, gravity_mps2};
    case 1:
      return {0.0, -gravity_mps2, 0.0};
    default:
      return {gravity_mps2, 0.0, 0.0};
  }
}

SeedFormulationResult solve_seed_formulation(const std::vector<Eigen::Vector3d>& means,
                                             double gravity_mps2,
                                             const std::vector<Eigen::Vector3d>& targets) {
  SeedFormulationResult result;
  const std::size_t n = means.size();
  std::vector<std::array<double, 2>> angles(n);
  ceres::Problem problem;
  double* k = result.k.data();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d t = targets.empty() ? seed_paper_target(i, gravity_mps2) : targets[i];
    angles[i] = initial_angles(means[i], t);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<SeedEquation, 3, 3, 2>(new SeedEquation(means[i], t)),
        nullptr, k, angles[i].data());
  }
  ceres::Solver::Options options;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-14;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.final_cost = summary.final_cost;
  for (const auto& a : angles) {
    result.alpha_rad.push_back(a[0]);
    result.beta_rad.push_back(a[1]);
  }
  return result;
}

}  // namespace accelcal::calib
