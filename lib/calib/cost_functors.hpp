// Ceres cost functors (AutoDiffCostFunction) of the norm-form solver; see model_params.hpp for
// the parameter layout.
#pragma once

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "calib/model_params.hpp"

namespace accelcal::calib {

// One orientation: (|N (q - beta)| - 1) / sigma, q the normalised hold mean, sigma the standard
// deviation of that residual from the hold's own noise and sample count (in g).
struct NormResidual {
  NormResidual(const Eigen::Vector3d& q, double sigma) : q_(q), inv_sigma_(1.0 / sigma) {}

  template <typename T>
  bool operator()(const T* theta, T* residual) const {
    const T d0 = T(q_.x()) - theta[kBetaIndex];
    const T d1 = T(q_.y()) - theta[kBetaIndex + 1];
    const T d2 = T(q_.z()) - theta[kBetaIndex + 2];
    const T a0 = theta[0] * d0 + theta[1] * d1 + theta[2] * d2;
    const T a1 = theta[3] * d1 + theta[4] * d2;
    const T a2 = theta[5] * d2;
    residual[0] = (ceres::sqrt(a0 * a0 + a1 * a1 + a2 * a2) - T(1.0)) * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* create(const Eigen::Vector3d& q, double sigma) {
    return new ceres::AutoDiffCostFunction<NormResidual, 1, kNumParams>(new NormResidual(q, sigma));
  }

 private:
  Eigen::Vector3d q_;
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
