// The SimChip's physics from lib/sim: the simulated operator's specific force and temperature
// at each sample time, through the sensor model (true calibration error, noise, temperature
// effects). The only place the sensor room depends on lib/sim.
//
//   auto op = std::make_shared<sim::Operator>(script);
//   sim::SensorModel model(sim::random_mpu6050_error(seed), {.quantize = false,
//                                                           .saturate = false});
//   SimChip chip(clock.source(), sim_physics(op, model, {.t0_ns = clock.now_ns()}));
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>

#include "sensor/sim_chip.hpp"
#include "sim/gyro_model.hpp"
#include "sim/operator.hpp"
#include "sim/sensor_model.hpp"
#include "sim/temperature_profile.hpp"

namespace accelcal::sensor {

struct SimPhysicsOptions {
  std::int64_t t0_ns = 0;        // chip time at which the operator's script starts (t = 0 s)
  std::uint64_t noise_seed = 1;  // the model's noise stream
  // The die temperature over time since `temperature_t0_ns` (power-on: a board warms up whatever
  // the operator does); unset: the operator's script's temperature.
  std::optional<sim::TemperatureProfile> temperature = std::nullopt;
  std::int64_t temperature_t0_ns = 0;
  // The chip's mounting in what the operator turns (a carrier): sensor <- carrier. The
  // operator's poses and forces are the carrier's; the chip reads them turned by this.
  Eigen::Matrix3d mount = Eigen::Matrix3d::Identity();
  // The gyro's true error and noise; unset: a perfect gyro (the true rate, no noise).
  std::optional<sim::GyroModel> gyro = std::nullopt;
};

// `model` must work in g with quantisation and saturation off (the chip does both for its
// range); throws accelcal::Error otherwise. The operator is shared so the caller can steer a
// closed-loop script (Operator::request_pose) while the chip samples it. Gyro output is the
// operator's angular rate (Operator::angular_rate_rad_s) through options.gyro, in deg/s; its
// noise is scaled by the time since the previous sample (the chip calls once per sample).
PhysicsSource sim_physics(std::shared_ptr<sim::Operator> op, sim::SensorModel model,
                          SimPhysicsOptions options = {});

}  // namespace accelcal::sensor
