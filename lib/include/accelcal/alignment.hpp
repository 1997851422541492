// The carrier's frame: how the calibrated sensor is mounted in what carries it (a vehicle, a
// box, a telescope). A rotation R (carrier-from-sensor) turns the calibrated acceleration from
// the chip's frame into the carrier's: a_carrier = R M (p - b). Roll and pitch of the mounting
// come from one pose with the carrier resting level; yaw (heading) is optional and comes from a
// second pose with the carrier tilted by raising one of its horizontal axes
// (docs/calibration-format.md#alignment).
//
//   Eigen::Matrix3d r = level_rotation(mean_corrected_reading_when_level);
//   r = heading_rotation(r, mean_corrected_reading_when_tilted, RaisedAxis::kPlusX);
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

namespace accelcal {

// Which end of the carrier was raised for the heading pose (its x or y axis, either sign).
enum class RaisedAxis { kPlusX, kMinusX, kPlusY, kMinusY };
const char* to_string(RaisedAxis a);  // "+x", "-x", "+y", "-y"
std::optional<RaisedAxis> raised_axis_from_string(const std::string& s);

struct CarrierAlignment {
  // Orthonormal with determinant +1 to kRotationTolerance (is_rotation).
  static constexpr double kRotationTolerance = 1e-5;

  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // R: carrier <- sensor
  std::optional<RaisedAxis> heading_from;                  // the heading pose; none: yaw left at 0
  std::string created_utc;  // when recorded (ISO 8601 UTC), empty unknown
};

// The mounting as angles (ZYX: R = Rz(yaw) Ry(pitch) Rx(roll)), in degrees.
struct MountAngles {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
};
MountAngles mount_angles(const Eigen::Matrix3d& rotation);

// Roll and pitch of a specific force `a` (what an accelerometer reads at rest: +g up), in
// degrees: roll = atan2(a_y, a_z), pitch = atan2(-a_x, sqrt(a_y^2 + a_z^2)); zero for +z up.
struct Tilt {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
};
Tilt tilt_of(const Eigen::Vector3d& a);

// Why `r` is no rotation (not orthonormal, or a reflection: det -1), in words; nullopt when it
// is one within CarrierAlignment::kRotationTolerance.
std::optional<std::string> rotation_problem(const Eigen::Matrix3d& r);

// The rotation that takes the reading `a_level` (the carrier resting level, sensor frame) to
// straight up (+z) without yaw: R = Ry(pitch) Rx(roll) with the roll and pitch of a_level.
// `a_level` must not be zero.
Eigen::Matrix3d level_rotation(const Eigen::Vector3d& a_level);

// Adds the yaw: `a_tilted` is the reading (sensor frame) with the carrier tilted by raising its
// `raised` end; the horizontal part of the levelled reading then points along that axis. Keeps
// roll and pitch from `levelled` (the result of level_rotation). Returns nullopt when the tilt
// is less than `min_tilt_deg` (its horizontal part too small to give a heading).
std::optional<Eigen::Matrix3d> heading_rotation(const Eigen::Matrix3d& levelled,
                                                const Eigen::Vector3d& a_tilted, RaisedAxis raised,
                                                double min_tilt_deg = 5.0);

}  // namespace accelcal
