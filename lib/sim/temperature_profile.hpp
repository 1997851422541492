// The die temperature of the simulated sensor over time: constant, a linear ramp, or the
// exponential warm-up of a board after power-on (a Raspberry Pi in a case warms the sensor by
// 10-25 C with a time constant of minutes). Pure function of time; lib/sim's Operator uses it for
// a session, the daemon's simulated chip for the time since power-on.
#pragma once

#include <optional>
#include <string>

namespace accelcal::sim {

enum class TemperatureShape {
  kConstant,  // start_c throughout
  kRamp,      // start_c -> end_c linearly over ramp_s, then end_c
  kWarmUp,    // start_c + (end_c - start_c) (1 - exp(-t / tau_s))
};

const char* to_string(TemperatureShape shape);
// "constant", "ramp", "warm-up"; nullopt otherwise.
std::optional<TemperatureShape> temperature_shape_from_string(const std::string& s);

struct TemperatureProfile {
  TemperatureShape shape = TemperatureShape::kWarmUp;
  double start_c = 25.0;
  double end_c = 32.0;
  double tau_s = 300.0;   // kWarmUp time constant
  double ramp_s = 600.0;  // kRamp duration

  static TemperatureProfile constant(double temp_c) {
    return {TemperatureShape::kConstant, temp_c, temp_c, 300.0, 600.0};
  }

  // Temperature at t seconds from the profile's start (t < 0: start_c).
  double at(double t_s) const;
  // Throws accelcal::Error naming `where`.field for a temperature outside the MPU6050's
  // operating range (-40..85 C) or a non-positive time constant.
  void validate(const std::string& where) const;
};

}  // namespace accelcal::sim
