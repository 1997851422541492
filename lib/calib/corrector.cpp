#include "calib/corrector.hpp"

#include <cmath>

namespace accelcal::calib {

namespace {

// R M when the rotation can be folded in (no temperature terms), else M.
Eigen::Matrix3d folded_matrix(const Calibration& c) {
  if (c.alignment && !c.temperature)
    return c.alignment->rotation * c.matrix;
  return c.matrix;
}

}  // namespace

Corrector::Corrector(const Calibration& calibration)
    : Corrector(folded_matrix(calibration), calibration.bias) {
  if (const auto& t = calibration.temperature) {
    has_temperature_ = true;
    reference_c_ = t->reference_c;
    bias_per_c_ = t->bias_per_c;
    scale_per_c_ = t->scale_per_c;
    if (calibration.alignment) {
      rotate_after_ = true;
      rotation_ = calibration.alignment->rotation;
    }
  }
}

Corrector::Corrector(const Eigen::Matrix3d& matrix, const Eigen::Vector3d& bias)
    : m_(matrix),
      b_(bias),
      upper_(matrix(1, 0) == 0.0 && matrix(2, 0) == 0.0 && matrix(2, 1) == 0.0) {}

Eigen::Vector3d Corrector::apply_matrix(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - b_;
  if (upper_)
    return {m_(0, 0) * d.x() + m_(0, 1) * d.y() + m_(0, 2) * d.z(),
            m_(1, 1) * d.y() + m_(1, 2) * d.z(), m_(2, 2) * d.z()};
  return m_ * d;
}

Eigen::Vector3d Corrector::apply(const Eigen::Vector3d& p) const {
  if (rotate_after_)
    return rotation_ * apply_matrix(p);
  return apply_matrix(p);
}

Eigen::Vector3d Corrector::apply(const Eigen::Vector3d& p, double temp_c) const {
  if (!has_temperature_ || !std::isfinite(temp_c))
    return apply(p);
  const double dt = temp_c - reference_c_;
  const Eigen::Vector3d chip =
      apply_matrix(p - bias_per_c_ * dt).cwiseProduct(Eigen::Vector3d::Ones() + scale_per_c_ * dt);
  return rotate_after_ ? Eigen::Vector3d(rotation_ * chip) : chip;
}

void Corrector::apply(std::span<const Eigen::Vector3d> in, std::span<Eigen::Vector3d> out) const {
  const std::size_t n = in.size() < out.size() ? in.size() : out.size();
  for (std::size_t i = 0; i < n; ++i)
    out[i] = apply(in[i]);
}

void Corrector::apply_interleaved(const double* in, double* out, std::size_t count) const {
  if (rotate_after_) {  // temperature terms and an alignment: the rare, slower case
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3d a = apply(Eigen::Vector3d(in[3 * i], in[3 * i + 1], in[3 * i + 2]));
      out[3 * i] = a.x();
      out[3 * i + 1] = a.y();
      out[3 * i + 2] = a.z();
    }
    return;
  }
  const double m00 = m_(0, 0), m01 = m_(0, 1), m02 = m_(0, 2);
  const double m10 = m_(1, 0), m11 = m_(1, 1), m12 = m_(1, 2);
  const double m20 = m_(2, 0), m21 = m_(2, 1), m22 = m_(2, 2);
  const double b0 = b_.x(), b1 = b_.y(), b2 = b_.z();
  if (upper_) {
    for (std::size_t i = 0; i < count; ++i) {
      const double dx = in[3 * i] - b0;
      const double dy = in[3 * i + 1] - b1;
      const double dz = in[3 * i + 2] - b2;
      out[3 * i] = m00 * dx + m01 * dy + m02 * dz;
      out[3 * i + 1] = m11 * dy + m12 * dz;
      out[3 * i + 2] = m22 * dz;
    }
    return;
  }
  for (std::size_t i = 0; i < count; ++i) {
    const double dx = in[3 * i] - b0;
    const double dy = in[3 * i + 1] - b1;
    const double dz = in[3 * i + 2] - b2;
    out[3 * i] = m00 * dx + m01 * dy + m02 * dz;
    out[3 * i + 1] = m10 * dx + m11 * dy + m12 * dz;
    out[3 * i + 2] = m20 * dx + m21 * dy + m22 * dz;
  }
}

}  // namespace accelcal::calib
