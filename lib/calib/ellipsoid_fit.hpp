// Closed-form initialisation that needs no knowledge of units: fit |M (p - b)| = 1 to the hold
// means by linear least squares (general ellipsoid from 9 points, axis-aligned from 6, sphere
// from 4), M upper triangular with a positive diagonal (Cholesky of the quadric).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace accelcal::calib {

enum class EllipsoidKind { kGeneral, kAxisAligned, kSphere };

struct EllipsoidFit {
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();  // M: |M (p - b)| = 1 on the surface
  Eigen::Vector3d center = Eigen::Vector3d::Zero();      // b
  EllipsoidKind kind = EllipsoidKind::kSphere;
};

// Tries the richest fit the point count allows (at most `richest`), falling back to simpler
// ones when a fit is not a proper ellipsoid. nullopt if even the sphere fails (< 4 points or
// degenerate geometry).
std::optional<EllipsoidFit> fit_ellipsoid(const std::vector<Eigen::Vector3d>& points,
                                          EllipsoidKind richest = EllipsoidKind::kGeneral);

}  // namespace accelcal::calib
