// One accelerometer reading as the calibration engine sees it: a time and a vector in the
// input's own units (g, m/s^2 or raw counts: the engine never assumes which).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace accelcal {

struct Sample {
  double t_s = 0.0;                                          // seconds, monotonic (any origin)
  Eigen::Vector3d v = Eigen::Vector3d::Zero();               // input units
  double temp_c = std::numeric_limits<double>::quiet_NaN();  // NaN when not measured
};

}  // namespace accelcal
