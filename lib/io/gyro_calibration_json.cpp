#include "io/gyro_calibration_json.hpp"

#include <Eigen/LU>
#include <cmath>

#include "accelcal/error.hpp"
#include "io/format_error.hpp"
#include "io/input_limits.hpp"
#include "io/json_fields.hpp"
#include "io/whole_file.hpp"

namespace accelcal::io {

namespace {

using nlohmann::json;
using nlohmann::ordered_json;

ordered_json numbers(const Eigen::MatrixXd& m, const char* field) {
  if (!m.allFinite())
    throw Error(std::string("gyro calibration field '") + field + "'",
                "not finite, cannot be saved");
  ordered_json a = ordered_json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    if (m.cols() == 1) {
      a.push_back(m(r, 0));
      continue;
    }
    ordered_json row = ordered_json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      row.push_back(m(r, c));
    a.push_back(std::move(row));
  }
  return a;
}

void put_if_finite(ordered_json& j, const char* key, double v) {
  if (std::isfinite(v))
    j[key] = v;
}

}  // namespace

ordered_json gyro_calibration_to_json(const GyroCalibration& g) {
  ordered_json j;
  j["input_units"] = to_string(g.input_units);
  j["matrix"] = numbers(g.matrix, "matrix");
  j["bias"] = numbers(g.bias, "bias");
  ordered_json p;
  p["names"] = g.parameter_names;
  const auto n = static_cast<Eigen::Index>(g.parameter_names.size());
  if (g.parameter_std.size() == n && g.parameter_std.allFinite())
    p["std"] = numbers(g.parameter_std, "parameters.std");
  if (g.covariance.rows() == n && g.covariance.cols() == n && g.covariance.allFinite())
    p["covariance"] = numbers(g.covariance, "parameters.covariance");
  p["prior_dominated"] = g.prior_dominated;
  j["parameters"] = std::move(p);
  ordered_json q;
  q["converged"] = g.quality.converged;
  q["iterations"] = g.quality.iterations;
  put_if_finite(q, "residual_rms_deg", g.quality.residual_rms_deg);
  put_if_finite(q, "residual_max_deg", g.quality.residual_max_deg);
  put_if_finite(q, "uncalibrated_rms_deg", g.quality.uncalibrated_rms_deg);
  put_if_finite(q, "bias_std_dps", g.quality.bias_std_dps);
  put_if_finite(q, "bias_spread_dps", g.quality.bias_spread_dps);
  put_if_finite(q, "condition_number", g.quality.condition_number);
  q["pairs"] = g.quality.pairs;
  j["quality"] = std::move(q);
  ordered_json holds = ordered_json::array();
  for (const GyroHoldRecord& h : g.holds) {
    ordered_json o;
    o["start_t_s"] = h.start_t_s;
    o["end_t_s"] = h.end_t_s;
    o["samples"] = h.samples;
    o["mean"] = numbers(h.mean, "holds[].mean");
    o["variance"] = numbers(h.variance, "holds[].variance");
    put_if_finite(o, "temp_c", h.temp_c);
    holds.push_back(std::move(o));
  }
  j["holds"] = std::move(holds);
  ordered_json pairs = ordered_json::array();
  for (const GyroPairRecord& r : g.pairs) {
    ordered_json o;
    o["from_hold"] = r.from_hold;
    o["to_hold"] = r.to_hold;
    put_if_finite(o, "rotation_deg", r.rotation_deg);
    put_if_finite(o, "residual_deg", r.residual_deg);
    put_if_finite(o, "uncalibrated_deg", r.uncalibrated_deg);
    o["rejected"] = r.rejected;
    if (r.rejected)
      o["reject_reason"] = r.reject_reason;
    pairs.push_back(std::move(o));
  }
  j["pairs"] = std::move(pairs);
  return j;
}

GyroCalibration gyro_calibration_from_json(const json& j, const std::string& source) {
  const json_fields::Place place = json_fields::Place{&source, ""}.key("gyro");
  json_fields::expect_object(j, place);
  GyroCalibration g;
  const std::string units =
      json_fields::string(json_fields::require(j, "input_units", place), place.key("input_units"));
  const auto parsed = gyro_units_from_string(units);
  if (!parsed)
    place.key("input_units").fail("unknown units \"" + units + "\" (rad/s, deg/s, counts or raw)");
  g.input_units = *parsed;
  g.matrix = json_fields::matrix3(json_fields::require(j, "matrix", place), place.key("matrix"));
  if (std::abs(g.matrix.determinant()) == 0.0)
    place.key("matrix").fail("singular matrix");
  g.bias = json_fields::vector3(json_fields::require(j, "bias", place), place.key("bias"));
  return g;
}

std::optional<GyroCalibration> load_gyro_calibration(const std::filesystem::path& path) {
  const std::string text = read_whole_file(path.string(), kMaxCalibrationFileBytes);
  const json j = json_fields::parse_document(text, path.string());
  const json* gyro = j.is_object() ? json_fields::optional(j, "gyro") : nullptr;
  if (gyro == nullptr)
    return std::nullopt;
  return gyro_calibration_from_json(*gyro, path.string());
}

std::optional<nlohmann::ordered_json> load_gyro_object(const std::filesystem::path& path) {
  const std::string text = read_whole_file(path.string(), kMaxCalibrationFileBytes);
  const json j = json_fields::parse_document(text, path.string());  // names line:column
  const json* gyro = j.is_object() ? json_fields::optional(j, "gyro") : nullptr;
  if (gyro == nullptr)
    return std::nullopt;
  gyro_calibration_from_json(*gyro, path.string());
  // Parsed once more, keeping the fields' order; the text was read once, so it is the same.
  return nlohmann::ordered_json::parse(text).at("gyro");
}

}  // namespace accelcal::io
