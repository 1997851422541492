// What a calibration achieves against a simulator's truth (the exact correction of the
// simulated sensor), for tests that check a solve end to end. Needs accelcal::calib linked.
#pragma once

#include <Eigen/LU>
#include <cmath>

#include "accelcal/calibration.hpp"
#include "calib/next_best.hpp"

namespace accelcal::test {

// RMS over the sphere of |a_est - a_true| in mg: for each direction u the true sensor reads
// p = M_true^-1 g u + b_true, which `est` corrects to M (p - b). The same measure as the
// solver's predicted_rms_error_mg and `accelcal solve --truth` (`accelctl show --truth` prints
// the RMS per axis, this divided by sqrt(3)).
inline double achieved_error_mg(const Calibration& est, const Calibration& truth,
                                int directions = 1000) {
  const Eigen::Matrix3d reading_per_mps2 = truth.matrix.inverse();
  double sum_sq = 0.0;
  for (const Eigen::Vector3d& u : calib::fibonacci_sphere(directions)) {
    const Eigen::Vector3d a = truth.gravity_mps2 * u;
    sum_sq += (est.apply(reading_per_mps2 * a + truth.bias) - a).squaredNorm();
  }
  return 1000.0 * std::sqrt(sum_sq / static_cast<double>(directions)) / truth.gravity_mps2;
}

}  // namespace accelcal::test
