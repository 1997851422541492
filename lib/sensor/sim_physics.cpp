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
  return [op = std::move(op), model = std::move(model), rng, t0 = options.t0_ns,
          profile = options.temperature, power_on = options.temperature_t0_ns,
          mount = options.mount](std::int64_t t_ns) {
    const double t_s = static_cast<double>(t_ns - t0) * 1e-9;
    const double temp_c =
        profile ? profile->at(static_cast<double>(t_ns - power_on) * 1e-9) : op->temperature_c(t_s);
    const Eigen::Vector3d reading = model.measure(mount * op->specific_force_g(t_s), temp_c, *rng);
    // Angular rate of the intended pose: |u x u'| / dt is the rate perpendicular to "up".
    constexpr double kDt = 1e-3;
    const Eigen::Vector3d omega_rad_s =
        mount * (op->nominal_up(t_s).cross(op->nominal_up(t_s + kDt)) / kDt);
    PhysicsSample s;
    for (int axis = 0; axis < 3; ++axis) {
      s.accel_g[static_cast<std::size_t>(axis)] = reading[axis];
      s.gyro_dps[static_cast<std::size_t>(axis)] = omega_rad_s[axis] * 180.0 / std::numbers::pi;
    }
    s.temp_c = temp_c;
    return s;
  };
}

}  // namespace accelcal::sensor
