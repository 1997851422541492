#include "report/report_document.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "calib/solver_options.hpp"
#include "calib/static_detector.hpp"
#include "calib/stored_uncertainty.hpp"
#include "io/format_error.hpp"

namespace accelcal::report {

namespace {

using nlohmann::ordered_json;

constexpr double kMpu6050CountsPerGAt2g = 16384.0;  // datasheet, +-2 g full scale
constexpr int kMapStepDeg = 3;                      // error map grid (nodes every 3 degrees)
constexpr std::size_t kTracePoints = 1500;          // time series drawn per recording
// A recording in the calibration's units has a corrected |a| near g; anything further off
// than this is another unit or another sensor.
constexpr double kRecordingMismatch = 0.25;

// 4 significant digits: what a figure can show, and a document a tenth the size.
double round4(double v) {
  if (v == 0.0 || !std::isfinite(v))
    return v;
  const double scale = std::pow(10.0, 3 - std::floor(std::log10(std::abs(v))));
  return std::round(v * scale) / scale;
}

ordered_json vec(const Eigen::Vector3d& v) {
  return ordered_json::array({v.x(), v.y(), v.z()});
}

// Nominal g per input unit, where the units have one (raw has no nominal scale or zero).
std::optional<double> nominal_kappa(const Calibration& cal) {
  switch (cal.input_units) {
    case InputUnits::kG:
      return 1.0;
    case InputUnits::kMps2:
      return 1.0 / cal.gravity_mps2;
    case InputUnits::kCounts:
      return cal.sensor.range_g > 0 ? cal.sensor.range_g / (2.0 * kMpu6050CountsPerGAt2g)
                                    : 1.0 / kMpu6050CountsPerGAt2g;
    case InputUnits::kRaw:
      return std::nullopt;
  }
  return std::nullopt;
}

ordered_json summary(const ReportInputs& in) {
  const Calibration& cal = in.calibration;
  const auto& q = cal.quality;
  ordered_json j;
  j["source"] = in.calibration_source;
  j["model"] = to_string(cal.model);
  j["input_units"] = to_string(cal.input_units);
  j["gravity_mps2"] = cal.gravity_mps2;
  if (!cal.created_utc.empty())
    j["created_utc"] = cal.created_utc;
  ordered_json sensor;
  sensor["kind"] = cal.sensor.kind;
  if (!cal.sensor.bus.empty())
    sensor["bus"] = cal.sensor.bus;
  if (cal.sensor.address >= 0)
    sensor["address"] = cal.sensor.address;
  if (cal.sensor.range_g > 0)
    sensor["range_g"] = cal.sensor.range_g;
  if (!cal.sensor.source.empty())
    sensor["source"] = cal.sensor.source;
  j["sensor"] = sensor;
  ordered_json quality;
  quality["converged"] = q.converged;
  quality["iterations"] = q.iterations;
  quality["orientations"] = q.orientations;
  for (const auto& [name, value] : {std::pair{"predicted_rms_error_mg", q.predicted_rms_error_mg},
                                    std::pair{"residual_rms_mg", q.residual_rms_mg},
                                    std::pair{"residual_max_mg", q.residual_max_mg},
                                    std::pair{"condition_number", q.condition_number}}) {
    if (std::isfinite(value))
      quality[name] = value;
  }
  j["quality"] = quality;
  j["matrix"] = ordered_json::array();
  for (int r = 0; r < 3; ++r)
    j["matrix"].push_back(vec(cal.matrix.row(r).transpose()));
  j["bias"] = vec(cal.bias);
  j["prior_dominated"] = cal.prior_dominated;
  if (cal.reachable) {
    // A tilt-limited carrier: the figure over the directions it can reach (the next-best pose
    // below is one of them), beside the one over all directions.
    ordered_json reachable{{"tilt_deg", cal.reachable->tilt_deg}, {"up", vec(cal.reachable->up)}};
    if (std::isfinite(cal.reachable->predicted_rms_error_mg))
      reachable["predicted_rms_error_mg"] = cal.reachable->predicted_rms_error_mg;
    if (std::isfinite(cal.reachable->predicted_bound_mg))
      reachable["predicted_bound_mg"] = cal.reachable->predicted_bound_mg;
    j["reachable"] = reachable;
  }
  return j;
}

// |a| - g of each hold before correction (the nominal conversion) and after, with its noise.
ordered_json holds(const Calibration& cal) {
  const std::optional<double> kappa = nominal_kappa(cal);
  const double reference_kappa = cal.matrix.diagonal().mean() / cal.gravity_mps2;
  ordered_json out = ordered_json::array();
  for (std::size_t i = 0; i < cal.orientations.size(); ++i) {
    const OrientationRecord& o = cal.orientations[i];
    const calib::HoldFit fit = calib::hold_fit(cal, o);
    ordered_json h;
    h["index"] = i + 1;
    h["up"] = vec(fit.up);
    h["samples"] = o.samples;
    h["segments"] = o.segments;
    if (std::isfinite(o.temp_c))
      h["temp_c"] = o.temp_c;
    // The solver's own figure where the file has it (the report shows what was stored).
    h["residual_mg"] = std::isfinite(o.residual_mg) ? o.residual_mg : fit.residual_mg;
    h["before_mg"] = kappa ? 1000.0 * ((*kappa * o.mean).norm() - 1.0)
                           : 1000.0 * ((reference_kappa * (o.mean - cal.bias)).norm() - 1.0);
    h["noise_mg"] = fit.noise_mg;
    h["rejected"] = o.rejected;
    if (o.rejected)
      h["reject_reason"] = o.reject_reason;
    out.push_back(h);
  }
  return out;
}

ordered_json error_map(const calib::StoredUncertainty& s) {
  ordered_json lat = ordered_json::array(), lon = ordered_json::array(),
               rows = ordered_json::array();
  for (int lo = -180; lo <= 180; lo += kMapStepDeg)
    lon.push_back(lo);
  double worst = 0.0, best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d worst_up = Eigen::Vector3d::UnitZ(), best_up = worst_up;
  for (int la = -90; la <= 90; la += kMapStepDeg) {
    lat.push_back(la);
    ordered_json row = ordered_json::array();
    const double phi = la * std::numbers::pi / 180.0;
    for (int lo = -180; lo <= 180; lo += kMapStepDeg) {
      const double lambda = lo * std::numbers::pi / 180.0;
      const Eigen::Vector3d up(std::cos(phi) * std::cos(lambda), std::cos(phi) * std::sin(lambda),
                               std::sin(phi));
      const double mg = calib::predicted_error_mg(s, up);
      if (mg > worst) {
        worst = mg;
        worst_up = up;
      }
      if (mg < best) {
        best = mg;
        best_up = up;
      }
      row.push_back(round4(mg));
    }
    rows.push_back(row);
  }
  ordered_json j;
  j["lat_deg"] = lat;
  j["lon_deg"] = lon;
  j["mg"] = rows;
  j["max_mg"] = worst;
  j["max_up"] = vec(worst_up);
  j["min_mg"] = best;
  j["min_up"] = vec(best_up);
  j["rms_mg"] = calib::predicted_rms_error_mg(s);
  return j;
}

// The parameter table in datasheet terms: sensitivity and cross-axis in % of the nominal
// sensitivity, offsets in mg, against the MPU6050 tolerances the solver's priors use.
ordered_json parameters(const Calibration& cal) {
  const calib::Priors datasheet;
  const std::optional<double> kappa = nominal_kappa(cal);
  // Raw units have no nominal: scales are shown relative to their mean, offsets without a range.
  const double k = kappa.value_or(cal.matrix.diagonal().mean() / cal.gravity_mps2);
  const double nominal_m = cal.gravity_mps2 * k;  // M entry of a perfect sensor's diagonal
  ordered_json out = ordered_json::array();
  for (std::size_t i = 0; i < cal.parameter_names.size(); ++i) {
    const std::string& name = cal.parameter_names[i];
    const auto idx = static_cast<Eigen::Index>(i);
    const double std_out = idx < cal.parameter_std.size() ? cal.parameter_std(idx) : NAN;
    ordered_json p;
    p["name"] = name;
    double value = 0.0, shown = 0.0, shown_std = NAN;
    std::optional<double> limit;
    if (name.size() == 3 && name[1] == 't' && (name[0] == 'b' || name[0] == 's')) {
      // Temperature drift (bt: zero-g offset per C, st: sensitivity per C).
      const int a = name[2] - '0';
      const bool offset = name[0] == 'b';
      const TemperatureModel t = cal.temperature.value_or(TemperatureModel{});
      value = offset ? t.bias_per_c(a) : t.scale_per_c(a);
      p["meaning"] = fmt::format("{} {} drift", "xyz"[a], offset ? "zero-g offset" : "sensitivity");
      if (offset) {
        shown = kappa ? 1000.0 * k * value : NAN;
        shown_std = 1000.0 * k * std_out;
        if (kappa)
          limit = datasheet.offset_drift_tolerance_mg_per_c(a);
        p["shown_unit"] = "mg/C";
      } else {
        shown = 100.0 * value;
        shown_std = 100.0 * std_out;
        limit = 100.0 * datasheet.scale_drift_tolerance_per_c;
        p["shown_unit"] = "%/C";
      }
    } else if (name[0] == 'm') {
      const int r = name[1] - '0', c = name[2] - '0';
      value = cal.matrix(r, c);
      if (r == c) {
        p["meaning"] = fmt::format("{} sensitivity", "xyz"[r]);
        shown = 100.0 * (value / nominal_m - 1.0);
        limit = 100.0 * datasheet.sensitivity_tolerance;
      } else {
        p["meaning"] = fmt::format("{}{} cross-axis", "xyz"[r], "xyz"[c]);
        shown = 100.0 * value / nominal_m;
        limit = 100.0 * datasheet.cross_axis_tolerance;
      }
      shown_std = 100.0 * std_out / nominal_m;
      p["shown_unit"] = "%";
    } else {
      const int a = name[1] - '0';
      value = cal.bias(a);
      p["meaning"] = fmt::format("{} zero-g offset", "xyz"[a]);
      shown = kappa ? 1000.0 * k * value : NAN;
      shown_std = 1000.0 * k * std_out;
      if (kappa)
        limit = datasheet.offset_tolerance_mg(a);
      p["shown_unit"] = "mg";
    }
    p["value"] = value;
    if (std::isfinite(std_out))
      p["std"] = std_out;
    if (std::isfinite(shown))
      p["shown"] = shown;
    if (std::isfinite(shown_std))
      p["shown_std"] = shown_std;
    if (limit) {
      p["datasheet_limit"] = *limit;
      p["outside"] = std::isfinite(shown) && std::abs(shown) > *limit;
    }
    p["prior_dominated"] = std::find(cal.prior_dominated.begin(), cal.prior_dominated.end(),
                                     name) != cal.prior_dominated.end();
    out.push_back(p);
  }
  return out;
}

ordered_json recording(const Calibration& cal, const io::SampleFile& file) {
  if (file.units && *file.units != cal.input_units) {
    throw io::FormatError(file.source, "",
                          fmt::format("the recording is in {} (its '# units:' comment) but the "
                                      "calibration corrects readings in {}",
                                      to_string(*file.units), to_string(cal.input_units)));
  }
  std::vector<double> norms;
  norms.reserve(file.samples.size());
  for (const Sample& s : file.samples)
    norms.push_back(cal.apply(s.v).norm());
  std::vector<double> sorted = norms;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  const double median = sorted[sorted.size() / 2];
  if (std::abs(median / cal.gravity_mps2 - 1.0) > kRecordingMismatch) {
    throw io::FormatError(
        file.source, "",
        fmt::format("does not match the calibration ({} units): corrected, its median |a| is "
                    "{:.4g} m/s^2 where g is {:.4g}; is it in other units or from another sensor?",
                    to_string(cal.input_units), median, cal.gravity_mps2));
  }
  ordered_json j;
  j["source"] = file.source;
  j["samples"] = file.samples.size();
  // Decimated by min/max per bucket, so a jolt survives the thinning.
  const std::size_t n = file.samples.size();
  const std::size_t bucket = std::max<std::size_t>(1, (2 * n + kTracePoints - 1) / kTracePoints);
  ordered_json t = ordered_json::array(), amg = ordered_json::array(), temp = ordered_json::array();
  for (std::size_t b = 0; b < n; b += bucket) {
    const std::size_t e = std::min(n, b + bucket);
    const auto [lo, hi] = std::minmax_element(norms.begin() + static_cast<std::ptrdiff_t>(b),
                                              norms.begin() + static_cast<std::ptrdiff_t>(e));
    for (auto it : {lo, hi}) {
      const auto i = static_cast<std::size_t>(it - norms.begin());
      t.push_back(round4(file.samples[i].t_s - file.samples.front().t_s));
      amg.push_back(round4(1000.0 * (norms[i] / cal.gravity_mps2 - 1.0)));
      if (file.has_temperature)
        temp.push_back(round4(file.samples[i].temp_c));
    }
  }
  j["t_s"] = t;
  j["norm_error_mg"] = amg;
  if (file.has_temperature)
    j["temp_c"] = temp;
  // The still holds the detector finds, for shading the time axis.
  calib::StaticDetector detector{calib::DetectorOptions{}};
  ordered_json hold_spans = ordered_json::array();
  auto add = [&](const std::optional<Segment>& seg) {
    if (seg)
      hold_spans.push_back({round4(seg->start_t_s - file.samples.front().t_s),
                            round4(seg->end_t_s - file.samples.front().t_s)});
  };
  for (const Sample& s : file.samples)
    add(detector.push(s));
  add(detector.flush());
  j["holds"] = hold_spans;
  return j;
}

// The covariance block of the named parameters (zero where a name is not estimated).
Eigen::MatrixXd covariance_of(const Calibration& cal, const std::vector<std::string>& names) {
  std::vector<std::optional<Eigen::Index>> index;
  for (const std::string& name : names) {
    const auto it = std::find(cal.parameter_names.begin(), cal.parameter_names.end(), name);
    index.push_back(it == cal.parameter_names.end() || cal.covariance.rows() == 0
                        ? std::nullopt
                        : std::optional<Eigen::Index>(it - cal.parameter_names.begin()));
  }
  const auto n = static_cast<Eigen::Index>(names.size());
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      if (index[i] && index[j] && *index[i] < cal.covariance.rows() &&
          *index[j] < cal.covariance.cols())
        c(i, j) = cal.covariance(*index[i], *index[j]);
  return c;
}

// The temperature model as the report draws it: the zero-g offset b(T) = b + c (T - T0) as the
// acceleration it causes (M b(T), in mg), with its 1-sigma band from the stored covariance of
// b and c (M taken as exact: its own uncertainty is second order here), and the predicted
// error at T; every 1 C over the temperatures seen, widened by 10 C each side within the
// chip's operating range (-40 to 85 C), so the reader sees how fast the figures grow outside.
ordered_json temperature_curve(const Calibration& cal) {
  const TemperatureModel& tm = *cal.temperature;
  double low = tm.reference_c, high = tm.reference_c;
  if (std::isfinite(tm.min_seen_c) && std::isfinite(tm.max_seen_c)) {
    low = tm.min_seen_c;
    high = tm.max_seen_c;
  }
  low = std::max(-40.0, std::floor(low) - 10.0);
  high = std::min(85.0, std::ceil(high) + 10.0);
  const Eigen::MatrixXd c =
      covariance_of(cal, {"b0", "b1", "b2", "bt0", "bt1", "bt2"});  // input units (per C)
  const double to_mg = 1000.0 / cal.gravity_mps2;
  ordered_json points = ordered_json::array();
  for (double t = low; t <= high + 1e-9; t += 1.0) {
    const double dt = tm.delta(t);
    const Eigen::Vector3d offset = to_mg * cal.matrix * cal.bias_at(t);
    // d b(T) = d b + dT d c: its covariance in input units, then through M to mg.
    Eigen::Matrix<double, 3, 6> jacobian;
    jacobian << Eigen::Matrix3d::Identity(), dt * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d cov_mg =
        to_mg * to_mg * cal.matrix * (jacobian * c * jacobian.transpose()) * cal.matrix.transpose();
    const Eigen::Vector3d std_mg = cov_mg.diagonal().cwiseMax(0.0).cwiseSqrt();
    ordered_json point{
        {"temp_c", t},
        {"offset_mg",
         ordered_json::array({round4(offset.x()), round4(offset.y()), round4(offset.z())})},
        {"std_mg",
         ordered_json::array({round4(std_mg.x()), round4(std_mg.y()), round4(std_mg.z())})}};
    const double predicted = cal.predicted_rms_error_mg(t);
    if (std::isfinite(predicted))
      point["predicted_rms_error_mg"] = round4(predicted);
    points.push_back(std::move(point));
  }
  return points;
}

ordered_json history_entry(const CalibrationSummary& cal, const std::string& source) {
  ordered_json h;
  h["source"] = source;
  if (!cal.created_utc.empty())
    h["created_utc"] = cal.created_utc;
  if (std::isfinite(cal.predicted_rms_error_mg))
    h["predicted_rms_error_mg"] = cal.predicted_rms_error_mg;
  if (std::isfinite(cal.residual_rms_mg))
    h["residual_rms_mg"] = cal.residual_rms_mg;
  h["orientations"] = cal.orientations;
  if (cal.temp_c)
    h["temp_c"] = *cal.temp_c;
  return h;
}

}  // namespace

ordered_json build_report_document(const ReportInputs& in) {
  const Calibration& cal = in.calibration;
  if (cal.orientations.empty()) {
    throw io::FormatError(in.calibration_source, "orientations",
                          "no orientations: a report draws the holds the calibration was solved "
                          "from, and this calibration lists none (a hand-written or nominal "
                          "file?)");
  }
  ordered_json doc;
  doc["format"] = kReportFormatName;
  doc["version"] = 1;
  doc["calibration"] = summary(in);
  doc["holds"] = holds(cal);
  doc["parameters"] = parameters(cal);
  if (const auto s = calib::stored_uncertainty(cal)) {
    doc["error_map"] = error_map(*s);
    const calib::NextBestPose next = calib::stored_next_best(cal, *s);
    if (next.direction.squaredNorm() > 0.0) {
      doc["next_best"] = {{"up", vec(next.direction)},
                          {"predicted_rms_error_mg", next.predicted_rms_mg},
                          {"current_rms_error_mg", next.current_rms_mg}};
    }
  }
  ordered_json recordings = ordered_json::array();
  for (const io::SampleFile& file : in.recordings)
    recordings.push_back(recording(cal, file));
  if (!recordings.empty())
    doc["recordings"] = recordings;
  // Sections other rooms add to the calibration file, passed through as stored.
  for (const char* key : {"temperature", "temperature_model", "gyro", "gyroscope"}) {
    if (in.calibration_json.is_object() && in.calibration_json.contains(key))
      doc[key] = in.calibration_json[key];
  }
  if (cal.temperature) {
    if (!doc.contains("temperature") || !doc["temperature"].is_object())
      doc["temperature"] = ordered_json::object();
    doc["temperature"]["curve"] = temperature_curve(cal);
    // The offset's drift as the acceleration it causes, mg per C (M c: b(T) is linear in T).
    doc["temperature"]["offset_drift_mg_per_c"] =
        vec(1000.0 / cal.gravity_mps2 * cal.matrix * cal.temperature->bias_per_c);
  }
  if (!in.history.empty()) {
    ordered_json history = ordered_json::array();
    history.push_back(history_entry(summarize(cal), in.calibration_source + " (this one)"));
    for (std::size_t i = 0; i < in.history.size(); ++i)
      history.push_back(history_entry(
          in.history[i], i < in.history_sources.size() ? in.history_sources[i] : "history"));
    doc["history"] = history;
  }
  return doc;
}

}  // namespace accelcal::report
