// The simulated operator: turns a script (script.hpp) into the specific force acting on the
// sensor at any time t, in the sensor frame, plus the temperature, and keeps the ground truth
// (exact hold intervals and directions) for tests. Deterministic from the script's seed.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "sim/script.hpp"

namespace accelcal::sim {

// One hold as scripted (ground truth). A jolt inside splits it into two still intervals.
struct HoldTruth {
  std::size_t index = 0;  // position in the operator's list of holds
  double start_t_s = 0.0;
  double end_t_s = 0.0;  // +inf for a closed-loop hold still waiting for the next request
  Eigen::Vector3d up_sensor = Eigen::Vector3d::UnitZ();  // direction before any jolt
  std::optional<double> jolt_t_s;                        // start of the jolt, if any
  Eigen::Vector3d up_after_jolt = Eigen::Vector3d::UnitZ();
};

// A stretch during which the sensor is truly still (apart from tremor): what a perfect
// detector would report. Holds without a jolt give one; with a jolt, two (before / after).
struct StillInterval {
  double start_t_s = 0.0;
  double end_t_s = 0.0;
  Eigen::Vector3d up_sensor = Eigen::Vector3d::UnitZ();
  std::size_t hold_index = 0;
};

class Operator {
 public:
  // Throws accelcal::Error for an empty script, non-positive durations or zero directions.
  explicit Operator(OperatorScript script);

  // Specific force in the sensor frame, in units of local gravity (|f| = 1 at rest).
  Eigen::Vector3d specific_force_g(double t_s) const;
  // The direction the operator means to hold at t (no tremor, no turn acceleration).
  Eigen::Vector3d nominal_up(double t_s) const;
  // The sensor's angular rate at t in the sensor frame (rad/s), what a perfect gyro reads: the
  // turns' and jolts' rotation (about the axis that carries one direction onto the next) and
  // the wobble. Integrated, it carries specific_force_g's gravity direction exactly:
  // d(up)/dt = -omega x up.
  Eigen::Vector3d angular_rate_rad_s(double t_s) const;
  double temperature_c(double t_s) const;
  // Open loop: past the end of the last hold. Closed loop: past max_duration_s.
  bool finished(double t_s) const;
  // True while t lies inside a still interval (ground truth for "is the sensor still now").
  bool is_still(double t_s) const;
  // End of the scripted session (open loop), or max_duration_s (closed loop).
  double end_t_s() const;
  // Closed loop with lift_s > 0: true while the operator has lifted the sensor off its last
  // hold, or holds it still again waiting for the next request (from the lift's start on).
  bool waiting_for_request(double t_s) const;

  // Closed loop: asks the operator, at time t_now, to hold `up_sensor` next. The current last
  // hold ends at max(t_now + reaction_s, its start + its hold time); then a turn of
  // request_turn_s and a new hold that lasts until the next request (with lift_s > 0: a hold of
  // request_hold_s, the lift, and a waiting hold in the same pose until the next request).
  // Ignored (returns false) in open loop or for a zero vector. Requests queue up in order.
  // A tilt-limited carrier (OperatorScript::max_tilt_deg) holds the nearest reachable pose.
  bool request_pose(const Eigen::Vector3d& up_sensor, double t_now_s);

  const std::vector<HoldTruth>& holds() const { return holds_; }
  // All still intervals up to now, in time order (built from holds()).
  std::vector<StillInterval> still_intervals() const;
  const OperatorScript& script() const { return script_; }

 private:
  // Per hold: what the script planned (minimum hold time, the turn into it).
  struct Plan {
    double hold_s = 0.0;
    double turn_s = 0.0;
    Eigen::Vector3d turn_accel_dir = Eigen::Vector3d::UnitX();  // hand push during the turn
    bool waiting = false;  // the hold after a lift, until the next request
  };
  void append_hold(const Eigen::Vector3d& up, double start_t_s, double hold_s, double turn_s,
                   bool open_ended);
  // An open-ended hold: one of hold_s, then (lift_s > 0) the lift and the waiting hold.
  void append_open_hold(const Eigen::Vector3d& up, double start_t_s, double hold_s, double turn_s);
  // A pose's direction as the carrier can hold it (OperatorScript::max_tilt_deg).
  Eigen::Vector3d reachable(const Eigen::Vector3d& up) const;
  std::size_t hold_at_or_before(double t_s) const;
  Eigen::Vector3d tremor_g(double t_s) const;
  Eigen::Vector3d wobble(const Eigen::Vector3d& up, double t_s) const;

  OperatorScript script_;
  std::vector<HoldTruth> holds_;
  std::vector<Plan> plan_;
  // Tremor: three sinusoids per axis (frequency Hz, phase rad).
  std::array<std::array<double, 3>, 3> tremor_freq_hz_{};
  std::array<std::array<double, 3>, 3> tremor_phase_{};
  Eigen::Vector3d wobble_axis_ = Eigen::Vector3d::UnitX();
  double wobble_freq_hz_ = 0.3;
  double wobble_phase_ = 0.0;
};

}  // namespace accelcal::sim
