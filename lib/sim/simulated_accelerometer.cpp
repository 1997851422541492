#include "sim/simulated_accelerometer.hpp"

#include <cmath>
#include <limits>

#include "accelcal/error.hpp"

namespace accelcal::sim {

SimulatedAccelerometer::SimulatedAccelerometer(Operator op, SensorModel model,
                                               SamplingOptions sampling)
    : op_(std::move(op)), model_(std::move(model)), sampling_(sampling), rng_(sampling.seed) {
  if (!(sampling_.rate_hz > 0.0) || !std::isfinite(sampling_.rate_hz))
    throw Error("sampling rate_hz", "must be finite and positive");
}

double SimulatedAccelerometer::time_s() const {
  return sampling_.t0_s + static_cast<double>(index_) / sampling_.rate_hz;
}

bool SimulatedAccelerometer::finished() const {
  return op_.finished(time_s() - sampling_.t0_s);
}

Sample SimulatedAccelerometer::next() {
  // Operator time starts at 0; the stamps start at t0 (e.g. a CLOCK_MONOTONIC origin).
  const double t_op = static_cast<double>(index_) / sampling_.rate_hz;
  Sample s;
  s.t_s = sampling_.t0_s + t_op;
  if (sampling_.dt_jitter_s > 0.0)
    s.t_s += rng_.uniform(-sampling_.dt_jitter_s, sampling_.dt_jitter_s);
  const double temp_c = op_.temperature_c(t_op);
  bool clamped = false;
  s.v = model_.measure(op_.specific_force_g(t_op), temp_c, rng_, &clamped);
  if (clamped)
    ++saturated_;
  if (sampling_.report_temperature)
    s.temp_c =
        temp_c + (sampling_.temp_noise_c > 0.0 ? sampling_.temp_noise_c * rng_.normal() : 0.0);
  ++index_;
  return s;
}

std::vector<Sample> SimulatedAccelerometer::generate_all() {
  const double remaining_s = op_.end_t_s() - (time_s() - sampling_.t0_s);
  if (!std::isfinite(remaining_s))
    throw Error("simulated accelerometer", "closed-loop script without max_duration_s never ends");
  std::vector<Sample> out;
  out.reserve(static_cast<std::size_t>(std::max(0.0, remaining_s) * sampling_.rate_hz) + 2);
  while (!finished())
    out.push_back(next());
  return out;
}

bool SimulatedAccelerometer::request_pose(const Eigen::Vector3d& up_sensor) {
  return op_.request_pose(up_sensor, time_s() - sampling_.t0_s);
}

}  // namespace accelcal::sim
