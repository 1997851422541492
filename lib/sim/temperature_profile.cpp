#include "sim/temperature_profile.hpp"

#include <array>
#include <cmath>
#include <string_view>
#include <utility>

#include "accelcal/error.hpp"

namespace accelcal::sim {

namespace {
constexpr std::array<std::pair<TemperatureShape, std::string_view>, 3> kShapeNames{{
    {TemperatureShape::kConstant, "constant"},
    {TemperatureShape::kRamp, "ramp"},
    {TemperatureShape::kWarmUp, "warm-up"},
}};
constexpr double kMinOperatingC = -40.0;  // MPU6050 operating range
constexpr double kMaxOperatingC = 85.0;
}  // namespace

const char* to_string(TemperatureShape shape) {
  for (const auto& [value, name] : kShapeNames) {
    if (value == shape)
      return name.data();
  }
  return "?";
}

std::optional<TemperatureShape> temperature_shape_from_string(const std::string& s) {
  for (const auto& [value, name] : kShapeNames) {
    if (name == s)
      return value;
  }
  return std::nullopt;
}

double TemperatureProfile::at(double t_s) const {
  if (!(t_s > 0.0))
    return start_c;
  switch (shape) {
    case TemperatureShape::kConstant:
      return start_c;
    case TemperatureShape::kRamp:
      return t_s >= ramp_s ? end_c : start_c + (end_c - start_c) * t_s / ramp_s;
    case TemperatureShape::kWarmUp:
      return start_c + (end_c - start_c) * (1.0 - std::exp(-t_s / tau_s));
  }
  return start_c;
}

void TemperatureProfile::validate(const std::string& where) const {
  for (const auto& [value, field] : {std::pair{start_c, "start_c"}, std::pair{end_c, "end_c"}}) {
    if (!(value >= kMinOperatingC && value <= kMaxOperatingC))
      throw Error(where + "." + field,
                  "must be a temperature in [-40, 85] C (the MPU6050's operating range), got " +
                      std::to_string(value));
  }
  if (!(tau_s > 0.0) || !std::isfinite(tau_s))
    throw Error(where + ".tau_s", "must be positive and finite");
  if (!(ramp_s > 0.0) || !std::isfinite(ramp_s))
    throw Error(where + ".ramp_s", "must be positive and finite");
}

}  // namespace accelcal::sim
