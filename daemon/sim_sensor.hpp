// The simulated sensor of `[sensor] kind = "sim"`: lib/sensor's register-level SimChip, driven by
// lib/sim's operator and sensor model (true error from `[sim] truth`, or a random MPU6050-like
// one from `[sim] seed`; the gyro's from the truth file's `gyro` object or the seed), read by the
// real Mpu6050 driver like a chip on /dev/i2c-N. The daemon
// never sees the truth; the demo and the tests compare against it from the file.
//
// Its clock is CLOCK_MONOTONIC, sped up by `[sim] time_scale` (tests): chip time
// = start + (monotonic - start) * time_scale.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

#include "accelcal/calibration.hpp"
#include "accelcal/gyro_calibration.hpp"
#include "daemon/config.hpp"
#include "sensor/sim_chip.hpp"
#include "sim/gyro_model.hpp"
#include "sim/operator.hpp"

namespace accelcal::daemon {

// The simulated gyro's true error: the `gyro` object of `[sim] truth` (deg/s or rad/s input
// units), else a random MPU6050-like one from `[sim] seed`. Throws accelcal::Error naming the
// file for a gyro object that cannot be used.
GyroCalibration sim_gyro_truth(const SimConfig& config);

class SimulatedSensor {
 public:
  // Throws accelcal::Error for a truth file that cannot be used (names the file and field).
  explicit SimulatedSensor(const SimConfig& config);

  sensor::SimChip& chip() { return *chip_; }
  std::int64_t now_ns() const;                            // chip time
  std::int64_t to_monotonic(std::int64_t chip_ns) const;  // for time stamps and timers

  // A calibration session starts: the operator begins the configured script now. The guided
  // operator holds each pose at least `asked_hold_s` (it follows the hold progress, as a person
  // would), the others `[sim] hold_s`.
  void session_started(double asked_hold_s);
  void session_ended();
  // The daemon's next-best guidance after `orientations` distinct ones ("guided" follows it).
  void guidance(const Eigen::Vector3d& up_sensor, std::size_t orientations);
  // Called every poll: runs scheduled faults and the guided operator's fallback.
  void tick();

  const Calibration& truth() const { return truth_; }
  const GyroCalibration& gyro_truth() const { return gyro_truth_; }  // deg/s input units
  std::string describe() const;  // for the log: operator mode, truth source, time scale

 private:
  void start_operator(sim::OperatorScript script);
  sim::GyroModel gyro_model() const;
  // The guided operator turns to a direction of its own (drawn from the seed), when no useful
  // guidance comes; `t` is operator time.
  void request_own_direction(double t, const char* why);
  sim::OperatorScript script_for_session() const;
  double hold_s() const;  // of this session's poses

  SimConfig config_;
  Calibration truth_;
  GyroCalibration gyro_truth_;
  std::string truth_source_;
  std::int64_t start_mono_ns_ = 0;
  std::shared_ptr<sim::Operator> operator_;
  std::unique_ptr<sensor::SimChip> chip_;
  std::uint64_t sessions_ = 0;
  // Guided operator: poses requested so far in this session and the orientation count the
  // last guided request answered (one request per new orientation; the operator waits, still,
  // for the guidance that includes the pose it just held, see kGuidedLift_s).
  int requested_ = 0;
  std::size_t answered_orientations_ = 0;
  double op_t0_s_ = 0.0;  // chip time (s) at which the current operator's t = 0
  bool guided_active_ = false;
  bool session_active_ = false;
  bool put_down_ = false;      // the operator laid the sensor down after its script
  double asked_hold_s_ = 0.0;  // by the session (session_started)
  std::size_t next_fault_ = 0;
  bool fault_active_ = false;
};

}  // namespace accelcal::daemon
