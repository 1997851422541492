// The solver's internal parameterisation, shared by the cost functors, covariance, next-best
// search and the tests that compute Cramer-Rao bounds.
//
// Readings are first normalised to nominal g: q = kappa (p - c) (kappa g per input unit, c a
// fixed centre: 0 for g/m/s^2/counts, the ellipsoid-fit centre for raw). The model is then
//   a / g = N (q - beta),  N upper triangular (~identity), beta (~0, in g),
// with theta = [n00 n01 n02 n11 n12 n22 beta0 beta1 beta2]. In input units this is
//   M = g kappa N,  b = c + beta / kappa,
// a diagonal, fixed map, so every parameter is O(1) whatever the input units.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"

namespace accelcal::calib {

inline constexpr int kNumParams = 9;
using ParamVector = Eigen::Matrix<double, kNumParams, 1>;
using ParamMatrix = Eigen::Matrix<double, kNumParams, kNumParams>;

// Position of N(r, c) (r <= c) in theta.
inline constexpr std::array<std::array<int, 3>, 3> kNIndex{{{0, 1, 2}, {-1, 3, 4}, {-1, -1, 5}}};
inline constexpr int kBetaIndex = 6;
inline constexpr std::array<const char*, kNumParams> kParamNames{"m00", "m01", "m02", "m11", "m12",
                                                                 "m22", "b0",  "b1",  "b2"};

// Which parameters a model estimates (the others stay at identity / zero).
std::array<bool, kNumParams> free_parameters(Model model);
std::vector<int> free_indices(Model model);

Eigen::Matrix3d n_matrix(const ParamVector& theta);
Eigen::Vector3d beta_vector(const ParamVector& theta);
ParamVector make_theta(const Eigen::Matrix3d& n, const Eigen::Vector3d& beta);

struct InputFrame {
  double gravity_mps2 = 9.80665;
  double kappa = 1.0;                                // nominal g per input unit
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // input units

  Eigen::Vector3d normalise(const Eigen::Vector3d& p) const { return kappa * (p - center); }
  Eigen::Matrix3d matrix(const ParamVector& theta) const;  // M, input units -> m/s^2
  Eigen::Vector3d bias(const ParamVector& theta) const;    // b, input units
  // d(output parameter)/d(theta_j): M entries scale by g kappa, b entries by 1 / kappa.
  ParamVector output_scale() const;
};

// Jacobian of a/g = N (q - beta) w.r.t. theta at the reading whose corrected direction is the
// unit vector u (so q - beta = N^-1 u): 3 x 9.
Eigen::Matrix<double, 3, kNumParams> correction_jacobian(const ParamVector& theta,
                                                         const Eigen::Vector3d& u);

// E_u[A(u)^T A(u)] for u uniform on the sphere (closed form): the predicted mean squared error
// of the corrected acceleration (in g^2) is trace(Q C) for a parameter covariance C.
ParamMatrix error_weight(const ParamVector& theta);

// Predicted RMS error (mg) over all directions for the covariance `c` of the free parameters
// listed in `free` (c is |free| x |free|).
double predicted_rms_error_mg(const ParamVector& theta, const std::vector<int>& free,
                              const Eigen::MatrixXd& c);

// Gradient of the norm residual |N (q - beta)| - 1 for a reading whose corrected direction is u.
ParamVector norm_residual_gradient(const ParamVector& theta, const Eigen::Vector3d& u);

}  // namespace accelcal::calib
