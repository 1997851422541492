// Next-best orientation: the direction to hold next that most reduces the predicted RMS error
// of the corrected acceleration over all directions. One more hold in direction u adds the
// rank-one information j j^T / s^2 (j the gradient of its norm residual, s its noise), so the
// new covariance is C - C j j^T C / (s^2 + j^T C j) and the predicted mean squared error
// trace(Q C) drops by j^T C Q C j / (s^2 + j^T C j): an A-optimal criterion weighted by the
// error metric Q itself (model_params.hpp). Evaluated on a Fibonacci grid of the sphere.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "calib/model_params.hpp"

namespace accelcal::calib {

struct NextBestPose {
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit, sensor frame, points up
  double predicted_rms_mg = 0.0;                        // predicted RMS error after a hold there
  double current_rms_mg = 0.0;                          // predicted RMS error now
};

// `n` points spread evenly over the unit sphere.
std::vector<Eigen::Vector3d> fibonacci_sphere(int n);
// `n` points spread evenly (equal area) over the cap of directions within `max_angle_deg` of the
// unit vector `centre`: where a tilt-limited carrier can point its up direction.
std::vector<Eigen::Vector3d> fibonacci_cap(int n, const Eigen::Vector3d& centre,
                                           double max_angle_deg);

// A tilt-limited carrier: the directions it can point up (the cap within `tilt_deg` of `up`,
// at least kReachablePoints of fibonacci_cap's, what the reachable error averages over) and the
// ones guidance proposes, the cap's outer band from kGuidanceBand of the limit on. A pose
// tilted by t tells about the offsets along the tilt plane through sin(t) and about the
// horizontal scales through sin^2(t), so the rim is where a hold tells most; the greedy choice
// over the whole cap asked for 7-10 degree poses first and took up to 9 poses on a 15-degree
// carrier, from the band every session took 7 (docs/solver.md#tilt-limited-carriers).
inline constexpr int kReachablePoints = 400;
inline constexpr double kGuidanceBand = 0.85;
struct ReachableCap {
  std::vector<Eigen::Vector3d> directions;
  std::vector<Eigen::Vector3d> candidates;
};
ReachableCap reachable_cap(const Eigen::Vector3d& up, double tilt_deg, int points);

// E_u[A(u)^T A(u)] over the free parameters for u uniform over `directions` (the mean over the
// points; error_weight is the closed form over the whole sphere): trace(Q C) is then the
// predicted mean squared error (g^2) of the corrected acceleration over those directions.
Eigen::MatrixXd error_weight_over(const ParamVector& theta, const std::vector<int>& free,
                                  const std::vector<Eigen::Vector3d>& directions);

// theta: current estimate; free/covariance: the free parameters and their covariance;
// mean_noise: covariance of the next hold's mean reading in normalised units (g^2).
NextBestPose next_best_orientation(const ParamVector& theta, const std::vector<int>& free,
                                   const Eigen::MatrixXd& covariance,
                                   const Eigen::Matrix3d& mean_noise, int candidates);
// The same over the given candidate directions, lowering the error weighted by `q` (|free| x
// |free|, e.g. error_weight_over a tilt-limited carrier's reachable cap): the predicted figures
// are then over the directions q averages.
NextBestPose next_best_orientation(const ParamVector& theta, const std::vector<int>& free,
                                   const Eigen::MatrixXd& covariance,
                                   const Eigen::Matrix3d& mean_noise,
                                   const std::vector<Eigen::Vector3d>& candidates,
                                   const Eigen::MatrixXd& q);

}  // namespace accelcal::calib
