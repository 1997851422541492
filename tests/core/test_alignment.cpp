// The carrier's frame: the rotation from a level pose (roll, pitch), the yaw from a second
// pose with one end raised, the angles back from the rotation, and what is no rotation.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "accelcal/alignment.hpp"

namespace accelcal {
namespace {

constexpr double kRad = std::numbers::pi / 180.0;

// carrier <- sensor for a chip mounted at these angles (ZYX).
Eigen::Matrix3d mounted(double roll_deg, double pitch_deg, double yaw_deg) {
  return (Eigen::AngleAxisd(yaw_deg * kRad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_deg * kRad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_deg * kRad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// What the chip reads (specific force, +g up) for a carrier whose up is `up_carrier`.
Eigen::Vector3d reading(const Eigen::Matrix3d& carrier_from_sensor,
                        const Eigen::Vector3d& up_carrier) {
  return carrier_from_sensor.transpose() * up_carrier.normalized() * 9.81;
}

TEST(Alignment, TiltOfTheReadingIsRollAndPitch) {
  EXPECT_NEAR(tilt_of({0, 0, 9.8}).roll_deg, 0.0, 1e-12);
  EXPECT_NEAR(tilt_of({0, 1, 1}).roll_deg, 45.0, 1e-12);
  EXPECT_NEAR(tilt_of({9.8, 0, 0}).pitch_deg, -90.0, 1e-12);
  EXPECT_NEAR(tilt_of({-1, 0, 1}).pitch_deg, 45.0, 1e-12);
}

TEST(Alignment, ALevelPoseGivesRollAndPitchAndTurnsItsReadingUp) {
  for (const auto& [roll, pitch] : {std::pair{3.0, 0.0}, {0.0, -3.0}, {2.4, 1.8}, {-170.0, 20.0}}) {
    const Eigen::Matrix3d c = mounted(roll, pitch, 0.0);
    const Eigen::Vector3d a = reading(c, Eigen::Vector3d::UnitZ());
    const Eigen::Matrix3d r = level_rotation(a);
    EXPECT_LT((r * a.normalized() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
    EXPECT_LT((r - c).cwiseAbs().maxCoeff(), 1e-12) << roll << " " << pitch;
    const MountAngles m = mount_angles(r);
    EXPECT_NEAR(m.roll_deg, roll, 1e-9);
    EXPECT_NEAR(m.pitch_deg, pitch, 1e-9);
    EXPECT_NEAR(m.yaw_deg, 0.0, 1e-9);
    EXPECT_FALSE(rotation_problem(r));
  }
}

TEST(Alignment, ASecondPoseWithOneEndRaisedGivesTheYaw) {
  const Eigen::Matrix3d c = mounted(2.4, 1.8, 37.0);
  const Eigen::Matrix3d levelled = level_rotation(reading(c, Eigen::Vector3d::UnitZ()));
  // Yaw is invisible to the level pose: roll and pitch only.
  EXPECT_GT((levelled - c).cwiseAbs().maxCoeff(), 0.1);
  // The carrier's +x end raised 10 deg: its up has a +x component in the carrier frame.
  const Eigen::Vector3d up_raised_x(std::sin(10 * kRad), 0.0, std::cos(10 * kRad));
  const auto r = heading_rotation(levelled, reading(c, up_raised_x), RaisedAxis::kPlusX);
  ASSERT_TRUE(r);
  EXPECT_LT((*r - c).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(mount_angles(*r).yaw_deg, 37.0, 1e-9);
  // The same from the -y end raised.
  const Eigen::Vector3d up_raised_minus_y(0.0, -std::sin(8 * kRad), std::cos(8 * kRad));
  const auto r2 = heading_rotation(levelled, reading(c, up_raised_minus_y), RaisedAxis::kMinusY);
  ASSERT_TRUE(r2);
  EXPECT_LT((*r2 - c).cwiseAbs().maxCoeff(), 1e-9);
  // Too little tilt gives no heading.
  const Eigen::Vector3d barely(std::sin(2 * kRad), 0.0, std::cos(2 * kRad));
  EXPECT_FALSE(heading_rotation(levelled, reading(c, barely), RaisedAxis::kPlusX));
}

TEST(Alignment, WhatIsNoRotationIsNamed) {
  EXPECT_FALSE(rotation_problem(Eigen::Matrix3d::Identity()));
  EXPECT_FALSE(rotation_problem(mounted(10, 20, 30)));
  Eigen::Matrix3d scaled = mounted(1, 2, 3);
  scaled(0, 0) *= 1.001;
  ASSERT_TRUE(rotation_problem(scaled));
  EXPECT_NE(rotation_problem(scaled)->find("not orthonormal"), std::string::npos);
  Eigen::Matrix3d mirrored = Eigen::Matrix3d::Identity();
  mirrored(2, 2) = -1.0;
  ASSERT_TRUE(rotation_problem(mirrored));
  EXPECT_NE(rotation_problem(mirrored)->find("determinant -1"), std::string::npos);
  Eigen::Matrix3d rounded = mounted(2.4, 1.8, 0.0);  // six decimals, as a person types it
  for (int i = 0; i < 9; ++i)
    rounded.data()[i] = std::round(rounded.data()[i] * 1e6) / 1e6;
  EXPECT_FALSE(rotation_problem(rounded));
  EXPECT_EQ(raised_axis_from_string("-y"), RaisedAxis::kMinusY);
  EXPECT_FALSE(raised_axis_from_string("z"));
}

}  // namespace
}  // namespace accelcal
