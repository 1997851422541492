// A distinct orientation: one or more static segments whose gravity directions agree, merged
// with sample weights. This is what the solver consumes: one residual per orientation.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <limits>

namespace accelcal {

struct Orientation {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();      // sample-weighted mean, input units
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();  // pooled per-sample variance, units^2
  std::size_t samples = 0;   // still samples averaged (all of them count in the weight)
  std::size_t segments = 0;  // how many holds were merged into this orientation
  double temp_c = std::numeric_limits<double>::quiet_NaN();
  double first_t_s = 0.0;  // start of the first hold, for reports
  double last_t_s = 0.0;   // end of the latest hold

  // Variance of the mean reading per axis (the noise the solver weighs a residual by).
  Eigen::Vector3d mean_variance() const {
    return samples > 0 ? Eigen::Vector3d(variance / static_cast<double>(samples))
                       : Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  }
};

}  // namespace accelcal
