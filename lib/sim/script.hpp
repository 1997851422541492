// What the simulated operator does: a list of poses, each a direction to hold for some time,
// reached by a smooth turn. Builders for the common scripts (the six faces, random poses, the
// caller's own directions). Pure data: the Operator (operator.hpp) turns it into motion.
//
// Direction convention used everywhere in lib/sim: `up_sensor` is the unit direction, in the
// sensor frame, of the specific force the accelerometer measures at rest (i.e. "up"): a sensor
// lying flat face-up has up_sensor = (0, 0, 1) and reads +1 g on z. This is the direction of a
// Segment's mean after correction, and what the daemon's next-best guidance asks for.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "sim/temperature_profile.hpp"

namespace accelcal::sim {

struct Pose {
  Eigen::Vector3d up_sensor = Eigen::Vector3d::UnitZ();  // normalised by the Operator
  double hold_s = 3.0;                                   // time held still in this pose
  double turn_s = 1.5;  // time of the turn INTO this pose (ignored for the first pose)
};

// How the hand moves. Defaults: a sensor turned by hand and then laid on a table (no tremor).
struct MotionOptions {
  // Hand tremor while holding: RMS linear acceleration per axis (g), 6-12 Hz physiological band.
  double tremor_g = 0.0;
  // Slow angular wander of a hand-held pose (peak degrees, ~0.2-0.6 Hz).
  double wobble_deg = 0.0;
  // Peak linear acceleration of the hand during a turn (g), zero at both ends of the turn.
  double turn_peak_g = 0.15;
  // Probability that a hold contains a jolt (a knock): a half-sine pulse of `jolt_peak_g`
  // lasting `jolt_duration_s`, after which the pose is tilted by `jolt_tilt_deg` (the knock
  // moved the sensor), so the two halves of the hold are different still intervals.
  double jolt_probability = 0.0;
  double jolt_peak_g = 0.5;
  double jolt_duration_s = 0.06;
  double jolt_tilt_deg = 2.0;
  // The sensor's temperature over the session (default: a warm-up 25 -> 32 C, tau 300 s).
  TemperatureProfile temperature;

  static MotionOptions table() { return {}; }
  static MotionOptions hand_held() {
    MotionOptions m;
    m.tremor_g = 0.002;
    m.wobble_deg = 0.05;
    return m;
  }
};

struct OperatorScript {
  std::vector<Pose> poses;
  MotionOptions motion;
  std::uint64_t seed = 1;  // tremor phases, turn accelerations, jolts

  // Closed loop: after the scripted poses the operator keeps holding the last one until the
  // caller asks for a direction (Operator::request_pose), then turns to it and holds it, and so
  // on, until `max_duration_s`. Open loop (default): the session ends after the last hold.
  bool closed_loop = false;
  double max_duration_s = std::numeric_limits<double>::infinity();
  double request_hold_s = 3.0;  // hold time of a requested pose (minimum; it waits for the next)
  double request_turn_s = 1.5;
  double reaction_s = 0.5;  // delay between a request and the start of the turn
  // Closed loop: when > 0, an open-ended hold (the last scripted pose and every requested one)
  // ends after its hold time with a lift: the hand picks the sensor up (a push of turn_peak_g
  // over lift_s, the direction unchanged) and then holds the same pose still again until the
  // next request. A hold counts for a detector only once the sensor moves, so the lift is what
  // lets a guide answer with that hold included before the operator turns.
  double lift_s = 0.0;

  // A carrier that tilts at most this far from its resting up (a vehicle, a mounted box): every
  // pose, scripted or requested, whose up lies further from `rest_up` is held at the nearest
  // reachable one instead (rest_up turned toward it by max_tilt_deg), as a person with a
  // vehicle would do. 0: every direction is reachable.
  double max_tilt_deg = 0.0;
  Eigen::Vector3d rest_up = Eigen::Vector3d::UnitZ();  // the carrier at rest (lying level)
};

// `up` (unit) or, beyond `max_tilt_deg` of `rest_up` (unit), the nearest direction within it:
// on the great circle from rest_up toward up (for up opposite rest_up, toward an arbitrary
// perpendicular). max_tilt_deg <= 0 or >= 180: `up` itself.
Eigen::Vector3d within_tilt(const Eigen::Vector3d& up, const Eigen::Vector3d& rest_up,
                            double max_tilt_deg);

// The six faces (+x, -x, +y, -y, +z, -z), each held `hold_s`. Note: alone they leave the
// cross-axis terms unobservable; add tilted poses for a full calibration.
std::vector<Pose> six_face_poses(double hold_s = 3.0, double turn_s = 1.5);

// `n` directions uniform on the sphere, consecutive ones at least `min_separation_deg` apart (so
// a turn is a real turn), hold times uniform in [hold_s - hold_jitter_s, hold_s + hold_jitter_s].
std::vector<Pose> random_poses(std::size_t n, std::uint64_t seed, double hold_s = 3.0,
                               double turn_s = 1.5, double min_separation_deg = 30.0,
                               double hold_jitter_s = 0.0);

// The caller's directions (need not be normalised; zero vectors are rejected with
// accelcal::Error naming the index).
std::vector<Pose> poses_from_directions(const std::vector<Eigen::Vector3d>& up_sensor,
                                        double hold_s = 3.0, double turn_s = 1.5);

}  // namespace accelcal::sim
