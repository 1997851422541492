#include "calib/rate_integrator.hpp"

#include <cmath>

namespace accelcal::calib {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// Below this angle the series forms are exact to double precision (the next term is ~theta^4).
constexpr double kSmallAngle = 1e-5;

}  // namespace

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi) {
  const double theta2 = phi.squaredNorm();
  const Eigen::Matrix3d k = skew(phi);
  if (theta2 < kSmallAngle * kSmallAngle)
    return Eigen::Matrix3d::Identity() + k + 0.5 * k * k;
  const double theta = std::sqrt(theta2);
  return Eigen::Matrix3d::Identity() + (std::sin(theta) / theta) * k +
         ((1.0 - std::cos(theta)) / theta2) * k * k;
}

Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& phi) {
  const double theta2 = phi.squaredNorm();
  const Eigen::Matrix3d k = skew(phi);
  if (theta2 < kSmallAngle * kSmallAngle)
    return Eigen::Matrix3d::Identity() - 0.5 * k + (1.0 / 6.0) * k * k;
  const double theta = std::sqrt(theta2);
  return Eigen::Matrix3d::Identity() - ((1.0 - std::cos(theta)) / theta2) * k +
         ((theta - std::sin(theta)) / (theta2 * theta)) * k * k;
}

IntegratedRotation integrate_rates(std::span<const double> t_s,
                                   std::span<const Eigen::Vector3d> rates, std::size_t first,
                                   std::size_t last, const Eigen::Matrix3d& m,
                                   const Eigen::Vector3d& bias, bool with_sensitivity) {
  IntegratedRotation out;
  // S = sum_i R_(<=i) J_r(phi_i) d(phi_i)/d(vec M); then d(theta) = R^T S d(vec M), because
  // perturbing step i by d moves the end by R_(>i)^T J_r d and R_(>i) = R_(<=i)^T R.
  Eigen::Matrix<double, 3, 9> s = Eigen::Matrix<double, 3, 9>::Zero();
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (std::size_t i = first; i < last; ++i) {
    const double dt = t_s[i + 1] - t_s[i];
    const Eigen::Vector3d u = (0.5 * (rates[i] + rates[i + 1]) - bias) * dt;
    const Eigen::Vector3d phi = m * u;
    r = r * so3_exp(phi);
    if (with_sensitivity) {
      const Eigen::Matrix3d b = r * so3_right_jacobian(phi);
      // d(phi)/d(M(row, c)) = e_row u(c): column 3 row + c of S gains b.col(row) u(c).
      for (int row = 0; row < 3; ++row) {
        for (int c = 0; c < 3; ++c)
          s.col(3 * row + c) += b.col(row) * u[c];
      }
    }
  }
  out.rotation = r;
  if (with_sensitivity)
    out.sensitivity = r.transpose() * s;
  return out;
}

}  // namespace accelcal::calib
