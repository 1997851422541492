// The simulated sensor's true orientation behind what the daemon reports: for a hold whose raw
// mean points along `raw_dir` (unit, nominal g), the true up direction is that of the point
// s * raw_dir that the truth corrects to |a| = g (the quadratic in s of |M (s d - b)| = g).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "accelcal/calibration.hpp"

namespace accelcal::test {

inline Eigen::Vector3d true_up(const Calibration& truth, const Eigen::Vector3d& raw_dir) {
  const Eigen::Vector3d u = truth.matrix * raw_dir, v = truth.matrix * truth.bias;
  const double g = truth.gravity_mps2, uv = u.dot(v);
  const double s =
      (uv + std::sqrt(uv * uv - u.squaredNorm() * (v.squaredNorm() - g * g))) / u.squaredNorm();
  return (s * u - v).normalized();
}

}  // namespace accelcal::test
