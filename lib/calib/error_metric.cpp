#include "calib/error_metric.hpp"

#include <Eigen/LU>
#include <cmath>

#include "calib/next_best.hpp"

namespace accelcal::calib {

double achieved_rms_error_mg(const Calibration& solved, const Calibration& truth) {
  // The reading per m/s^2 of true specific force: inverting a = M_t (p - b_t).
  const Eigen::Matrix3d reading_per_mps2 = truth.matrix.inverse();
  const std::vector<Eigen::Vector3d> directions = fibonacci_sphere(kErrorMetricDirections);
  double sum_sq = 0.0;
  for (const Eigen::Vector3d& u : directions) {
    const Eigen::Vector3d a = truth.gravity_mps2 * u;
    sum_sq += (solved.apply(reading_per_mps2 * a + truth.bias) - a).squaredNorm();
  }
  return 1000.0 * std::sqrt(sum_sq / static_cast<double>(directions.size())) / truth.gravity_mps2;
}

}  // namespace accelcal::calib
