// Integrates body angular rate samples into the rotation between two times, and its derivative
// with respect to a linear rate correction w = M u (u = r - b), for the gyro solver.
//
// Integrator: per sample interval [t_i, t_i+1], the mean of the two corrected rates times dt is
// the rotation vector of that step, applied exactly: R <- R Exp(M (u_i + u_i+1)/2 dt). This is
// second-order accurate (the trapezoid rule for the rate, with an exact exponential so a large
// step stays a rotation). Why that is enough at 100-1000 Hz: docs/solver.md#gyroscope.
#pragma once

#include <Eigen/Core>
#include <span>

namespace accelcal::calib {

// SO(3) exponential (Rodrigues) and its right Jacobian J_r(phi):
// Exp(phi + d) = Exp(phi) Exp(J_r(phi) d) to first order.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi);
Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& phi);

struct IntegratedRotation {
  // R maps vectors in the body frame at the end to the body frame at the start:
  // gravity_end = R^T gravity_start.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  // d(rotation) = rotation Exp(dtheta), dtheta = sensitivity * vec(dM) with vec(dM) row-major
  // (column 3 r + c is dM(r, c)). Filled only when asked for.
  Eigen::Matrix<double, 3, 9> sensitivity = Eigen::Matrix<double, 3, 9>::Zero();
};

// Integrates the corrected rates M (r_i - bias) over the samples [first, last] (inclusive;
// last - first steps). `t_s` and `rates` are the whole stream. With `with_sensitivity`, also
// the derivative with respect to M (one forward pass, no storage).
IntegratedRotation integrate_rates(std::span<const double> t_s,
                                   std::span<const Eigen::Vector3d> rates, std::size_t first,
                                   std::size_t last, const Eigen::Matrix3d& m,
                                   const Eigen::Vector3d& bias, bool with_sensitivity);

}  // namespace accelcal::calib
