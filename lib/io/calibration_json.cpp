#include "io/calibration_json.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "accelcal/error.hpp"
#include "io/format_error.hpp"
#include "io/json_fields.hpp"

namespace accelcal::io {

namespace {

using json_fields::Place;
using nlohmann::json;
using nlohmann::ordered_json;

constexpr double kMinGravity = 9.0;  // m/s^2: anywhere a person can stand, with margin
constexpr double kMaxGravity = 10.5;
constexpr double kMinTempC = -40.0;  // the MPU6050's operating range
constexpr double kMaxTempC = 85.0;
constexpr double kMaxScalePerC = 0.01;  // 1 %/C: 50 times the datasheet's +-0.02 %/C

// What a calibration of an accelerometer can hold, per input unit: the largest reading (4 times
// the MPU6050's 16 g range, 65536 for counts) and the largest gain (m/s^2 per input unit, 100
// times nominal). Finite values beyond them (a bias of 1e308) are no calibration, and with them
// M (p - b) overflows to infinity for ordinary readings; within them every correction of a
// plausible reading is a finite number.
struct PlausibleRange {
  double reading;
  double gain;
};

PlausibleRange plausible_range(InputUnits units) {
  switch (units) {
    case InputUnits::kG:
      return {64.0, 1000.0};
    case InputUnits::kMps2:
      return {64.0 * kMaxGravity, 100.0};
    case InputUnits::kCounts:
      return {65536.0, 1.0};
    case InputUnits::kRaw:
      break;
  }
  return {1e9, 1e3};  // any linear unit: bounds that keep every product finite
}

// The temperature range a coefficient is applied over (the MPU6050's, -40 to 85 C).
constexpr double kTempSpanC = 125.0;

// ---------------------------------------------------------------------------------------------
// Writing

void require_finite(double v, const char* field) {
  if (!std::isfinite(v))
    throw Error(std::string("calibration field '") + field + "'", "not finite, cannot be saved");
}

ordered_json vector_json(const Eigen::VectorXd& v, const char* field) {
  ordered_json a = ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    require_finite(v[i], field);
    a.push_back(v[i]);
  }
  return a;
}

ordered_json matrix_json(const Eigen::MatrixXd& m, const char* field) {
  ordered_json a = ordered_json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    a.push_back(vector_json(m.row(r).transpose(), field));
  return a;
}

// Optional numbers are written only when finite (a field without a value is left out).
void put_if_finite(ordered_json& j, const char* key, double v) {
  if (std::isfinite(v))
    j[key] = v;
}

ordered_json parameters_json(const Calibration& cal) {
  ordered_json p;
  p["names"] = cal.parameter_names;
  const auto n = static_cast<Eigen::Index>(cal.parameter_names.size());
  // std and covariance only when they describe every parameter and are finite throughout.
  if (cal.parameter_std.size() == n && cal.parameter_std.allFinite())
    p["std"] = vector_json(cal.parameter_std, "parameters.std");
  if (cal.covariance.rows() == n && cal.covariance.cols() == n && cal.covariance.allFinite())
    p["covariance"] = matrix_json(cal.covariance, "parameters.covariance");
  p["prior_dominated"] = cal.prior_dominated;
  return p;
}

ordered_json quality_json(const CalibrationQuality& q) {
  ordered_json j;
  j["converged"] = q.converged;
  j["iterations"] = q.iterations;
  put_if_finite(j, "residual_rms_mg", q.residual_rms_mg);
  put_if_finite(j, "residual_max_mg", q.residual_max_mg);
  put_if_finite(j, "predicted_rms_error_mg", q.predicted_rms_error_mg);
  put_if_finite(j, "condition_number", q.condition_number);
  j["orientations"] = q.orientations;
  return j;
}

ordered_json orientation_json(const OrientationRecord& o) {
  ordered_json j;
  j["mean"] = vector_json(o.mean, "orientations.mean");
  j["variance"] = vector_json(o.variance, "orientations.variance");
  j["samples"] = o.samples;
  j["segments"] = o.segments;
  put_if_finite(j, "temp_c", o.temp_c);
  put_if_finite(j, "residual_mg", o.residual_mg);
  j["rejected"] = o.rejected;
  if (o.rejected || !o.reject_reason.empty())
    j["reject_reason"] = o.reject_reason;
  return j;
}

ordered_json alignment_json(const CarrierAlignment& a) {
  ordered_json j;
  j["rotation"] = matrix_json(a.rotation, "alignment.rotation");
  // The angles are for people reading the file; the reader takes the rotation only.
  const MountAngles m = mount_angles(a.rotation);
  j["roll_deg"] = m.roll_deg;
  j["pitch_deg"] = m.pitch_deg;
  j["yaw_deg"] = m.yaw_deg;
  if (a.heading_from)
    j["heading_from"] = to_string(*a.heading_from);
  if (!a.created_utc.empty())
    j["created_utc"] = a.created_utc;
  return j;
}

ordered_json temperature_json(const TemperatureModel& t) {
  ordered_json j;
  require_finite(t.reference_c, "temperature.reference_c");
  j["reference_c"] = t.reference_c;
  j["bias_per_c"] = vector_json(t.bias_per_c, "temperature.bias_per_c");
  j["scale_per_c"] = vector_json(t.scale_per_c, "temperature.scale_per_c");
  if (std::isfinite(t.min_seen_c) && std::isfinite(t.max_seen_c))
    j["seen_c"] = {t.min_seen_c, t.max_seen_c};
  if (std::all_of(t.predicted_mse_mg2.begin(), t.predicted_mse_mg2.end(),
                  [](double e) { return std::isfinite(e); }))
    j["predicted_mse_mg2"] = t.predicted_mse_mg2;
  return j;
}

ordered_json model_selection_json(const ModelSelection& m) {
  ordered_json j;
  j["kept"] = to_string(m.kept);
  j["reason"] = m.reason;
  j["folds"] = m.folds;
  if (std::isfinite(m.loo_rms_mg_6) && std::isfinite(m.loo_rms_mg_9))
    j["loo_rms_mg"] = {{"bias-scale", m.loo_rms_mg_6}, {"full", m.loo_rms_mg_9}};
  return j;
}

ordered_json reachable_json(const ReachableDirections& r) {
  ordered_json j;
  require_finite(r.tilt_deg, "reachable.tilt_deg");
  j["tilt_deg"] = r.tilt_deg;
  j["up"] = vector_json(r.up, "reachable.up");
  put_if_finite(j, "predicted_rms_error_mg", r.predicted_rms_error_mg);
  put_if_finite(j, "predicted_bound_mg", r.predicted_bound_mg);
  return j;
}

ordered_json sensor_json(const SensorIdentity& s) {
  ordered_json j;
  j["kind"] = s.kind;
  if (!s.bus.empty())
    j["bus"] = s.bus;
  if (s.address >= 0)
    j["address"] = s.address;
  if (s.who_am_i >= 0)
    j["who_am_i"] = s.who_am_i;
  if (s.range_g > 0)
    j["range_g"] = s.range_g;
  if (!s.source.empty())
    j["source"] = s.source;
  return j;
}

// ---------------------------------------------------------------------------------------------
// Reading

double optional_number(const json& obj, const char* key, const Place& place, double absent) {
  const json* v = json_fields::optional(obj, key);
  return v != nullptr ? json_fields::finite_number(*v, place.key(key)) : absent;
}

bool is_utc_timestamp(const std::string& s) {
  // YYYY-MM-DDTHH:MM:SS[.fff]Z
  constexpr std::string_view kPattern = "dddd-dd-ddTdd:dd:dd";
  if (s.size() < kPattern.size() + 1 || s.back() != 'Z')
    return false;
  for (std::size_t i = 0; i < kPattern.size(); ++i) {
    const bool ok = kPattern[i] == 'd' ? std::isdigit(static_cast<unsigned char>(s[i])) != 0
                                       : s[i] == kPattern[i];
    if (!ok)
      return false;
  }
  const std::string rest = s.substr(kPattern.size(), s.size() - kPattern.size() - 1);
  if (rest.empty())
    return true;
  return rest.size() >= 2 && rest[0] == '.' &&
         std::all_of(rest.begin() + 1, rest.end(),
                     [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; });
}

void read_parameters(const json& j, const Place& place, Calibration& cal) {
  json_fields::expect_object(j, place);
  const Place names_place = place.key("names");
  const json& names = json_fields::require(j, "names", place);
  const std::size_t n = json_fields::array(names, names_place);
  std::set<std::string> seen;
  for (std::size_t i = 0; i < n; ++i) {
    std::string name = json_fields::string(names[i], names_place.index(i));
    if (name.empty() || !seen.insert(name).second)
      names_place.index(i).fail("parameter names must be unique and non-empty");
    cal.parameter_names.push_back(std::move(name));
  }
  if (const json* s = json_fields::optional(j, "std")) {
    cal.parameter_std = json_fields::vector(*s, place.key("std"), n);
    for (std::size_t i = 0; i < n; ++i) {
      if (cal.parameter_std[static_cast<Eigen::Index>(i)] < 0.0)
        place.key("std").index(i).fail("a standard deviation cannot be negative");
    }
  }
  if (const json* c = json_fields::optional(j, "covariance"))
    cal.covariance = json_fields::square_matrix(*c, place.key("covariance"), n);
  if (const json* pd = json_fields::optional(j, "prior_dominated")) {
    const Place pd_place = place.key("prior_dominated");
    const std::size_t m = json_fields::array(*pd, pd_place);
    for (std::size_t i = 0; i < m; ++i) {
      std::string name = json_fields::string((*pd)[i], pd_place.index(i));
      if (seen.count(name) == 0)
        pd_place.index(i).fail("\"" + name + "\" is not one of 'parameters'.'names'");
      cal.prior_dominated.push_back(std::move(name));
    }
  }
}

void read_quality(const json& j, const Place& place, CalibrationQuality& q) {
  json_fields::expect_object(j, place);
  constexpr double kUnbounded = std::numeric_limits<double>::infinity();
  q.converged =
      json_fields::boolean(json_fields::require(j, "converged", place), place.key("converged"));
  if (const json* it = json_fields::optional(j, "iterations"))
    q.iterations = static_cast<int>(json_fields::integer(*it, place.key("iterations"), 0, 1 << 30));
  q.residual_rms_mg = optional_number(j, "residual_rms_mg", place, kUnbounded);
  q.residual_max_mg = optional_number(j, "residual_max_mg", place, kUnbounded);
  q.predicted_rms_error_mg = optional_number(j, "predicted_rms_error_mg", place, kUnbounded);
  q.condition_number = optional_number(j, "condition_number", place, kUnbounded);
  if (const json* n = json_fields::optional(j, "orientations")) {
    q.orientations =
        static_cast<std::size_t>(json_fields::integer(*n, place.key("orientations"), 0, 1 << 30));
  }
  for (const char* key : {"residual_rms_mg", "residual_max_mg", "predicted_rms_error_mg"}) {
    const json* v = json_fields::optional(j, key);
    if (v != nullptr && v->get<double>() < 0.0)
      place.key(key).fail("cannot be negative, got " + v->dump());
  }
}

double temperature_c(const json& j, const Place& place) {
  const double t = json_fields::finite_number(j, place);
  if (t < kMinTempC || t > kMaxTempC)
    place.fail("expected a temperature in [-40, 85] C (the MPU6050's operating range), got " +
               j.dump());
  return t;
}

OrientationRecord read_orientation(const json& j, const Place& place) {
  json_fields::expect_object(j, place);
  OrientationRecord o;
  o.mean = json_fields::vector3(json_fields::require(j, "mean", place), place.key("mean"));
  if (const json* v = json_fields::optional(j, "variance")) {
    o.variance = json_fields::vector3(*v, place.key("variance"));
    for (int axis = 0; axis < 3; ++axis) {
      if (o.variance[axis] < 0.0)
        place.key("variance").index(static_cast<std::size_t>(axis)).fail("cannot be negative");
    }
  }
  constexpr long long kMaxCount = 1LL << 40;
  o.samples = static_cast<std::size_t>(json_fields::integer(
      json_fields::require(j, "samples", place), place.key("samples"), 1, kMaxCount));
  if (const json* s = json_fields::optional(j, "segments"))
    o.segments =
        static_cast<std::size_t>(json_fields::integer(*s, place.key("segments"), 0, kMaxCount));
  o.temp_c = std::numeric_limits<double>::quiet_NaN();
  if (const json* t = json_fields::optional(j, "temp_c"))
    o.temp_c = temperature_c(*t, place.key("temp_c"));
  o.residual_mg =
      optional_number(j, "residual_mg", place, std::numeric_limits<double>::quiet_NaN());
  if (const json* r = json_fields::optional(j, "rejected"))
    o.rejected = json_fields::boolean(*r, place.key("rejected"));
  if (const json* r = json_fields::optional(j, "reject_reason"))
    o.reject_reason = json_fields::string(*r, place.key("reject_reason"));
  if (o.rejected && o.reject_reason.empty())
    place.key("reject_reason").fail("a rejected orientation must say why");
  return o;
}

CarrierAlignment read_alignment(const json& j, const Place& place) {
  json_fields::expect_object(j, place);
  CarrierAlignment a;
  const Place rp = place.key("rotation");
  a.rotation = json_fields::matrix3(json_fields::require(j, "rotation", place), rp);
  if (const auto problem = rotation_problem(a.rotation))
    rp.fail("not a rotation: " + *problem);
  if (const json* h = json_fields::optional(j, "heading_from")) {
    const std::string name = json_fields::string(*h, place.key("heading_from"));
    const auto axis = raised_axis_from_string(name);
    if (!axis)
      place.key("heading_from").fail("expected +x, -x, +y or -y, got \"" + name + "\"");
    a.heading_from = *axis;
  }
  if (const json* c = json_fields::optional(j, "created_utc")) {
    a.created_utc = json_fields::string(*c, place.key("created_utc"));
    if (!is_utc_timestamp(a.created_utc))
      place.key("created_utc")
          .fail("expected a UTC time like 2026-12-12T09:30:00Z, got \"" + a.created_utc + "\"");
  }
  return a;
}

TemperatureModel read_temperature(const json& j, const Place& place) {
  json_fields::expect_object(j, place);
  TemperatureModel t;
  t.reference_c =
      temperature_c(json_fields::require(j, "reference_c", place), place.key("reference_c"));
  t.bias_per_c =
      json_fields::vector3(json_fields::require(j, "bias_per_c", place), place.key("bias_per_c"));
  t.scale_per_c =
      json_fields::vector3(json_fields::require(j, "scale_per_c", place), place.key("scale_per_c"));
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(t.scale_per_c[axis]) > kMaxScalePerC)
      place.key("scale_per_c")
          .index(static_cast<std::size_t>(axis))
          .fail("a scale drift above 1 %/C is not a temperature coefficient, got " +
                std::to_string(t.scale_per_c[axis]));
  }
  if (const json* seen = json_fields::optional(j, "seen_c")) {
    const Place sp = place.key("seen_c");
    json_fields::array(*seen, sp, 2);
    t.min_seen_c = temperature_c((*seen)[0], sp.index(0));
    t.max_seen_c = temperature_c((*seen)[1], sp.index(1));
    if (t.min_seen_c > t.max_seen_c)
      sp.fail("expected [lowest, highest]");
  }
  if (const json* mse = json_fields::optional(j, "predicted_mse_mg2")) {
    const Place mp = place.key("predicted_mse_mg2");
    const Eigen::Vector3d e = json_fields::vector3(*mse, mp);
    if (e[0] < 0.0 || e[2] < 0.0)
      mp.fail("the constant and quadratic terms of a mean squared error cannot be negative");
    t.predicted_mse_mg2 = {e[0], e[1], e[2]};
  }
  return t;
}

ModelSelection read_model_selection(const json& j, const Place& place) {
  json_fields::expect_object(j, place);
  ModelSelection m;
  const Place kept_place = place.key("kept");
  const std::string kept = json_fields::string(json_fields::require(j, "kept", place), kept_place);
  const auto model = model_from_string(kept);
  if (!model || (*model != Model::kBiasScale && *model != Model::kFull))
    kept_place.fail("expected \"bias-scale\" or \"full\", got \"" + kept + "\"");
  m.kept = *model;
  if (const json* r = json_fields::optional(j, "reason"))
    m.reason = json_fields::string(*r, place.key("reason"));
  if (const json* f = json_fields::optional(j, "folds"))
    m.folds = static_cast<std::size_t>(json_fields::integer(*f, place.key("folds"), 0, 1 << 30));
  if (const json* loo = json_fields::optional(j, "loo_rms_mg")) {
    const Place lp = place.key("loo_rms_mg");
    json_fields::expect_object(*loo, lp);
    m.loo_rms_mg_6 = json_fields::finite_number(json_fields::require(*loo, "bias-scale", lp),
                                                lp.key("bias-scale"));
    m.loo_rms_mg_9 =
        json_fields::finite_number(json_fields::require(*loo, "full", lp), lp.key("full"));
    for (const char* key : {"bias-scale", "full"}) {
      if ((*loo)[key].get<double>() < 0.0)
        lp.key(key).fail("an RMS cannot be negative, got " + (*loo)[key].dump());
    }
  }
  return m;
}

ReachableDirections read_reachable(const json& j, const Place& place) {
  json_fields::expect_object(j, place);
  ReachableDirections r;
  r.tilt_deg =
      json_fields::finite_number(json_fields::require(j, "tilt_deg", place), place.key("tilt_deg"));
  if (!(r.tilt_deg > 0.0 && r.tilt_deg <= 180.0))
    place.key("tilt_deg")
        .fail("expected an angle in (0, 180] degrees, got " + j["tilt_deg"].dump());
  r.up = json_fields::vector3(json_fields::require(j, "up", place), place.key("up"));
  if (std::abs(r.up.norm() - 1.0) > 1e-6)
    place.key("up").fail("expected a unit vector");
  r.predicted_rms_error_mg =
      optional_number(j, "predicted_rms_error_mg", place, std::numeric_limits<double>::infinity());
  if (r.predicted_rms_error_mg < 0.0)
    place.key("predicted_rms_error_mg").fail("cannot be negative");
  // Absent in files written before it was (NaN: not stated).
  r.predicted_bound_mg =
      optional_number(j, "predicted_bound_mg", place, std::numeric_limits<double>::quiet_NaN());
  if (r.predicted_bound_mg < 0.0)
    place.key("predicted_bound_mg").fail("cannot be negative");
  return r;
}

SensorIdentity read_sensor(const json& j, const Place& place) {
  json_fields::expect_object(j, place);
  SensorIdentity s;
  s.kind = json_fields::string(json_fields::require(j, "kind", place), place.key("kind"));
  if (s.kind.empty())
    place.key("kind").fail("cannot be empty");
  if (const json* v = json_fields::optional(j, "bus"))
    s.bus = json_fields::string(*v, place.key("bus"));
  if (const json* v = json_fields::optional(j, "address"))
    s.address = static_cast<int>(json_fields::integer(*v, place.key("address"), 0, 0x7f));
  if (const json* v = json_fields::optional(j, "who_am_i"))
    s.who_am_i = static_cast<int>(json_fields::integer(*v, place.key("who_am_i"), 0, 0xff));
  if (const json* v = json_fields::optional(j, "range_g"))
    s.range_g = static_cast<int>(json_fields::integer(*v, place.key("range_g"), 1, 1024));
  if (const json* v = json_fields::optional(j, "source"))
    s.source = json_fields::string(*v, place.key("source"));
  return s;
}

// Pretty-printing with numeric arrays kept on one line ("[1.0, 0.0, 0.0]"), so a matrix reads
// as rows and a 9x9 covariance stays nine lines.
bool is_flat(const ordered_json& v) {
  return std::none_of(v.begin(), v.end(),
                      [](const ordered_json& e) { return e.is_array() || e.is_object(); });
}

void pretty(const ordered_json& v, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  if (v.is_object() && !v.empty()) {
    out += "{\n";
    bool first = true;
    for (const auto& [key, child] : v.items()) {
      if (!first)
        out += ",\n";
      first = false;
      out.append(pad).append(ordered_json(key).dump()).append(": ");
      pretty(child, indent + 2, out);
    }
    // Appended piece by piece: `"\n" + std::string(...) + "}"` inlines into a false
    // -Wrestrict at -O3 with GCC 12 (GCC bug 105329), which a Release build turns into an error.
    out += '\n';
    out.append(static_cast<std::size_t>(indent), ' ');
    out += '}';
  } else if (v.is_array() && !v.empty() && !is_flat(v)) {
    out += "[\n";
    for (std::size_t i = 0; i < v.size(); ++i) {
      out += pad;
      pretty(v[i], indent + 2, out);
      out += i + 1 < v.size() ? ",\n" : "\n";
    }
    out.append(static_cast<std::size_t>(indent), ' ');
    out += ']';
  } else if (v.is_array()) {
    out += "[";
    for (std::size_t i = 0; i < v.size(); ++i)
      out.append(i > 0 ? ", " : "").append(v[i].dump());
    out += "]";
  } else {
    out += v.dump();
  }
}

}  // namespace

ordered_json calibration_to_json(const Calibration& cal) {
  ordered_json j;
  j["format"] = kCalibrationFormatName;
  j["version"] = cal.alignment     ? Calibration::kFormatVersion
                 : cal.temperature ? Calibration::kFormatVersionWithTemperature
                                   : Calibration::kFormatVersionWithoutTemperature;
  j["model"] = to_string(cal.model);
  j["input_units"] = to_string(cal.input_units);
  require_finite(cal.gravity_mps2, "gravity_mps2");
  j["gravity_mps2"] = cal.gravity_mps2;
  j["matrix"] = matrix_json(cal.matrix, "matrix");
  j["bias"] = vector_json(cal.bias, "bias");
  j["parameters"] = parameters_json(cal);
  j["quality"] = quality_json(cal.quality);
  ordered_json orientations = ordered_json::array();
  for (const auto& o : cal.orientations)
    orientations.push_back(orientation_json(o));
  j["orientations"] = std::move(orientations);
  if (!cal.created_utc.empty())
    j["created_utc"] = cal.created_utc;
  // A calibration read from a file without "sensor" has no kind: written back without it too
  // (an empty kind is refused by the reader).
  if (!cal.sensor.kind.empty())
    j["sensor"] = sensor_json(cal.sensor);
  if (cal.temperature)
    j["temperature"] = temperature_json(*cal.temperature);
  if (cal.alignment)
    j["alignment"] = alignment_json(*cal.alignment);
  if (cal.model_selection)
    j["model_selection"] = model_selection_json(*cal.model_selection);
  if (cal.reachable)
    j["reachable"] = reachable_json(*cal.reachable);
  return j;
}

Calibration calibration_from_json(const json& j, const std::string& source) {
  const Place doc{&source, ""};
  if (!j.is_object())
    throw FormatError(source, "", "expected a JSON object, got " + json_fields::describe(j));
  const std::string format =
      json_fields::string(json_fields::require(j, "format", doc), doc.key("format"));
  if (format != kCalibrationFormatName) {
    doc.key("format").fail("expected \"" + std::string(kCalibrationFormatName) + "\", got \"" +
                           format + "\" (not an accelcal calibration file)");
  }
  const long long version =
      json_fields::integer(json_fields::require(j, "version", doc), doc.key("version"), 0, 1 << 30);
  if (version < Calibration::kFormatVersionWithoutTemperature ||
      version > Calibration::kFormatVersion) {
    doc.key("version").fail("unsupported version " + std::to_string(version) +
                            " (this accelcal reads versions 1 to " +
                            std::to_string(Calibration::kFormatVersion) + ")");
  }
  Calibration cal;
  const std::string model =
      json_fields::string(json_fields::require(j, "model", doc), doc.key("model"));
  const auto m = model_from_string(model);
  if (!m)
    doc.key("model").fail("unknown model \"" + model +
                          "\" (expected paper, bias-scale, full or auto)");
  cal.model = *m;
  const std::string units =
      json_fields::string(json_fields::require(j, "input_units", doc), doc.key("input_units"));
  const auto u = input_units_from_string(units);
  if (!u)
    doc.key("input_units")
        .fail("unknown units \"" + units + "\" (expected g, mps2, counts or raw)");
  cal.input_units = *u;
  cal.gravity_mps2 = json_fields::finite_number(json_fields::require(j, "gravity_mps2", doc),
                                                doc.key("gravity_mps2"));
  if (cal.gravity_mps2 < kMinGravity || cal.gravity_mps2 > kMaxGravity) {
    doc.key("gravity_mps2")
        .fail("expected local gravity in m/s^2 (9.0 to 10.5), got " + j["gravity_mps2"].dump());
  }
  cal.matrix = json_fields::matrix3(json_fields::require(j, "matrix", doc), doc.key("matrix"));
  // Bounds first: a gain of 1e300 is implausible, not "singular" (its determinant overflows).
  const PlausibleRange plausible = plausible_range(cal.input_units);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (std::abs(cal.matrix(r, c)) > plausible.gain) {
        doc.key("matrix")
            .index(static_cast<std::size_t>(r))
            .index(static_cast<std::size_t>(c))
            .fail(fmt::format("{:g} is not a plausible gain (at most {:g} m/s^2 per {})",
                              cal.matrix(r, c), plausible.gain, units));
      }
    }
  }
  // A singular M maps some readings to nothing: not a correction anyone can use.
  const double scale = cal.matrix.cwiseAbs().maxCoeff();
  if (scale == 0.0 || std::abs(cal.matrix.determinant()) <= 1e-12 * scale * scale * scale)
    doc.key("matrix").fail("the matrix is singular");
  cal.bias = json_fields::vector3(json_fields::require(j, "bias", doc), doc.key("bias"));
  for (int r = 0; r < 3; ++r) {
    if (std::abs(cal.bias[r]) > plausible.reading) {
      doc.key("bias")
          .index(static_cast<std::size_t>(r))
          .fail(fmt::format("{:g} is not a plausible bias (at most {:g} {})", cal.bias[r],
                            plausible.reading, units));
    }
  }
  if (const json* p = json_fields::optional(j, "parameters"))
    read_parameters(*p, doc.key("parameters"), cal);
  if (const json* q = json_fields::optional(j, "quality")) {
    read_quality(*q, doc.key("quality"), cal.quality);
  } else {
    // No quality: nothing is known of its errors (unbounded, as an absent field is), which is
    // not "0 mg".
    constexpr double kUnbounded = std::numeric_limits<double>::infinity();
    cal.quality.residual_rms_mg = kUnbounded;
    cal.quality.residual_max_mg = kUnbounded;
    cal.quality.predicted_rms_error_mg = kUnbounded;
    cal.quality.condition_number = kUnbounded;
  }
  if (const json* os = json_fields::optional(j, "orientations")) {
    const Place place = doc.key("orientations");
    const std::size_t n = json_fields::array(*os, place);
    for (std::size_t i = 0; i < n; ++i)
      cal.orientations.push_back(read_orientation((*os)[i], place.index(i)));
  }
  if (const json* t = json_fields::optional(j, "created_utc")) {
    cal.created_utc = json_fields::string(*t, doc.key("created_utc"));
    if (!is_utc_timestamp(cal.created_utc))
      doc.key("created_utc")
          .fail("expected a UTC time like 2026-12-12T09:30:00Z, got \"" + cal.created_utc + "\"");
  }
  if (const json* s = json_fields::optional(j, "sensor"))
    cal.sensor = read_sensor(*s, doc.key("sensor"));
  if (const json* ms = json_fields::optional(j, "model_selection"))
    cal.model_selection = read_model_selection(*ms, doc.key("model_selection"));
  if (const json* r = json_fields::optional(j, "reachable"))
    cal.reachable = read_reachable(*r, doc.key("reachable"));
  // Temperature terms change what the correction means: only version 2 has them, and a
  // version 2 file must have them (a reader that skipped them would correct wrongly).
  // Version 3 adds the alignment and leaves the temperature terms optional.
  const json* t = json_fields::optional(j, "temperature");
  if (version == 2 && t == nullptr)
    doc.key("temperature").fail("missing (required in version 2)");
  if (version < 2 && t != nullptr)
    doc.key("temperature").fail("only version 2 and 3 files have temperature terms");
  const json* a = json_fields::optional(j, "alignment");
  if (version >= 3 && a == nullptr)
    doc.key("alignment").fail("missing (required in version 3)");
  if (version < 3 && a != nullptr)
    doc.key("alignment").fail("only version 3 files have an alignment");
  if (a != nullptr)
    cal.alignment = read_alignment(*a, doc.key("alignment"));
  if (t != nullptr) {
    cal.temperature = read_temperature(*t, doc.key("temperature"));
    const Place drift = doc.key("temperature").key("bias_per_c");
    for (int axis = 0; axis < 3; ++axis) {
      const double c = cal.temperature->bias_per_c[axis];
      if (std::abs(c) * kTempSpanC > plausible.reading) {
        drift.index(static_cast<std::size_t>(axis))
            .fail(fmt::format("{:g} is not a plausible bias drift (at most {:g} {} per C)", c,
                              plausible.reading / kTempSpanC, units));
      }
    }
  }
  return cal;
}

std::string calibration_to_text(const Calibration& cal) {
  return json_to_text(calibration_to_json(cal));
}

std::string json_to_text(const ordered_json& document) {
  std::string out;
  pretty(document, 0, out);
  return out + "\n";
}

Calibration parse_calibration(std::string_view text, const std::string& source) {
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
    throw FormatError(source, "", "empty file (expected a calibration JSON object)");
  const json j = json_fields::parse_document(text, source);
  return calibration_from_json(j, source);
}

}  // namespace accelcal::io

namespace accelcal {

void to_json(nlohmann::ordered_json& j, const Calibration& cal) {
  j = io::calibration_to_json(cal);
}
void to_json(nlohmann::json& j, const Calibration& cal) {
  j = nlohmann::json::parse(io::calibration_to_json(cal).dump());
}
void from_json(const nlohmann::json& j, Calibration& cal) {
  cal = io::calibration_from_json(j, "calibration");
}

}  // namespace accelcal
