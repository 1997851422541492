// A simulated accelerometer stream: an Operator (motion) sampled at a rate through a SensorModel
// (errors, noise), producing accelcal::Sample exactly as a driver or a file reader would. Used by
// `accelcal simulate`, the daemon's simulated source and everyone's tests and benchmarks.
//
//   sim::OperatorScript script{.poses = sim::random_poses(12, seed)};
//   sim::SimulatedAccelerometer acc(sim::Operator(script),
//                                   sim::SensorModel(sim::random_mpu6050_error(seed)));
//   while (!acc.finished()) detector.push(acc.next());
//   // acc.truth() is the exact correction, acc.op().still_intervals() the true holds.
#pragma once

#include <cstdint>
#include <vector>

#include "accelcal/sample.hpp"
#include "sim/operator.hpp"
#include "sim/sensor_model.hpp"

namespace accelcal::sim {

struct SamplingOptions {
  double rate_hz = 100.0;
  double t0_s = 0.0;          // time stamp of the first sample
  double dt_jitter_s = 0.0;   // uniform +- jitter of each time stamp (the grid itself is exact)
  double temp_noise_c = 0.0;  // white noise on the reported temperature
  bool report_temperature = true;  // false: Sample::temp_c stays NaN
  std::uint64_t seed = 1;          // noise stream (independent of the operator's seed)
};

class SimulatedAccelerometer {
 public:
  SimulatedAccelerometer(Operator op, SensorModel model, SamplingOptions sampling = {});

  // The next sample (index() advances by one). Past finished() it keeps sampling the last pose.
  Sample next();
  // All remaining samples until the operator has finished (open loop) or max_duration_s.
  std::vector<Sample> generate_all();
  bool finished() const;

  // Closed loop: ask the operator to hold this direction next (at the current time).
  bool request_pose(const Eigen::Vector3d& up_sensor);

  std::uint64_t index() const { return index_; }  // samples produced so far
  double time_s() const;                          // time stamp of the next sample
  std::uint64_t saturated_samples() const { return saturated_; }

  const Operator& op() const { return op_; }
  const SensorModel& model() const { return model_; }
  const Calibration& truth() const { return model_.truth(); }

 private:
  Operator op_;
  SensorModel model_;
  SamplingOptions sampling_;
  Random rng_;
  std::uint64_t index_ = 0;
  std::uint64_t saturated_ = 0;
};

}  // namespace accelcal::sim
