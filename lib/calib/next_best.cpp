#include "calib/next_best.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace accelcal::calib {

std::vector<Eigen::Vector3d> fibonacci_sphere(int n) {
  std::vector<Eigen::Vector3d> points;
  if (n <= 0)
    return points;
  points.reserve(static_cast<std::size_t>(n));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    points.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return points;
}

std::vector<Eigen::Vector3d> fibonacci_cap(int n, const Eigen::Vector3d& centre,
                                           double max_angle_deg) {
  std::vector<Eigen::Vector3d> points;
  if (n <= 0)
    return points;
  points.reserve(static_cast<std::size_t>(n));
  // Equal area: z = cos(angle) uniform in [cos(max), 1], about +z, then turned onto the centre.
  const double zmin = std::cos(std::clamp(max_angle_deg, 0.0, 180.0) * std::numbers::pi / 180.0);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const Eigen::Quaterniond turn =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), centre.normalized());
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (1.0 - zmin) * (i + 0.5) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    points.push_back(turn * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z));
  }
  return points;
}

ReachableCap reachable_cap(const Eigen::Vector3d& up, double tilt_deg, int points) {
  ReachableCap cap;
  cap.directions = fibonacci_cap(std::max(points, kReachablePoints), up, tilt_deg);
  const Eigen::Vector3d centre = up.normalized();
  const double band_cos = std::cos(kGuidanceBand * tilt_deg * std::numbers::pi / 180.0);
  for (const Eigen::Vector3d& u : cap.directions) {
    if (u.dot(centre) <= band_cos)
      cap.candidates.push_back(u);
  }
  return cap;
}

Eigen::MatrixXd error_weight_over(const ParamVector& theta, const std::vector<int>& free,
                                  const std::vector<Eigen::Vector3d>& directions) {
  const auto k = static_cast<Eigen::Index>(free.size());
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(k, k);
  Eigen::Matrix<double, 3, Eigen::Dynamic> a(3, k);
  for (const Eigen::Vector3d& u : directions) {
    const Eigen::Matrix<double, 3, kNumParams> full = correction_jacobian(theta, u);
    for (Eigen::Index j = 0; j < k; ++j)
      a.col(j) = full.col(free[static_cast<std::size_t>(j)]);
    q.noalias() += a.transpose() * a;
  }
  if (!directions.empty())
    q /= static_cast<double>(directions.size());
  return q;
}

NextBestPose next_best_orientation(const ParamVector& theta, const std::vector<int>& free,
                                   const Eigen::MatrixXd& covariance,
                                   const Eigen::Matrix3d& mean_noise, int candidates) {
  const auto k = static_cast<Eigen::Index>(free.size());
  const ParamMatrix q_full = error_weight(theta);
  Eigen::MatrixXd q(k, k);
  for (Eigen::Index i = 0; i < k; ++i) {
    for (Eigen::Index j = 0; j < k; ++j)
      q(i, j) = q_full(free[static_cast<std::size_t>(i)], free[static_cast<std::size_t>(j)]);
  }
  return next_best_orientation(theta, free, covariance, mean_noise, fibonacci_sphere(candidates),
                               q);
}

NextBestPose next_best_orientation(const ParamVector& theta, const std::vector<int>& free,
                                   const Eigen::MatrixXd& covariance,
                                   const Eigen::Matrix3d& mean_noise,
                                   const std::vector<Eigen::Vector3d>& candidates,
                                   const Eigen::MatrixXd& q) {
  const auto k = static_cast<Eigen::Index>(free.size());
  const Eigen::MatrixXd cqc = covariance * q * covariance;
  const double mse = (q * covariance).trace();
  const Eigen::Matrix3d n = n_matrix(theta);

  NextBestPose best;
  best.current_rms_mg = 1000.0 * std::sqrt(std::max(mse, 0.0));
  best.predicted_rms_mg = best.current_rms_mg;
  double best_gain = -1.0;
  Eigen::VectorXd j(k);
  for (const Eigen::Vector3d& u : candidates) {
    const ParamVector grad = norm_residual_gradient(theta, u);
    for (Eigen::Index i = 0; i < k; ++i)
      j(i) = grad(free[static_cast<std::size_t>(i)]);
    const Eigen::Vector3d nu = n.transpose() * u;  // d residual / d q
    const double noise = nu.dot(mean_noise * nu);
    const double gain = j.dot(cqc * j) / (noise + j.dot(covariance * j));
    if (gain > best_gain) {
      best_gain = gain;
      best.direction = u;
      best.predicted_rms_mg = 1000.0 * std::sqrt(std::max(mse - gain, 0.0));
    }
  }
  return best;
}

}  // namespace accelcal::calib
