// The one measure of how wrong a calibration is, used wherever an "achieved error" is printed
// or tested (accelcal solve --truth, accelctl show --truth, tests): the RMS over directions on
// the sphere of the length of the error vector, in mg of the truth's gravity,
//
//   achieved = 1000 / g * sqrt( (1/K) sum_k |M (p_k - b) - g u_k|^2 ),  p_k = M_t^-1 g u_k + b_t,
//
// for the K = kErrorMetricDirections unit vectors u_k of fibonacci_sphere(K) (next_best.hpp):
// p_k is what the sensor the truth (M_t, b_t) describes reads when the true specific force is
// g u_k, and M (p_k - b) what the solved calibration makes of it.
//
// It is the quantity the solver predicts (model_params.hpp predicted_rms_error_mg,
// quality.predicted_rms_error_mg): to first order the error at direction u is g A(u) dtheta,
// so the mean over the sphere of |e|^2 / g^2 is dtheta^T Q dtheta with Q = E_u[A^T A]
// (error_weight), and its expectation over the estimation noise is trace(Q C). Hence
// predicted = sqrt(E[achieved^2]): the length |e|, NOT the per-axis RMS (|e| / sqrt(3)).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "accelcal/calibration.hpp"

namespace accelcal::calib {

// Fibonacci points the achieved error averages over: enough that the quadrature error of the
// quadratic form is far below any figure printed (relative 1e-4 on the analytic cases).
inline constexpr int kErrorMetricDirections = 2000;

// Both calibrations must correct readings in the same input units (the truth's gravity sets
// g); an identity `solved` (Calibration::nominal) gives the uncorrected error.
double achieved_rms_error_mg(const Calibration& solved, const Calibration& truth);
// The same at temperature temp_c: the truth's reading at temp_c (its temperature terms, if any)
// corrected by `solved` at temp_c (Calibration::apply(p, T)).
double achieved_rms_error_mg(const Calibration& solved, const Calibration& truth, double temp_c);
// The same over the given unit vectors only (true up directions in the truth's frame, e.g.
// fibonacci_cap of a tilt-limited carrier's reachable directions).
double achieved_rms_error_mg(const Calibration& solved, const Calibration& truth,
                             const std::vector<Eigen::Vector3d>& directions, double temp_c);
// The same over a tilt-limited calibration's reachable cap: kErrorMetricDirections fibonacci_cap
// points within solved.reachable's tilt of its resting up, taken as the truth's (they differ by
// the calibration's error, milliradians). NaN when `solved` has no `reachable`.
double achieved_reachable_rms_error_mg(const Calibration& solved, const Calibration& truth,
                                       double temp_c);

}  // namespace accelcal::calib
