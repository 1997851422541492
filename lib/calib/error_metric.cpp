#include "calib/error_metric.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "calib/next_best.hpp"

namespace accelcal::calib {

double achieved_rms_error_mg(const Calibration& solved, const Calibration& truth) {
  return achieved_rms_error_mg(solved, truth, std::numeric_limits<double>::quiet_NaN());
}

double achieved_rms_error_mg(const Calibration& solved, const Calibration& truth, double temp_c) {
  return achieved_rms_error_mg(solved, truth, fibonacci_sphere(kErrorMetricDirections), temp_c);
}

double achieved_rms_error_mg(const Calibration& solved, const Calibration& truth,
                             const std::vector<Eigen::Vector3d>& directions, double temp_c) {
  // The reading per m/s^2 of true specific force: inverting a = M_t(T) (p - b_t(T)).
  const Eigen::Matrix3d reading_per_mps2 = truth.matrix_at(temp_c).inverse();
  const Eigen::Vector3d bias = truth.bias_at(temp_c);
  double sum_sq = 0.0;
  for (const Eigen::Vector3d& u : directions) {
    const Eigen::Vector3d a = truth.gravity_mps2 * u;
    sum_sq += (solved.apply(reading_per_mps2 * a + bias, temp_c) - a).squaredNorm();
  }
  return 1000.0 * std::sqrt(sum_sq / static_cast<double>(directions.size())) / truth.gravity_mps2;
}

double achieved_reachable_rms_error_mg(const Calibration& solved, const Calibration& truth,
                                       double temp_c) {
  if (!solved.reachable)
    return std::numeric_limits<double>::quiet_NaN();
  return achieved_rms_error_mg(
      solved, truth,
      fibonacci_cap(kErrorMetricDirections, solved.reachable->up, solved.reachable->tilt_deg),
      temp_c);
}

}  // namespace accelcal::calib
