// A bound on the achieved error, beside its predicted RMS. To first order the mean squared
// error over a set of directions is dtheta^T Q dtheta (error_metric.hpp), and with dtheta ~
// N(0, C) that is sum_i lambda_i z_i^2 (z_i standard normal, lambda_i the eigenvalues of
// C^1/2 Q C^1/2): a generalised chi-square whose mean, trace(Q C), is what the RMS prediction
// squares. Over the whole sphere many lambda_i count and the error concentrates near the RMS;
// over a tilt-limited carrier's cap one or two combinations the small tilts cannot see carry
// most of it, so the achieved error of one calibration exceeds the RMS about a third of the
// time. The bound is the error that the prediction says is exceeded with probability 10 %
// (docs/solver.md#tilt-limited-carriers).
#pragma once

#include <Eigen/Core>

namespace accelcal::calib {

// sqrt of the 90 % quantile of sum_i lambda_i z_i^2 for the eigenvalues of
// C^1/2 Q C^1/2, in the units of sqrt(Q C) (1000 * that is mg where the RMS prediction is
// 1000 * sqrt(trace(Q C))). Q and C symmetric positive semi-definite, same size (else
// accelcal::Error). The quantile is Satterthwaite's scaled chi-square with the first two moments,
// a chi2(nu) with nu = (sum lambda)^2 / sum lambda^2 and scale sum lambda^2 / sum lambda, its
// quantile by Wilson and Hilferty's cube-root normal approximation (within 2.5 % at 90 % for
// every nu >= 1, the range Satterthwaite's nu takes). 0 when Q C is 0.
double error_bound_90(const Eigen::MatrixXd& q, const Eigen::MatrixXd& covariance);

}  // namespace accelcal::calib
