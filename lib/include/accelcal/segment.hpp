// A static segment: a stretch of the stream where the sensor was held still, already trimmed of
// its moving edges. Produced by the static detector, consumed by the orientation set.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace accelcal {

struct Segment {
  std::uint64_t first_index = 0;  // index of the first sample kept in the stream
  std::size_t count = 0;          // samples averaged
  double start_t_s = 0.0;
  double end_t_s = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();            // input units
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();        // per-axis sample variance, units^2
  double temp_c = std::numeric_limits<double>::quiet_NaN();  // mean temperature, NaN if none

  double duration_s() const { return end_t_s - start_t_s; }
};

}  // namespace accelcal
