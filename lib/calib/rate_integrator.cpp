#include "calib/rate_integrator.hpp"

#include <cmath>

namespace accelcal::calib {

namespace {

// The coefficients of Exp and J_r for angle^2 = t2:
//   Exp(phi) = I + a K + b K^2,  J_r(phi) = I - b K + c K^2,  K = [phi]x,  K^2 = phi phi^T - t2 I
// a = sin t / t, b = (1 - cos t) / t^2, c = (t - sin t) / t^3; below t = 0.01 their series to
// t^4 (exact to double precision there, where the closed forms lose digits to cancellation).
struct So3Coefficients {
  double a, b, c;
};

So3Coefficients coefficients(double t2) {
  if (t2 < 1e-4) {
    return {1.0 - t2 / 6.0 + t2 * t2 / 120.0, 0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0};
  }
  const double t = std::sqrt(t2);
  const double sn = std::sin(t), cs = std::cos(t);
  return {sn / t, (1.0 - cs) / t2, (t - sn) / (t2 * t)};
}

// I + a K + beta K^2 written out (a sign flip of a gives J_r's form with beta = c).
Eigen::Matrix3d rodrigues_form(const Eigen::Vector3d& p, double t2, double a, double beta) {
  const double x = p.x(), y = p.y(), z = p.z();
  const double d = 1.0 - beta * t2;
  Eigen::Matrix3d r;
  r << d + beta * x * x, -a * z + beta * x * y, a * y + beta * x * z,  //
      a * z + beta * x * y, d + beta * y * y, -a * x + beta * y * z,   //
      -a * y + beta * x * z, a * x + beta * y * z, d + beta * z * z;
  return r;
}

}  // namespace

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm();
  const So3Coefficients k = coefficients(t2);
  return rodrigues_form(phi, t2, k.a, k.b);
}

Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm();
  const So3Coefficients k = coefficients(t2);
  return rodrigues_form(phi, t2, -k.b, k.c);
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
    const double t2 = phi.squaredNorm();
    const So3Coefficients k = coefficients(t2);  // one sin/cos for both
    r = r * rodrigues_form(phi, t2, k.a, k.b);
    if (with_sensitivity) {
      const Eigen::Matrix3d b = r * rodrigues_form(phi, t2, -k.b, k.c);
      // d(phi)/d(M(row, c)) = e_row u(c): columns 3 row .. 3 row + 2 of S gain b.col(row) u^T.
      for (int row = 0; row < 3; ++row)
        s.block<3, 3>(0, 3 * row).noalias() += b.col(row) * u.transpose();
    }
  }
  out.rotation = r;
  if (with_sensitivity)
    out.sensitivity = r.transpose() * s;
  return out;
}

}  // namespace accelcal::calib
