#include "accelcal/alignment.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string_view>
#include <utility>

namespace accelcal {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

constexpr std::array<std::pair<RaisedAxis, std::string_view>, 4> kRaisedNames{{
    {RaisedAxis::kPlusX, "+x"},
    {RaisedAxis::kMinusX, "-x"},
    {RaisedAxis::kPlusY, "+y"},
    {RaisedAxis::kMinusY, "-y"},
}};

// The raised end's direction in the carrier's horizontal plane, as an angle from +x.
double raised_angle_rad(RaisedAxis a) {
  switch (a) {
    case RaisedAxis::kPlusX:
      return 0.0;
    case RaisedAxis::kPlusY:
      return std::numbers::pi / 2.0;
    case RaisedAxis::kMinusX:
      return std::numbers::pi;
    case RaisedAxis::kMinusY:
      return -std::numbers::pi / 2.0;
  }
  return 0.0;
}

}  // namespace

const char* to_string(RaisedAxis a) {
  for (const auto& [value, name] : kRaisedNames) {
    if (value == a)
      return name.data();
  }
  return "?";
}

std::optional<RaisedAxis> raised_axis_from_string(const std::string& s) {
  for (const auto& [value, name] : kRaisedNames) {
    if (name == s)
      return value;
  }
  return std::nullopt;
}

MountAngles mount_angles(const Eigen::Matrix3d& r) {
  MountAngles m;
  m.roll_deg = std::atan2(r(2, 1), r(2, 2)) * kDegPerRad;
  m.pitch_deg = std::asin(std::clamp(-r(2, 0), -1.0, 1.0)) * kDegPerRad;
  m.yaw_deg = std::atan2(r(1, 0), r(0, 0)) * kDegPerRad;
  return m;
}

Tilt tilt_of(const Eigen::Vector3d& a) {
  return {std::atan2(a.y(), a.z()) * kDegPerRad,
          std::atan2(-a.x(), std::hypot(a.y(), a.z())) * kDegPerRad};
}

std::optional<std::string> rotation_problem(const Eigen::Matrix3d& r) {
  if (!r.allFinite())
    return "not finite";
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  // The core room has no fmt (it is installed for C++ clients with Eigen and JSON only).
  std::array<char, 160> words{};
  if (off > CarrierAlignment::kRotationTolerance) {
    std::snprintf(words.data(), words.size(),
                  "not orthonormal: R^T R differs from the identity by %.3g (at most %g allowed)",
                  off, CarrierAlignment::kRotationTolerance);
    return std::string(words.data());
  }
  const double det = r.determinant();
  if (std::abs(det - 1.0) > CarrierAlignment::kRotationTolerance) {
    std::snprintf(words.data(), words.size(),
                  "determinant %.6g, not +1 (a reflection is no rotation)", det);
    return std::string(words.data());
  }
  return std::nullopt;
}

Eigen::Matrix3d level_rotation(const Eigen::Vector3d& a_level) {
  const Tilt t = tilt_of(a_level);
  return (Eigen::AngleAxisd(t.pitch_deg / kDegPerRad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(t.roll_deg / kDegPerRad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::optional<Eigen::Matrix3d> heading_rotation(const Eigen::Matrix3d& levelled,
                                                const Eigen::Vector3d& a_tilted, RaisedAxis raised,
                                                double min_tilt_deg) {
  const Eigen::Vector3d b = levelled * a_tilted.normalized();
  const double horizontal = std::hypot(b.x(), b.y());
  if (!(horizontal >= std::sin(min_tilt_deg / kDegPerRad)))
    return std::nullopt;
  const double yaw = raised_angle_rad(raised) - std::atan2(b.y(), b.x());
  return Eigen::Matrix3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                         levelled);
}

}  // namespace accelcal
