// Applies a calibration to samples fast: a = M (p - b) with M upper triangular, written out so
// the compiler vectorises it. Real-time safe: no allocation, no throw, no logging.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>

#include "accelcal/calibration.hpp"

namespace accelcal::calib {

class Corrector {
 public:
  Corrector() = default;  // identity, zero bias
  explicit Corrector(const Calibration& calibration);
  Corrector(const Eigen::Matrix3d& matrix, const Eigen::Vector3d& bias);

  // One reading (input units) to m/s^2.
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const;
  // Many readings; `out` must have the size of `in` (extra outputs are left untouched).
  void apply(std::span<const Eigen::Vector3d> in, std::span<Eigen::Vector3d> out) const;
  // Interleaved x,y,z doubles (e.g. a sample buffer): `count` readings from `in` to `out`;
  // `in` and `out` may be the same buffer.
  void apply_interleaved(const double* in, double* out, std::size_t count) const;

  const Eigen::Matrix3d& matrix() const { return m_; }
  const Eigen::Vector3d& bias() const { return b_; }

 private:
  Eigen::Matrix3d m_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_ = Eigen::Vector3d::Zero();
};

}  // namespace accelcal::calib
