#include "sensor/sim_physics.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <utility>

#include "accelcal/error.hpp"
#include "sim/random.hpp"

namespace accelcal::sensor {

PhysicsSource sim_physics(std::shared_ptr<sim::Operator> op, sim::SensorModel model,
                          SimPhysicsOptions options) {
  if (!op)
    throw Error("sim_physics", "no operator given");
  if (model.truth().input_units != InputUnits::kG || model.options().quantize ||
      model.options().saturate)
    throw Error("sim_physics",
                "the sensor model must read in g with quantize = saturate = false: the "
                "simulated chip scales, rounds and clamps to its own range");
  auto rng = std::make_shared<sim::Random>(options.noise_seed);
  if (options.temperature)
    options.temperature->validate("sim temperature");
  // The gyro's noise has a stream of its own: the accelerometer's draws do not change with it.
  auto gyro_rng = std::make_shared<sim::Random>(sim::Random::derived(options.noise_seed, 0x6E71));
  // The previous sample's time, for the noise's sample interval (1 kHz until there is one).
  auto last_t_ns = std::make_shared<std::int64_t>(0);
  return [op = std::move(op), model = std::move(model), rng, gyro_rng, last_t_ns,
          t0 = options.t0_ns, profile = options.temperature, power_on = options.temperature_t0_ns,
          mount = options.mount, gyro = options.gyro](std::int64_t t_ns) {
    const double t_s = static_cast<double>(t_ns - t0) * 1e-9;
    const double temp_c =
        profile ? profile->at(static_cast<double>(t_ns - power_on) * 1e-9) : op->temperature_c(t_s);
    const Eigen::Vector3d reading = model.measure(mount * op->specific_force_g(t_s), temp_c, *rng);
    const Eigen::Vector3d omega_rad_s = mount * op->angular_rate_rad_s(t_s);
    // A gap (the chip asleep, disconnected, a rate change) is no sample interval: keep 1 kHz.
    const double dt_s = static_cast<double>(t_ns - *last_t_ns) * 1e-9;
    *last_t_ns = t_ns;
    const double noise_dt_s = dt_s > 0.0 && dt_s <= 0.25 ? dt_s : 1e-3;
    const Eigen::Vector3d rate_dps = gyro ? gyro->measure_dps(omega_rad_s, noise_dt_s, *gyro_rng)
                                          : Eigen::Vector3d(omega_rad_s * 180.0 / std::numbers::pi);
    PhysicsSample s;
    for (int axis = 0; axis < 3; ++axis) {
      s.accel_g[static_cast<std::size_t>(axis)] = reading[axis];
      s.gyro_dps[static_cast<std::size_t>(axis)] = rate_dps[axis];
    }
    s.temp_c = temp_c;
    return s;
  };
}

}  // namespace accelcal::sensor
