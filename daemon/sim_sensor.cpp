#include "daemon/sim_sensor.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <numbers>

#include "accelcal/error.hpp"
#include "accelcal/gravity.hpp"
#include "io/calibration_file.hpp"
#include "io/gyro_calibration_json.hpp"
#include "sensor/clock.hpp"
#include "sensor/sim_physics.hpp"
#include "sim/gyro_model.hpp"
#include "sim/random.hpp"
#include "sim/sensor_model.hpp"

namespace accelcal::daemon {

namespace {

// Well spread first poses for the guided operator (before the solver can guide, N < 3): flat,
// then on two tilted edges, so the first solution already sees every axis.
const std::array<Eigen::Vector3d, 3> kGuidedOpening{
    Eigen::Vector3d(0.0, 0.0, 1.0),
    Eigen::Vector3d(1.0, 0.0, 0.3).normalized(),
    Eigen::Vector3d(0.0, 1.0, -0.3).normalized(),
};

// The guided operator's lift at the end of each hold (see sim::OperatorScript::lift_s): it ends
// the hold for the daemon's detector, so the next-best guidance includes the pose just held;
// the operator then holds still until that guidance comes and only then turns.
constexpr double kGuidedLift_s = 0.6;

sim::MotionOptions motion_for(const SimConfig& c) {
  return c.hand_held ? sim::MotionOptions::hand_held() : sim::MotionOptions::table();
}

// sensor <- carrier for [sim] mount_*_deg: the transpose of carrier <- sensor = Rz Ry Rx.
Eigen::Matrix3d mount_for(const SimConfig& c) {
  constexpr double kRad = std::numbers::pi / 180.0;
  const Eigen::Matrix3d carrier_from_sensor =
      (Eigen::AngleAxisd(c.mount_yaw_deg * kRad, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(c.mount_pitch_deg * kRad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(c.mount_roll_deg * kRad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return carrier_from_sensor.transpose();
}

// Between sessions: flat and still, or ([sim] idle = "moving") turning from one short stop to
// the next, never still long enough for a hold.
sim::OperatorScript idle_script(const SimConfig& c) {
  sim::OperatorScript idle;
  if (c.idle == "moving") {
    idle.poses = sim::random_poses(2000, c.seed, 0.2, 1.0, 10.0);
    idle.motion = sim::MotionOptions::hand_held();
  } else {
    idle.poses = {sim::Pose{Eigen::Vector3d::UnitZ(), 1.0, 0.0}};
    idle.closed_loop = true;
  }
  idle.seed = c.seed;
  return idle;
}

// The die temperature from power-on (the daemon's start), whatever the operator does.
sim::TemperatureProfile temperature_for(const SimConfig& c) {
  sim::TemperatureProfile p;
  p.shape = sim::temperature_shape_from_string(c.temperature_profile)
                .value_or(sim::TemperatureShape::kWarmUp);
  p.start_c = c.temp_start_c;
  p.end_c = p.shape == sim::TemperatureShape::kConstant ? c.temp_start_c : c.temp_end_c;
  p.tau_s = c.temp_tau_s;
  p.ramp_s = c.temp_ramp_s;
  return p;
}

// The gyro's truth in deg/s input units (what the chip's model works in): a truth file may give
// it in rad/s as well; omega = M (r_rad - b_rad) = (M pi/180) (r_dps - b_rad 180/pi).
GyroCalibration gyro_truth_in_dps(GyroCalibration g, const std::string& source) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  if (g.input_units == GyroUnits::kRadPerS) {
    g.matrix *= kDeg;
    g.bias /= kDeg;
    g.input_units = GyroUnits::kDegPerS;
  }
  if (g.input_units != GyroUnits::kDegPerS)
    throw Error(source,
                "[sim] truth: the gyro object's input_units must be \"deg/s\" or \"rad/s\"");
  return g;
}

}  // namespace

GyroCalibration sim_gyro_truth(const SimConfig& config) {
  if (!config.truth.empty()) {
    if (auto g = io::load_gyro_calibration(config.truth))
      return gyro_truth_in_dps(std::move(*g), config.truth);
  }
  return sim::random_mpu6050_gyro_error(config.seed);
}

SimulatedSensor::SimulatedSensor(const SimConfig& config)
    : config_(config), start_mono_ns_(sensor::monotonic_now_ns()) {
  if (config.truth.empty()) {
    sim::Mpu6050Tolerance tolerance;
    tolerance.temperature = config.temperature_coefficients == "datasheet";
    truth_ = sim::random_mpu6050_error(config.seed, InputUnits::kG, 2, kStandardGravity, tolerance);
    truth_source_ = fmt::format("random MPU6050-like error (seed {})", config.seed);
  } else {
    truth_ = io::load_calibration(config.truth);
    truth_source_ = config.truth;
    if (truth_.input_units != InputUnits::kG)
      throw Error(config.truth, "[sim] truth must be a calibration in input units \"g\"");
  }
  gyro_truth_ = sim_gyro_truth(config);
  // Before any session the sensor lies flat and still (or the carrier moves: [sim] idle).
  operator_ = std::make_shared<sim::Operator>(idle_script(config));
  sim::SensorModel model(truth_, {.noise_g = config.noise_g, .quantize = false, .saturate = false});
  const double scale = config.time_scale;
  const std::int64_t start = start_mono_ns_;
  sensor::ClockSource clock = [start, scale] {
    const auto elapsed = static_cast<double>(sensor::monotonic_now_ns() - start);
    return start + static_cast<std::int64_t>(elapsed * scale);
  };
  chip_ =
      std::make_unique<sensor::SimChip>(clock,
                                        sensor::sim_physics(operator_, model,
                                                            {.t0_ns = start_mono_ns_,
                                                             .noise_seed = config.seed,
                                                             .temperature = temperature_for(config),
                                                             .temperature_t0_ns = start_mono_ns_,
                                                             .mount = mount_for(config),
                                                             .gyro = gyro_model()}),
                                        sensor::SimChipOptions{.bus_name = "sim"});
}

sim::GyroModel SimulatedSensor::gyro_model() const {
  return sim::GyroModel(gyro_truth_, config_.gyro_noise_dps);
}

std::int64_t SimulatedSensor::now_ns() const {
  const auto elapsed = static_cast<double>(sensor::monotonic_now_ns() - start_mono_ns_);
  return start_mono_ns_ + static_cast<std::int64_t>(elapsed * config_.time_scale);
}

std::int64_t SimulatedSensor::to_monotonic(std::int64_t chip_ns) const {
  return start_mono_ns_ + static_cast<std::int64_t>(static_cast<double>(chip_ns - start_mono_ns_) /
                                                    config_.time_scale);
}

sim::OperatorScript SimulatedSensor::script_for_session() const {
  sim::OperatorScript script;
  script.motion = motion_for(config_);
  script.seed = config_.seed + sessions_;
  const double hold = hold_s(), turn = config_.turn_s;
  if (config_.operator_mode == "faces") {
    script.poses = sim::six_face_poses(hold, turn);
  } else if (config_.operator_mode == "random") {
    script.poses =
        sim::random_poses(static_cast<std::size_t>(config_.poses), script.seed, hold, turn);
  } else if (config_.operator_mode == "guided") {
    std::vector<Eigen::Vector3d> opening(kGuidedOpening.begin(), kGuidedOpening.end());
    opening.resize(std::min<std::size_t>(opening.size(), static_cast<std::size_t>(config_.poses)));
    script.poses = sim::poses_from_directions(opening, hold, turn);
    script.closed_loop = true;
    script.request_hold_s = hold;
    script.request_turn_s = turn;
    script.lift_s = kGuidedLift_s;
  } else {  // still
    script.poses = {sim::Pose{Eigen::Vector3d::UnitZ(), hold, 0.0}};
  }
  // After the script the operator keeps the last pose (closed loop without requests).
  script.closed_loop = true;
  script.max_tilt_deg = config_.max_tilt_deg;  // around lying level, +Z of the carrier
  return script;
}

void SimulatedSensor::start_operator(sim::OperatorScript script) {
  operator_ = std::make_shared<sim::Operator>(std::move(script));
  const std::int64_t t0 = now_ns();
  op_t0_s_ = static_cast<double>(t0) * 1e-9;
  sim::SensorModel model(truth_,
                         {.noise_g = config_.noise_g, .quantize = false, .saturate = false});
  chip_->set_physics(sensor::sim_physics(operator_, model,
                                         {.t0_ns = t0,
                                          .noise_seed = config_.seed + sessions_,
                                          .temperature = temperature_for(config_),
                                          .temperature_t0_ns = start_mono_ns_,
                                          .mount = mount_for(config_),
                                          .gyro = gyro_model()}));
}

double SimulatedSensor::hold_s() const {
  return config_.operator_mode == "guided" ? std::max(config_.hold_s, asked_hold_s_)
                                           : config_.hold_s;
}

void SimulatedSensor::session_started(double asked_hold_s) {
  ++sessions_;
  asked_hold_s_ = asked_hold_s;
  if (config_.operator_mode == "still")
    return;  // keeps lying where it is
  start_operator(script_for_session());
  guided_active_ = config_.operator_mode == "guided";
  session_active_ = true;
  put_down_ = false;
  requested_ = static_cast<int>(
      std::min<std::size_t>(kGuidedOpening.size(), static_cast<std::size_t>(config_.poses)));
  answered_orientations_ = 0;
}

void SimulatedSensor::guidance(const Eigen::Vector3d& up_sensor, std::size_t orientations) {
  if (!guided_active_ || requested_ >= config_.poses || !(up_sensor.norm() > 0.5))
    return;
  const double t = static_cast<double>(now_ns()) * 1e-9 - op_t0_s_;
  if (orientations > answered_orientations_) {
    // Guidance that includes the pose just held: turn to it.
    if (operator_->request_pose(up_sensor, t)) {
      spdlog::debug(
          "sim operator: turns to the guidance after {} orientations ({:+.3f} {:+.3f} "
          "{:+.3f}) at t {:.2f} s",
          orientations, up_sensor.x(), up_sensor.y(), up_sensor.z(), t);
      answered_orientations_ = orientations;
      ++requested_;
    }
  } else if (operator_->waiting_for_request(t) && config_.max_tilt_deg > 0.0) {
    // On a tilt-limited carrier every pose lies within twice the limit of every other, so the
    // guided ones often merge into an earlier orientation (distinct_angle_deg); the solver
    // still has the hold (it merges at 1 degree) and its guidance is new, often a pose held
    // before (repeats are how a small cap is measured best): the operator follows it.
    if (operator_->request_pose(up_sensor, t)) {
      spdlog::debug(
          "sim operator: turns to the guidance after a merged pose ({:+.3f} {:+.3f} "
          "{:+.3f}) at t {:.2f} s",
          up_sensor.x(), up_sensor.y(), up_sensor.z(), t);
      ++requested_;
    }
  } else if (operator_->waiting_for_request(t)) {
    // The pose just held merged into an earlier one, so the guidance is what it was: rather
    // than hold the same pose again, the operator tries a direction of its own.
    request_own_direction(t, "the pose merged into an earlier orientation");
  }
}

void SimulatedSensor::request_own_direction(double t, const char* why) {
  sim::Random rng = sim::Random::derived(config_.seed, static_cast<std::uint64_t>(requested_));
  const Eigen::Vector3d up = rng.unit_vector();
  if (operator_->request_pose(up, t)) {
    spdlog::debug("sim operator: {}; turns to ({:+.3f} {:+.3f} {:+.3f}) of its own at t {:.2f} s",
                  why, up.x(), up.y(), up.z(), t);
    ++requested_;
  }
}

void SimulatedSensor::session_ended() {
  guided_active_ = false;
  session_active_ = false;
}

void SimulatedSensor::tick() {
  const std::int64_t chip_now = now_ns();
  const double now_s = static_cast<double>(chip_now - start_mono_ns_) * 1e-9;
  if (session_active_ && !operator_->holds().empty()) {
    const sim::HoldTruth& last = operator_->holds().back();
    const double t = static_cast<double>(chip_now) * 1e-9 - op_t0_s_;
    const double held = t - last.start_t_s;
    if (std::isinf(last.end_t_s) && guided_active_ && requested_ < config_.poses &&
        held > 3.0 * hold_s() + 2.0) {
      // The bounded wait: no guidance came for the pose just held (a solve that failed, or
      // none at all): rather than wait forever, the operator tries a direction of its own.
      request_own_direction(t, "no guidance came");
    } else if (std::isinf(last.end_t_s) && !put_down_ && held > hold_s() + 1.0 &&
               (!guided_active_ || requested_ >= config_.poses)) {
      // The script is done: the operator puts the sensor down flat, which ends the last hold
      // (a hold counts once the sensor moves on).
      put_down_ = operator_->request_pose(Eigen::Vector3d::UnitZ(), t);
    }
  }
  if (next_fault_ < config_.faults.size()) {
    const SimFault& fault = config_.faults[next_fault_];
    if (!fault_active_ && now_s >= fault.at_s) {
      chip_->disconnect();
      fault_active_ = true;
    } else if (fault_active_ && now_s >= fault.at_s + fault.duration_s) {
      chip_->reconnect(true);
      fault_active_ = false;
      ++next_fault_;
    }
  }
}

std::string SimulatedSensor::describe() const {
  return fmt::format(
      "simulated MPU6050 (register level), operator \"{}\"{}, truth: {}, time x{}",
      config_.operator_mode,
      config_.max_tilt_deg > 0.0
          ? fmt::format(" on a carrier that tilts at most {} deg", config_.max_tilt_deg)
          : std::string(),
      truth_source_, config_.time_scale);
}

}  // namespace accelcal::daemon
