#include "sim/operator.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "accelcal/error.hpp"
#include "sim/random.hpp"

namespace accelcal::sim {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr std::uint64_t kTremorTag = 0x7E30;
constexpr std::uint64_t kHoldTagBase = 0x10000;

// Minimum-jerk profile: how a hand moves from rest to rest (zero velocity and acceleration at
// both ends), so turns have no step in them.
double minimum_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

// Spherical interpolation between two unit vectors (constant angular speed in s).
Eigen::Vector3d slerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(a, b);
  return Eigen::Quaterniond::Identity().slerp(s, q) * a;
}

// d/du minimum_jerk(u) on [0, 1].
double minimum_jerk_rate(double u) {
  if (u <= 0.0 || u >= 1.0)
    return 0.0;
  const double v = u * (1.0 - u);
  return 30.0 * v * v;
}

// The rotation vector (axis times angle) slerp(a, b, s) turns through as s goes 0 -> 1: the
// same axis slerp uses, also for opposite directions.
Eigen::Vector3d slerp_rotation(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::AngleAxisd aa(Eigen::Quaterniond::FromTwoVectors(a, b));
  return aa.angle() * aa.axis();
}

Eigen::Vector3d perpendicular_unit(const Eigen::Vector3d& v, Random& rng) {
  Eigen::Vector3d p = v.cross(rng.unit_vector());
  while (p.norm() < 1e-6)
    p = v.cross(rng.unit_vector());
  return p.normalized();
}

void check_duration(double value, const std::string& where, bool allow_zero) {
  if (!std::isfinite(value) || value < 0.0 || (!allow_zero && value == 0.0))
    throw Error(where, "duration must be finite and " +
                           std::string(allow_zero ? "non-negative" : "positive"));
}
}  // namespace

Operator::Operator(OperatorScript script) : script_(std::move(script)) {
  if (script_.poses.empty())
    throw Error("operator script", "needs at least one pose");
  const MotionOptions& m = script_.motion;
  check_duration(m.jolt_duration_s, "motion.jolt_duration_s", false);
  m.temperature.validate("motion.temperature");
  if (script_.closed_loop) {
    check_duration(script_.request_hold_s, "script.request_hold_s", false);
    check_duration(script_.request_turn_s, "script.request_turn_s", false);
    check_duration(script_.reaction_s, "script.reaction_s", true);
    check_duration(script_.lift_s, "script.lift_s", true);
  }
  if (!(script_.max_tilt_deg >= 0.0 && script_.max_tilt_deg <= 180.0))
    throw Error("script.max_tilt_deg", "must be in [0, 180]");
  const double rest_norm = script_.rest_up.norm();
  if (!std::isfinite(rest_norm) || rest_norm == 0.0)
    throw Error("script.rest_up", "must be a finite non-zero vector");
  script_.rest_up /= rest_norm;

  Random rng = Random::derived(script_.seed, kTremorTag);
  for (auto& axis : tremor_freq_hz_)
    for (double& f : axis)
      f = rng.uniform(6.0, 12.0);
  for (auto& axis : tremor_phase_)
    for (double& p : axis)
      p = rng.uniform(0.0, 2.0 * kPi);
  wobble_axis_ = rng.unit_vector();
  wobble_freq_hz_ = rng.uniform(0.2, 0.6);
  wobble_phase_ = rng.uniform(0.0, 2.0 * kPi);

  double t = 0.0;
  for (std::size_t i = 0; i < script_.poses.size(); ++i) {
    const Pose& pose = script_.poses[i];
    const std::string where = "pose " + std::to_string(i);
    const double norm = pose.up_sensor.norm();
    if (!std::isfinite(norm) || norm == 0.0)
      throw Error(where, "direction must be a finite non-zero vector");
    check_duration(pose.hold_s, where + " hold_s", false);
    const double turn = i == 0 ? 0.0 : pose.turn_s;
    check_duration(turn, where + " turn_s", i == 0);
    t += turn;
    const Eigen::Vector3d up = reachable(pose.up_sensor / norm);
    if (script_.closed_loop && i + 1 == script_.poses.size())
      append_open_hold(up, t, pose.hold_s, turn);
    else
      append_hold(up, t, pose.hold_s, turn, false);
    t += pose.hold_s;
  }
}

void Operator::append_hold(const Eigen::Vector3d& up, double start_t_s, double hold_s,
                           double turn_s, bool open_ended) {
  HoldTruth h;
  h.index = holds_.size();
  h.start_t_s = start_t_s;
  h.end_t_s = open_ended ? std::numeric_limits<double>::infinity() : start_t_s + hold_s;
  h.up_sensor = up;
  h.up_after_jolt = up;

  // Each hold draws from its own stream, so a closed-loop request never changes earlier holds.
  Random rng = Random::derived(script_.seed, kHoldTagBase + h.index);
  Plan plan{hold_s, turn_s, rng.unit_vector()};
  const MotionOptions& m = script_.motion;
  const bool jolted = rng.uniform() < m.jolt_probability;
  const double jolt_at = start_t_s + hold_s * rng.uniform(0.35, 0.65);
  const Eigen::Vector3d tilt_axis = perpendicular_unit(up, rng);
  if (jolted && hold_s > 4.0 * m.jolt_duration_s) {
    h.jolt_t_s = jolt_at;
    h.up_after_jolt = Eigen::AngleAxisd(m.jolt_tilt_deg * kDeg, tilt_axis) * up;
  }
  holds_.push_back(h);
  plan_.push_back(plan);
}

void Operator::append_open_hold(const Eigen::Vector3d& up, double start_t_s, double hold_s,
                                double turn_s) {
  if (script_.lift_s <= 0.0) {
    append_hold(up, start_t_s, hold_s, turn_s, true);
    return;
  }
  // The lift is a "turn" into the same direction: the hand's push without a rotation. The
  // waiting hold has no minimum time of its own: a request ends it after reaction_s.
  append_hold(up, start_t_s, hold_s, turn_s, false);
  append_hold(up, start_t_s + hold_s + script_.lift_s, 0.0, script_.lift_s, true);
  plan_.back().waiting = true;
}

bool Operator::waiting_for_request(double t_s) const {
  if (!plan_.back().waiting || !std::isinf(holds_.back().end_t_s))
    return false;
  return t_s >= holds_[holds_.size() - 2].end_t_s;  // from the lift's start on
}

Eigen::Vector3d Operator::reachable(const Eigen::Vector3d& up) const {
  return within_tilt(up, script_.rest_up, script_.max_tilt_deg);
}

std::size_t Operator::hold_at_or_before(double t_s) const {
  const auto it = std::upper_bound(holds_.begin(), holds_.end(), t_s,
                                   [](double t, const HoldTruth& h) { return t < h.start_t_s; });
  return it == holds_.begin() ? 0 : static_cast<std::size_t>(it - holds_.begin()) - 1;
}

Eigen::Vector3d Operator::tremor_g(double t_s) const {
  const double rms = script_.motion.tremor_g;
  if (rms == 0.0)
    return Eigen::Vector3d::Zero();
  // Three equal sinusoids per axis: each of amplitude A has RMS A/sqrt(2), sum RMS A*sqrt(3/2).
  const double amplitude = rms / std::sqrt(1.5);
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis)
    for (std::size_t k = 0; k < 3; ++k)
      f[axis] += amplitude *
                 std::sin(2.0 * kPi * tremor_freq_hz_[static_cast<std::size_t>(axis)][k] * t_s +
                          tremor_phase_[static_cast<std::size_t>(axis)][k]);
  return f;
}

Eigen::Vector3d Operator::wobble(const Eigen::Vector3d& up, double t_s) const {
  const double peak = script_.motion.wobble_deg * kDeg;
  if (peak == 0.0)
    return up;
  const double angle = peak * std::sin(2.0 * kPi * wobble_freq_hz_ * t_s + wobble_phase_);
  return Eigen::AngleAxisd(angle, wobble_axis_) * up;
}

Eigen::Vector3d Operator::nominal_up(double t_s) const {
  const std::size_t k = hold_at_or_before(t_s);
  const HoldTruth& h = holds_[k];
  const MotionOptions& m = script_.motion;
  if (t_s <= h.end_t_s) {
    if (!h.jolt_t_s || t_s <= *h.jolt_t_s)
      return h.up_sensor;
    const double u = (t_s - *h.jolt_t_s) / m.jolt_duration_s;
    return slerp(h.up_sensor, h.up_after_jolt, minimum_jerk(u));
  }
  if (k + 1 == holds_.size())
    return h.up_after_jolt;  // the session is over: the sensor lies in its last pose
  const HoldTruth& next = holds_[k + 1];
  const double u = (t_s - h.end_t_s) / (next.start_t_s - h.end_t_s);
  return slerp(h.up_after_jolt, next.up_sensor, minimum_jerk(u));
}

Eigen::Vector3d Operator::angular_rate_rad_s(double t_s) const {
  // The sensor frame's rotation from the world is W(t) N(t): N carries the nominal up vector
  // (a slerp about a fixed axis, rate nominal_rate), W is the wobble. up = W N up_world, and
  // d(up)/dt = -omega x up gives omega = -(wobble_rate + W nominal_rate).
  const std::size_t k = hold_at_or_before(t_s);
  const HoldTruth& h = holds_[k];
  const MotionOptions& m = script_.motion;
  Eigen::Vector3d nominal_rate = Eigen::Vector3d::Zero();
  if (t_s <= h.end_t_s) {
    if (h.jolt_t_s && t_s > *h.jolt_t_s && t_s < *h.jolt_t_s + m.jolt_duration_s) {
      const double u = (t_s - *h.jolt_t_s) / m.jolt_duration_s;
      nominal_rate =
          slerp_rotation(h.up_sensor, h.up_after_jolt) * minimum_jerk_rate(u) / m.jolt_duration_s;
    }
  } else if (k + 1 < holds_.size()) {
    const HoldTruth& next = holds_[k + 1];
    const double turn_s = next.start_t_s - h.end_t_s;
    const double u = (t_s - h.end_t_s) / turn_s;
    nominal_rate = slerp_rotation(h.up_after_jolt, next.up_sensor) * minimum_jerk_rate(u) / turn_s;
  }
  const double peak = m.wobble_deg * kDeg;
  if (peak == 0.0)
    return -nominal_rate;
  const double phase = 2.0 * kPi * wobble_freq_hz_ * t_s + wobble_phase_;
  const Eigen::Vector3d wobble_rate =
      peak * 2.0 * kPi * wobble_freq_hz_ * std::cos(phase) * wobble_axis_;
  return -(wobble_rate + Eigen::AngleAxisd(peak * std::sin(phase), wobble_axis_) * nominal_rate);
}

Eigen::Vector3d Operator::specific_force_g(double t_s) const {
  Eigen::Vector3d f = wobble(nominal_up(t_s), t_s) + tremor_g(t_s);
  const std::size_t k = hold_at_or_before(t_s);
  const HoldTruth& h = holds_[k];
  const MotionOptions& m = script_.motion;
  if (t_s <= h.end_t_s) {
    if (h.jolt_t_s && t_s > *h.jolt_t_s && t_s < *h.jolt_t_s + m.jolt_duration_s) {
      const double u = (t_s - *h.jolt_t_s) / m.jolt_duration_s;
      f += m.jolt_peak_g * std::sin(kPi * u) * plan_[k].turn_accel_dir;
    }
  } else if (k + 1 < holds_.size()) {
    // The hand pushes then brakes: one period of a sine over the turn (zero at both ends).
    const HoldTruth& next = holds_[k + 1];
    const double u = (t_s - h.end_t_s) / (next.start_t_s - h.end_t_s);
    f += m.turn_peak_g * std::sin(2.0 * kPi * u) * plan_[k + 1].turn_accel_dir;
  }
  return f;
}

double Operator::temperature_c(double t_s) const {
  return script_.motion.temperature.at(t_s);
}

double Operator::end_t_s() const {
  return script_.closed_loop ? script_.max_duration_s : holds_.back().end_t_s;
}

bool Operator::finished(double t_s) const {
  return t_s >= end_t_s();
}

bool Operator::is_still(double t_s) const {
  for (const StillInterval& s : still_intervals()) {
    if (t_s >= s.start_t_s && t_s <= s.end_t_s)
      return true;
  }
  return false;
}

bool Operator::request_pose(const Eigen::Vector3d& up_sensor, double t_now_s) {
  const double norm = up_sensor.norm();
  if (!script_.closed_loop || !std::isfinite(norm) || norm == 0.0)
    return false;
  HoldTruth& last = holds_.back();
  last.end_t_s = std::max(t_now_s + script_.reaction_s, last.start_t_s + plan_.back().hold_s);
  append_open_hold(reachable(up_sensor / norm), last.end_t_s + script_.request_turn_s,
                   script_.request_hold_s, script_.request_turn_s);
  return true;
}

std::vector<StillInterval> Operator::still_intervals() const {
  std::vector<StillInterval> out;
  out.reserve(holds_.size() + 4);
  for (const HoldTruth& h : holds_) {
    if (h.jolt_t_s) {
      out.push_back({h.start_t_s, *h.jolt_t_s, h.up_sensor, h.index});
      out.push_back(
          {*h.jolt_t_s + script_.motion.jolt_duration_s, h.end_t_s, h.up_after_jolt, h.index});
    } else {
      out.push_back({h.start_t_s, h.end_t_s, h.up_sensor, h.index});
    }
  }
  return out;
}

}  // namespace accelcal::sim
