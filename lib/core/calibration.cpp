#include "accelcal/calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>
#include <utility>

#include "accelcal/gyro_calibration.hpp"

namespace accelcal {

namespace {
constexpr std::array<std::pair<Model, std::string_view>, 4> kModelNames{{
    {Model::kPaper, "paper"},
    {Model::kBiasScale, "bias-scale"},
    {Model::kFull, "full"},
    {Model::kAuto, "auto"},
}};
constexpr std::array<std::pair<InputUnits, std::string_view>, 4> kUnitNames{{
    {InputUnits::kG, "g"},
    {InputUnits::kMps2, "mps2"},
    {InputUnits::kCounts, "counts"},
    {InputUnits::kRaw, "raw"},
}};
constexpr std::array<std::pair<GyroUnits, std::string_view>, 4> kGyroUnitNames{{
    {GyroUnits::kRadPerS, "rad/s"},
    {GyroUnits::kDegPerS, "deg/s"},
    {GyroUnits::kCounts, "counts"},
    {GyroUnits::kRaw, "raw"},
}};

template <typename E, std::size_t N>
const char* name_of(const std::array<std::pair<E, std::string_view>, N>& table, E e) {
  for (const auto& [value, name] : table) {
    if (value == e)
      return name.data();
  }
  return "?";
}

template <typename E, std::size_t N>
std::optional<E> value_of(const std::array<std::pair<E, std::string_view>, N>& table,
                          const std::string& s) {
  for (const auto& [value, name] : table) {
    if (name == s)
      return value;
  }
  return std::nullopt;
}
}  // namespace

const char* to_string(Model m) {
  return name_of(kModelNames, m);
}
std::optional<Model> model_from_string(const std::string& s) {
  return value_of(kModelNames, s);
}
const char* to_string(InputUnits u) {
  return name_of(kUnitNames, u);
}
std::optional<InputUnits> input_units_from_string(const std::string& s) {
  return value_of(kUnitNames, s);
}
const char* to_string(GyroUnits u) {
  return name_of(kGyroUnitNames, u);
}
std::optional<GyroUnits> gyro_units_from_string(const std::string& s) {
  return value_of(kGyroUnitNames, s);
}

Eigen::Matrix3d Calibration::matrix_at(double temp_c) const {
  if (!temperature || !std::isfinite(temp_c))
    return matrix;
  const double dt = temperature->delta(temp_c);
  return (Eigen::Vector3d::Ones() + temperature->scale_per_c * dt).asDiagonal() * matrix;
}

Eigen::Vector3d Calibration::bias_at(double temp_c) const {
  if (!temperature || !std::isfinite(temp_c))
    return bias;
  return bias + temperature->bias_per_c * temperature->delta(temp_c);
}

double Calibration::predicted_rms_error_mg(double temp_c) const {
  if (!temperature || !std::isfinite(temp_c) ||
      !std::all_of(temperature->predicted_mse_mg2.begin(), temperature->predicted_mse_mg2.end(),
                   [](double e) { return std::isfinite(e); }))
    return quality.predicted_rms_error_mg;
  const double dt = temperature->delta(temp_c);
  const auto& e = temperature->predicted_mse_mg2;
  return std::sqrt(std::max(e[0] + e[1] * dt + e[2] * dt * dt, 0.0));
}

double Calibration::predicted_rms_error_reachable_mg(double temp_c) const {
  const double all = predicted_rms_error_mg(temp_c);
  if (!reachable || !std::isfinite(reachable->predicted_rms_error_mg) || !std::isfinite(all))
    return all;
  // At the reference temperature (or none given) the reachable figure itself; away from it,
  // plus the growth the temperature model states.
  const double r = reachable->predicted_rms_error_mg;
  if (!temperature || !std::isfinite(temp_c))
    return r;
  const double at_reference = predicted_rms_error_mg(temperature->reference_c);
  const double growth =
      std::isfinite(at_reference) ? std::max(all * all - at_reference * at_reference, 0.0) : 0.0;
  return std::sqrt(r * r + growth);
}

Calibration Calibration::nominal(InputUnits units, double gravity_mps2) {
  Calibration c;
  c.input_units = units;
  c.gravity_mps2 = gravity_mps2;
  const double scale = units == InputUnits::kG ? gravity_mps2 : 1.0;
  c.matrix = Eigen::Matrix3d::Identity() * scale;
  c.sensor.kind = "nominal";
  return c;
}

}  // namespace accelcal
