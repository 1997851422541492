// Applies a calibration to samples fast: a = M (p - b), exactly as Calibration::apply does, for
// any 3x3 M (a full one too: a level alignment rotates the upper-triangular solution). When M
// is exactly upper triangular (what the solver's model gives) the three products with its
// zero lower triangle are skipped; that is exact, since they add nothing. Real-time safe: no
// allocation, no throw, no logging.
//
// A calibration's alignment R (the carrier's frame) is folded into the one matrix, R M, so it
// costs nothing per sample. Only with temperature terms too does it stay a second product
// (R D(T) M: the drift D(T) is diagonal in the chip's frame, not in the carrier's).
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

  // One reading (input units) to m/s^2 (at the reference temperature if the calibration has
  // temperature terms).
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const;
  // One reading at its temperature: a = D(T) M (p - b - c (T - T0)) (Calibration::apply); a
  // non-finite temp_c (not measured) means the reference temperature. Three multiply-adds and
  // three multiplications more than apply(p).
  Eigen::Vector3d apply(const Eigen::Vector3d& p, double temp_c) const;
  bool has_temperature() const { return has_temperature_; }
  // Many readings; `out` must have the size of `in` (extra outputs are left untouched).
  void apply(std::span<const Eigen::Vector3d> in, std::span<Eigen::Vector3d> out) const;
  // Interleaved x,y,z doubles (e.g. a sample buffer): `count` readings from `in` to `out`;
  // `in` and `out` may be the same buffer.
  void apply_interleaved(const double* in, double* out, std::size_t count) const;

  const Eigen::Matrix3d& matrix() const { return m_; }
  const Eigen::Vector3d& bias() const { return b_; }
  // Whether the lower triangle of M is exactly zero (the fast path is taken).
  bool upper_triangular() const { return upper_; }
  // Whether an alignment is applied as a second product (only with temperature terms).
  bool rotates_after_drift() const { return rotate_after_; }

 private:
  Eigen::Vector3d apply_matrix(const Eigen::Vector3d& p) const;  // M (p - b), M as folded

  Eigen::Matrix3d m_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_ = Eigen::Vector3d::Zero();
  bool upper_ = true;
  bool has_temperature_ = false;
  double reference_c_ = 0.0;
  Eigen::Vector3d bias_per_c_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d scale_per_c_ = Eigen::Vector3d::Zero();
  bool rotate_after_ = false;
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();  // only with rotate_after_
};

}  // namespace accelcal::calib
