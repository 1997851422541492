// Ceres cost functors (AutoDiffCostFunction) of the norm-form solver; see model_params.hpp for
// the parameter layout.
#pragma once

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "calib/model_params.hpp"

namespace accelcal::calib {

// One orientation: (|D N (q - beta - gamma dt)| - 1) / sigma, q the normalised hold mean, dt its
// temperature minus T0 (0 without temperature terms), sigma the standard deviation of that
// residual from the hold's own noise and sample count (in g).
struct NormResidual {
  NormResidual(const Eigen::Vector3d& q, double dt, double sigma)
      : q_(q), dt_(dt), inv_sigma_(1.0 / sigma) {}

  template <typename T>
  bool operator()(const T* theta, T* residual) const {
    const T dt(dt_);
    const T d0 = T(q_.x()) - theta[kBetaIndex] - theta[kGammaIndex] * dt;
    const T d1 = T(q_.y()) - theta[kBetaIndex + 1] - theta[kGammaIndex + 1] * dt;
    const T d2 = T(q_.z()) - theta[kBetaIndex + 2] - theta[kGammaIndex + 2] * dt;
    const T a0 = (theta[0] * d0 + theta[1] * d1 + theta[2] * d2) * (T(1.0) + theta[kKIndex] * dt);
    const T a1 = (theta[3] * d1 + theta[4] * d2) * (T(1.0) + theta[kKIndex + 1] * dt);
    const T a2 = theta[5] * d2 * (T(1.0) + theta[kKIndex + 2] * dt);
    residual[0] = (ceres::sqrt(a0 * a0 + a1 * a1 + a2 * a2) - T(1.0)) * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* create(const Eigen::Vector3d& q, double dt, double sigma) {
    return new ceres::AutoDiffCostFunction<NormResidual, 1, kNumParams>(
        new NormResidual(q, dt, sigma));
  }

 private:
  Eigen::Vector3d q_;
  double dt_;
  double inv_sigma_;
};

// Gaussian prior on each parameter: (theta_j - mean_j) / std_j; inv_std_j = 0 means no prior.
struct PriorResidual {
  PriorResidual(const ParamVector& mean, const ParamVector& inv_std)
      : mean_(mean), inv_std_(inv_std) {}

  template <typename T>
  bool operator()(const T* theta, T* residual) const {
    for (int j = 0; j < kNumParams; ++j)
      residual[j] = (theta[j] - T(mean_(j))) * inv_std_(j);
    return true;
  }

  static ceres::CostFunction* create(const ParamVector& mean, const ParamVector& inv_std) {
    return new ceres::AutoDiffCostFunction<PriorResidual, kNumParams, kNumParams>(
        new PriorResidual(mean, inv_std));
  }

 private:
  ParamVector mean_;
  ParamVector inv_std_;
};

}  // namespace accelcal::calib
