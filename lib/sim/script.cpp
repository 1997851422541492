#include "sim/script.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "accelcal/error.hpp"
#include "sim/random.hpp"

namespace accelcal::sim {

std::vector<Pose> six_face_poses(double hold_s, double turn_s) {
  std::vector<Pose> poses;
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {1.0, -1.0}) {
      Eigen::Vector3d up = Eigen::Vector3d::Zero();
      up[axis] = sign;
      poses.push_back({up, hold_s, turn_s});
    }
  }
  return poses;
}

std::vector<Pose> random_poses(std::size_t n, std::uint64_t seed, double hold_s, double turn_s,
                               double min_separation_deg, double hold_jitter_s) {
  Random rng = Random::derived(seed, 0x9053);
  const double min_cos = std::cos(min_separation_deg * std::numbers::pi / 180.0);
  std::vector<Pose> poses;
  poses.reserve(n);
  while (poses.size() < n) {
    Eigen::Vector3d up = rng.unit_vector();
    // Redraw while too close to the previous pose; a bounded number of tries keeps a silly
    // separation (e.g. 179 deg) from looping forever.
    for (int tries = 0; !poses.empty() && up.dot(poses.back().up_sensor) > min_cos && tries < 1000;
         ++tries)
      up = rng.unit_vector();
    const double hold = hold_s + rng.uniform(-hold_jitter_s, hold_jitter_s);
    poses.push_back({up, hold, turn_s});
  }
  return poses;
}

std::vector<Pose> poses_from_directions(const std::vector<Eigen::Vector3d>& up_sensor,
                                        double hold_s, double turn_s) {
  std::vector<Pose> poses;
  poses.reserve(up_sensor.size());
  for (std::size_t i = 0; i < up_sensor.size(); ++i) {
    const double norm = up_sensor[i].norm();
    if (!(norm > 0.0) || !std::isfinite(norm))
      throw Error("pose " + std::to_string(i), "direction must be a finite non-zero vector");
    poses.push_back({up_sensor[i] / norm, hold_s, turn_s});
  }
  return poses;
}

Eigen::Vector3d within_tilt(const Eigen::Vector3d& up, const Eigen::Vector3d& rest_up,
                            double max_tilt_deg) {
  if (!(max_tilt_deg > 0.0 && max_tilt_deg < 180.0))
    return up;
  const double max_tilt = max_tilt_deg * std::numbers::pi / 180.0;
  const double angle = std::acos(std::clamp(up.dot(rest_up), -1.0, 1.0));
  if (angle <= max_tilt)
    return up;
  // The axis that turns rest_up toward up; for (nearly) opposite directions any perpendicular.
  Eigen::Vector3d axis = rest_up.cross(up);
  if (axis.norm() < 1e-9)
    axis = rest_up.cross(std::abs(rest_up.x()) < 0.9 ? Eigen::Vector3d::UnitX()
                                                     : Eigen::Vector3d::UnitY());
  return (Eigen::AngleAxisd(max_tilt, axis.normalized()) * rest_up).normalized();
}

}  // namespace accelcal::sim
