// The solver's internal parameterisation, shared by the cost functors, covariance, next-best
// search and the tests that compute Cramer-Rao bounds.
//
// Readings are first normalised to nominal g: q = kappa (p - c) (kappa g per input unit, c a
// fixed centre: 0 for g/m/s^2/counts, the ellipsoid-fit centre for raw). The model is then
//   a / g = D(dt) N (q - beta - gamma dt),  D(dt) = diag(1 + k dt),  dt = T - T0,
// N upper triangular (~identity), beta (~0, in g), gamma the zero-g offset's drift (g per C), k
// each corrected axis' relative scale drift (per C), T0 the reference temperature, with
//   theta = [n00 n01 n02 n11 n12 n22 beta0 beta1 beta2 gamma0 gamma1 gamma2 k0 k1 k2].
// Without temperature terms gamma and k stay at 0 (not free) and dt is 0. In input units this is
//   M = g kappa N,  b = c + beta / kappa,  bias_per_c = gamma / kappa,  scale_per_c = k,
// a diagonal, fixed map, so every parameter is O(1) whatever the input units (the drift terms
// are O(1) per C of the other terms' scale).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"

namespace accelcal::calib {

inline constexpr int kNumParams = 15;
inline constexpr int kNumStaticParams = 9;  // N and beta: the model without temperature
using ParamVector = Eigen::Matrix<double, kNumParams, 1>;
using ParamMatrix = Eigen::Matrix<double, kNumParams, kNumParams>;

// Position of N(r, c) (r <= c) in theta.
inline constexpr std::array<std::array<int, 3>, 3> kNIndex{{{0, 1, 2}, {-1, 3, 4}, {-1, -1, 5}}};
inline constexpr int kBetaIndex = 6;
inline constexpr int kGammaIndex = 9;  // offset drift
inline constexpr int kKIndex = 12;     // scale drift
inline constexpr std::array<const char*, kNumParams> kParamNames{"m00", "m01", "m02", "m11", "m12",
                                                                 "m22", "b0",  "b1",  "b2",  "bt0",
                                                                 "bt1", "bt2", "st0", "st1", "st2"};

// Which parameters a model estimates (the others stay at identity / zero); `temperature` adds
// the drift terms gamma and k (every model but `paper`, which has no offset).
std::array<bool, kNumParams> free_parameters(Model model, bool temperature = false);
std::vector<int> free_indices(Model model, bool temperature = false);

Eigen::Matrix3d n_matrix(const ParamVector& theta);
Eigen::Vector3d beta_vector(const ParamVector& theta);
Eigen::Vector3d gamma_vector(const ParamVector& theta);
Eigen::Vector3d k_vector(const ParamVector& theta);
// D(dt) N: the matrix that multiplies q - beta - gamma dt.
Eigen::Matrix3d scaled_n(const ParamVector& theta, double dt);
// q - beta - gamma dt mapped through D(dt) N: the corrected reading in g.
Eigen::Vector3d corrected(const ParamVector& theta, const Eigen::Vector3d& q, double dt);
// Drift terms zero.
ParamVector make_theta(const Eigen::Matrix3d& n, const Eigen::Vector3d& beta);
ParamVector make_theta(const Eigen::Matrix3d& n, const Eigen::Vector3d& beta,
                       const Eigen::Vector3d& gamma, const Eigen::Vector3d& k);

struct InputFrame {
  double gravity_mps2 = 9.80665;
  double kappa = 1.0;                                // nominal g per input unit
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // input units

  Eigen::Vector3d normalise(const Eigen::Vector3d& p) const { return kappa * (p - center); }
  Eigen::Matrix3d matrix(const ParamVector& theta) const;      // M, input units -> m/s^2
  Eigen::Vector3d bias(const ParamVector& theta) const;        // b, input units
  Eigen::Vector3d bias_per_c(const ParamVector& theta) const;  // c, input units per C
  // d(output parameter)/d(theta_j): M entries scale by g kappa, b and c entries by 1 / kappa,
  // k entries by 1.
  ParamVector output_scale() const;
};

// Jacobian of a/g = D N (q - beta - gamma dt) w.r.t. theta at the reading whose corrected
// direction is the unit vector u at dt = T - T0: 3 x 15 (the drift columns are 0 at dt = 0).
Eigen::Matrix<double, 3, kNumParams> correction_jacobian(const ParamVector& theta,
                                                         const Eigen::Vector3d& u, double dt = 0.0);

// E_u[A(u, dt)^T A(u, dt)] for u uniform on the sphere (closed form, to first order in k dt,
// i.e. D = I inside A): the predicted mean squared error of the corrected acceleration at dt
// (in g^2) is trace(Q C) for a parameter covariance C. Q(dt) = Q0 + dt Q1 + dt^2 Q2 exactly.
ParamMatrix error_weight(const ParamVector& theta, double dt = 0.0);

// Predicted RMS error (mg) over all directions at dt for the covariance `c` of the free
// parameters listed in `free` (c is |free| x |free|).
double predicted_rms_error_mg(const ParamVector& theta, const std::vector<int>& free,
                              const Eigen::MatrixXd& c, double dt = 0.0);
// The same as the quadratic e0 + e1 dt + e2 dt^2 of the mean squared error, in mg^2.
std::array<double, 3> predicted_mse_mg2(const ParamVector& theta, const std::vector<int>& free,
                                        const Eigen::MatrixXd& c);

// Gradient of the norm residual |D N (q - beta - gamma dt)| - 1 for a reading whose corrected
// direction is u at dt.
ParamVector norm_residual_gradient(const ParamVector& theta, const Eigen::Vector3d& u,
                                   double dt = 0.0);

}  // namespace accelcal::calib
