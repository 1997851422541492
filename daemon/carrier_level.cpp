#include "daemon/carrier_level.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace accelcal::daemon {

namespace {

// The least tilt a heading pose needs: below it the horizontal part of gravity is too small to
// give a heading better than a few tenths of a degree from a few seconds of MPU6050 noise.
constexpr double kMinHeadingTiltDeg = 5.0;

}  // namespace

StillTracker::StillTracker() : detector_(calib::DetectorOptions{}) {}

void StillTracker::push(const Sample& reading, const Eigen::Vector3d& published) {
  detector_.push(reading);
  const std::uint64_t blocks = detector_.counters().blocks;
  if (blocks != blocks_seen_) {
    // This sample closed the detector's block and starts the next one (as in the detector).
    blocks_seen_ = blocks;
    if (detector_.progress().still && block_n_ > 0) {
      hold_sum_ += block_sum_;
      hold_n_ += block_n_;
      hold_s_ += reading.t_s - block_start_s_;
      longest_s_ = std::max(longest_s_, hold_s_);
      tilt_ = tilt_of(hold_sum_ / static_cast<double>(hold_n_));
    } else if (!detector_.progress().still) {
      hold_sum_.setZero();
      hold_n_ = 0;
      hold_s_ = 0.0;
      tilt_.reset();
    }
    block_sum_.setZero();
    block_n_ = 0;
  }
  if (block_n_ == 0)
    block_start_s_ = reading.t_s;
  block_sum_ += published;
  ++block_n_;
}

void StillTracker::restart() {
  hold_sum_.setZero();
  hold_n_ = 0;
  hold_s_ = 0.0;
  block_sum_.setZero();
  block_n_ = 0;
  tilt_.reset();
}

std::optional<Eigen::Vector3d> StillTracker::mean() const {
  if (hold_n_ == 0)
    return std::nullopt;
  return Eigen::Vector3d(hold_sum_ / static_cast<double>(hold_n_));
}

std::optional<Tilt> StillTracker::tilt() const {
  return tilt_;
}

LevelOutcome apply_level(const Calibration& current, const protocol::LevelRequest& request,
                         const Eigen::Vector3d& held_published, const std::string& now_utc) {
  using Step = protocol::LevelRequest::Step;
  LevelOutcome out;
  Calibration next = current;
  if (request.step == Step::kClear) {
    next.alignment.reset();
    out.calibration = std::move(next);
    return out;
  }
  // Back to the chip's frame: R^T undoes the stored rotation (with temperature terms too:
  // R^T R D M (p - b) = D M (p - b)).
  const Eigen::Matrix3d current_r =
      current.alignment ? current.alignment->rotation : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d chip = current_r.transpose() * held_published;
  if (!(chip.norm() > 0.5 * current.gravity_mps2) || !(chip.norm() < 1.5 * current.gravity_mps2)) {
    out.refusal = fmt::format(
        "the held acceleration is {:.3f} m/s^2, not gravity ({:.3f}): is the sensor calibrated "
        "and at rest?",
        chip.norm(), current.gravity_mps2);
    return out;
  }
  CarrierAlignment alignment;
  alignment.created_utc = now_utc;
  if (request.step == Step::kLevel) {
    alignment.rotation = level_rotation(chip);
  } else {
    if (!current.alignment) {
      out.refusal = "no level stored: rest the carrier level and run level first, then the heading";
      return out;
    }
    // Roll and pitch as levelled before (the level pose's direction is R^T z), yaw anew.
    const Eigen::Matrix3d levelled =
        level_rotation(current_r.transpose() * Eigen::Vector3d::UnitZ());
    const auto r = heading_rotation(levelled, chip, request.raised, kMinHeadingTiltDeg);
    if (!r) {
      const Eigen::Vector3d up = (levelled * chip).normalized();
      out.refusal = fmt::format(
          "the carrier is tilted only {:.1f} deg from level; raise its {} end by at least {:.0f} "
          "deg for the heading",
          std::acos(std::clamp(up.z(), -1.0, 1.0)) * 180.0 / std::numbers::pi,
          to_string(request.raised), kMinHeadingTiltDeg);
      return out;
    }
    alignment.rotation = *r;
    alignment.heading_from = request.raised;
  }
  next.alignment = alignment;
  out.calibration = std::move(next);
  return out;
}

std::string describe_alignment(const CarrierAlignment& alignment) {
  const MountAngles m = mount_angles(alignment.rotation);
  return fmt::format("roll {:+.3f} deg, pitch {:+.3f} deg, yaw {}", m.roll_deg, m.pitch_deg,
                     alignment.heading_from
                         ? fmt::format("{:+.3f} deg (from raising {})", m.yaw_deg,
                                       to_string(*alignment.heading_from))
                         : std::string("0 (not measured)"));
}

}  // namespace accelcal::daemon
