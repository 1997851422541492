#include "calib/error_bound.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "accelcal/error.hpp"

namespace accelcal::calib {

double error_bound_90(const Eigen::MatrixXd& q, const Eigen::MatrixXd& covariance) {
  if (q.rows() != q.cols() || covariance.rows() != covariance.cols() ||
      q.rows() != covariance.rows())
    throw Error("error_bound_90", "Q and the covariance must be square and of one size");
  // C^1/2 from C's eigen-decomposition (C may be singular: a parameter held fixed).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> c_eig(covariance);
  const Eigen::VectorXd root = c_eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const Eigen::MatrixXd c_half =
      c_eig.eigenvectors() * root.asDiagonal() * c_eig.eigenvectors().transpose();
  const Eigen::MatrixXd s = c_half * q * c_half;
  const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                     0.5 * (s + s.transpose()), Eigen::EigenvaluesOnly)
                                     .eigenvalues()
                                     .cwiseMax(0.0);
  const double sum = lambda.sum(), sum_sq = lambda.squaredNorm();
  if (!(sum > 0.0))
    return 0.0;
  const double nu = sum * sum / sum_sq, scale = sum_sq / sum;
  // Wilson-Hilferty: (X / nu)^(1/3) is nearly normal, mean 1 - 2 / (9 nu), variance 2 / (9 nu).
  const double v = 2.0 / (9.0 * nu);
  constexpr double kNormal90 = 1.2815515655446004;  // the standard normal's 90 % quantile
  const double cube = std::max(0.0, 1.0 - v + kNormal90 * std::sqrt(v));
  return std::sqrt(scale * nu * cube * cube * cube);
}

}  // namespace accelcal::calib
