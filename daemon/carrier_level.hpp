// The carrier's frame, live: a still tracker that runs on every sample (the static detector on
// the readings and the mean of the published acceleration over the current still hold), which
// gives SAMPLE its roll and pitch (?WATCH={"tilt":true}) and `?LEVEL;` its level pose; and the
// step from a held pose to the stored alignment (level, heading, clear). docs/protocol.md,
// docs/calibration-format.md#alignment.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>

#include "accelcal/alignment.hpp"
#include "accelcal/calibration.hpp"
#include "accelcal/sample.hpp"
#include "calib/static_detector.hpp"
#include "protocol/command.hpp"

namespace accelcal::daemon {

class StillTracker {
 public:
  StillTracker();

  // One reading (nominal g, for the detector: its tests are ratios, any unit works) and the
  // acceleration published for it. O(1); the mean changes only when a detector block closes.
  void push(const Sample& reading, const Eigen::Vector3d& published);
  // The published frame changed (a new calibration or alignment): the hold's mean restarts.
  void restart();

  // The mean published acceleration of the current still hold: only while still.
  std::optional<Eigen::Vector3d> mean() const;
  // Its roll and pitch (cached at each block: no trigonometry per sample).
  std::optional<Tilt> tilt() const;
  double still_s() const { return hold_s_; }  // of the current hold, committed blocks only
  double longest_still_s() const { return longest_s_; }  // since restart_longest()
  void restart_longest() { longest_s_ = hold_s_; }

 private:
  calib::StaticDetector detector_;
  std::uint64_t blocks_seen_ = 0;
  Eigen::Vector3d block_sum_ = Eigen::Vector3d::Zero();
  std::size_t block_n_ = 0;
  double block_start_s_ = 0.0;
  Eigen::Vector3d hold_sum_ = Eigen::Vector3d::Zero();
  std::size_t hold_n_ = 0;
  double hold_s_ = 0.0;
  double longest_s_ = 0.0;
  std::optional<Tilt> tilt_;
};

// The alignment `request` makes of `current` (the stored calibration) from `held_published`,
// the mean published acceleration of the held pose (in the frame `current` publishes: the
// carrier's when it has an alignment). Returns the new calibration, or why not (in words).
struct LevelOutcome {
  std::optional<Calibration> calibration;
  std::string refusal;
};
LevelOutcome apply_level(const Calibration& current, const protocol::LevelRequest& request,
                         const Eigen::Vector3d& held_published, const std::string& now_utc);

// A sentence for people: "roll +2.999 deg, pitch -1.002 deg, yaw 0 (not measured)".
std::string describe_alignment(const CarrierAlignment& alignment);

}  // namespace accelcal::daemon
