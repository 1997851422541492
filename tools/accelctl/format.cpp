#include "format.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "calib/stored_uncertainty.hpp"
#include "io/calibration_json.hpp"

namespace accelcal::accelctl {

std::string format_status(const protocol::Status& s) {
  std::string out = fmt::format(
      "state:        {}\nsensor:       {} ({}), {:.0f} Hz, {} samples, {} bus errors, {} resets\n"
      "calibration:  {}\nclients:      {}\n",
      s.state, s.sensor, s.sensor_kind, s.rate_hz, s.samples, s.sensor_errors, s.sensor_resets,
      s.calibrated
          ? fmt::format("stored (created {}, predicted error {:.2f} mg)",
                        s.calibration_created_utc.value_or("?"),
                        s.predicted_error_mg.value_or(std::numeric_limits<double>::quiet_NaN()))
          : std::string("none (samples use the nominal scale)"),
      s.clients);
  if (s.calibration_note)
    out += "note:         " + *s.calibration_note + "\n";
  if (s.message)
    out += "last message: " + *s.message + "\n";
  out +=
      "health:       " +
      (s.health ? format_health(*s.health)
                : std::string("no check yet (the sensor has not been still outside a session)")) +
      "\n";
  return out;
}

std::string format_health(const protocol::Health& h) {
  std::string out = fmt::format("{}: residual {:+.2f} mg (expected spread {:.2f} mg)", h.verdict,
                                h.residual_mg, h.spread_mg);
  if (h.temp_c)
    out += fmt::format(" at {:.1f} C", *h.temp_c);
  if (h.predicted_error_mg)
    out += fmt::format(", predicted error {:.2f} mg", *h.predicted_error_mg);
  if (h.gyro_bias_dps)
    out += fmt::format(", gyro zero-rate offset {:+.4f} {:+.4f} {:+.4f} deg/s",
                       (*h.gyro_bias_dps)[0], (*h.gyro_bias_dps)[1], (*h.gyro_bias_dps)[2]);
  return out + "; " + h.why;
}

std::string format_sample(const protocol::Sample& s) {
  const auto& a = s.acc_mps2;
  const double norm = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  std::string out =
      fmt::format("{:>8} {:.6f}  acc {:+9.5f} {:+9.5f} {:+9.5f} m/s^2  |a| {:8.5f}", s.seq,
                  static_cast<double>(s.t_mono_ns) * 1e-9, a[0], a[1], a[2], norm);
  if (s.raw_g)
    out +=
        fmt::format("  raw {:+.5f} {:+.5f} {:+.5f} g", (*s.raw_g)[0], (*s.raw_g)[1], (*s.raw_g)[2]);
  if (s.temp_c)
    out += fmt::format("  {:.1f} C", *s.temp_c);
  if (s.gyro_rad_s)
    out += fmt::format("  gyro {:+8.5f} {:+8.5f} {:+8.5f} rad/s", (*s.gyro_rad_s)[0],
                       (*s.gyro_rad_s)[1], (*s.gyro_rad_s)[2]);
  if (s.gyro_raw_rad_s)
    out += fmt::format("  gyro_raw {:+8.5f} {:+8.5f} {:+8.5f} rad/s", (*s.gyro_raw_rad_s)[0],
                       (*s.gyro_raw_rad_s)[1], (*s.gyro_raw_rad_s)[2]);
  if (s.roll_deg && s.pitch_deg)
    out += fmt::format("  roll {:+.3f} pitch {:+.3f} deg", *s.roll_deg, *s.pitch_deg);
  out += s.calibrated ? "" : "  (uncalibrated)";
  return out;
}

std::string progress_bar(double fraction, int width) {
  const int filled = std::clamp(static_cast<int>(std::lround(fraction * width)), 0, width);
  return "[" + std::string(static_cast<std::size_t>(filled), '#') +
         std::string(static_cast<std::size_t>(width - filled), '.') + "]";
}

double angle_deg(const protocol::Vector3& a, const protocol::Vector3& b) {
  const double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  if (na == 0.0 || nb == 0.0)
    return std::numeric_limits<double>::quiet_NaN();
  const double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb);
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

std::string format_progress(const protocol::CalProgress& p) {
  std::string out =
      fmt::format("{:<11} orientations {}/{}", p.event, p.orientations, p.min_orientations);
  if (p.reachable_predicted_error_mg) {
    // A tilt-limited carrier: the target is on the reachable figure; the other is what small
    // tilts cannot see.
    out += fmt::format("  predicted {:.2f} mg within {:.0f} deg of rest",
                       *p.reachable_predicted_error_mg, p.reachable_tilt_deg.value_or(0.0));
    if (p.target_error_mg)
      out += fmt::format(" (target {:.2f})", *p.target_error_mg);
    if (p.predicted_error_mg)
      out += fmt::format(", {:.1f} mg over all directions", *p.predicted_error_mg);
  } else {
    if (p.predicted_error_mg)
      out += fmt::format("  predicted {:.2f} mg", *p.predicted_error_mg);
    if (p.target_error_mg)
      out += fmt::format(" (target {:.2f})", *p.target_error_mg);
  }
  if (p.next_hint)
    out += "  next: " + *p.next_hint;
  if (p.message)
    out += "  - " + *p.message;
  return out;
}

std::string format_calibration(const nlohmann::json& c) {
  if (c.is_null())
    return "no calibration stored\n";
  std::string out;
  out +=
      fmt::format("model:      {}   input units: {}   gravity: {} m/s^2\n", c.value("model", "?"),
                  c.value("input_units", "?"), c.value("gravity_mps2", 0.0));
  if (c.contains("matrix")) {
    out += "matrix M:   (a = M (p - b), m/s^2 per input unit)\n";
    for (const auto& row : c["matrix"]) {
      out += "           ";
      for (const auto& v : row)
        out += fmt::format(" {:+12.6f}", v.get<double>());
      out += "\n";
    }
  }
  if (c.contains("bias")) {
    out += "bias b:    ";
    for (const auto& v : c["bias"])
      out += fmt::format(" {:+12.6f}", v.get<double>());
    out += "\n";
  }
  if (c.contains("quality")) {
    const auto& q = c["quality"];
    out += fmt::format(
        "quality:    predicted RMS error {:.3f} mg, residual RMS {:.3f} mg (max {:.3f}), "
        "{} orientations, converged: {}\n",
        q.value("predicted_rms_error_mg", std::numeric_limits<double>::quiet_NaN()),
        q.value("residual_rms_mg", 0.0), q.value("residual_max_mg", 0.0),
        q.value("orientations", 0), q.value("converged", false) ? "yes" : "no");
  }
  if (const auto r = c.find("reachable"); r != c.end() && r->is_object()) {
    const auto up = r->value("up", nlohmann::json::array({0.0, 0.0, 0.0}));
    out += fmt::format(
        "reachable:  up within {:.1f} deg of ({:+.3f} {:+.3f} {:+.3f}): predicted RMS error {} "
        "over those directions{} (the figure above is over all)\n",
        r->value("tilt_deg", 0.0), up[0].get<double>(), up[1].get<double>(), up[2].get<double>(),
        r->contains("predicted_rms_error_mg")
            ? fmt::format("{:.3f} mg", r->value("predicted_rms_error_mg", 0.0))
            : std::string("unbounded"),
        r->contains("predicted_bound_mg") ? fmt::format(", below {:.3f} mg with 90 % probability",
                                                        r->value("predicted_bound_mg", 0.0))
                                          : std::string());
    // What the carrier needs is its tilt reading at rest: that part of the error is measured
    // even where the figure over all directions rests on the priors.
    try {
      const Calibration cal = io::calibration_from_json(c, "calibration");
      if (const auto s = calib::stored_uncertainty(cal); s && cal.reachable) {
        const double mg = calib::predicted_tilt_error_mg(*s, cal.reachable->up);
        out += fmt::format(
            "at rest:    the tilt reading's predicted error {:.3f} mg ({:.3f} deg), RMS\n", mg,
            std::atan(mg / 1000.0) * 180.0 / M_PI);
      }
    } catch (const std::exception&) {
      // A file the daemon could not read would not be shown here; nothing more to add.
    }
  }
  if (const auto prior = c.find("parameters"); prior != c.end() && prior->is_object()) {
    const auto names = prior->value("prior_dominated", nlohmann::json::array());
    if (!names.empty()) {
      std::string list;
      for (const auto& n : names)
        list += " " + n.get<std::string>();
      out +=
          "prior:      resting on the datasheet prior (the holds did not determine them):" + list +
          "\n";
    }
  }
  if (const auto g = c.find("gyro"); g != c.end() && g->is_object()) {
    const auto q = g->value("quality", nlohmann::json::object());
    out += fmt::format(
        "gyro:       {:.3f} deg RMS over {} turns (nominal correction {:.3f} deg), input units "
        "{}\n",
        q.value("residual_rms_deg", std::numeric_limits<double>::quiet_NaN()), q.value("pairs", 0),
        q.value("uncalibrated_rms_deg", std::numeric_limits<double>::quiet_NaN()),
        g->value("input_units", "?"));
  } else {
    out += "gyro:       not calibrated\n";
  }
  if (const auto t = c.find("temperature"); t != c.end() && t->is_object()) {
    // Offset drift in mg/C when the input is in g (the simulator's, the daemon's), else in
    // input units; the span seen says where the terms are measured and where extrapolated.
    const bool in_g = c.value("input_units", "") == "g";
    std::string drift;
    for (const auto& v : t->value("bias_per_c", nlohmann::json::array()))
      drift += fmt::format(" {:+.3f}", v.get<double>() * (in_g ? 1000.0 : 1.0));
    const auto seen = t->find("seen_c");
    out += fmt::format("temperature: model at {:.1f} C, offset drift{} {}/C, {}\n",
                       t->value("reference_c", 0.0), drift, in_g ? "mg" : "units",
                       seen != t->end() && seen->is_array() && seen->size() == 2
                           ? fmt::format("holds seen at {:.1f}..{:.1f} C", (*seen)[0].get<double>(),
                                         (*seen)[1].get<double>())
                           : std::string("span seen unknown"));
  } else {
    out += "temperature: no model (the correction does not depend on the temperature)\n";
  }
  out += fmt::format("created:    {}\n", c.value("created_utc", "?"));
  if (const auto a = c.find("alignment"); a != c.end() && a->is_object()) {
    out += fmt::format(
        "alignment:  carrier's frame (a = R M (p - b)): roll {:+.3f} deg, pitch {:+.3f} deg, "
        "yaw {}{}\n",
        a->value("roll_deg", 0.0), a->value("pitch_deg", 0.0),
        a->contains("heading_from")
            ? fmt::format("{:+.3f} deg (from raising {})", a->value("yaw_deg", 0.0),
                          a->value("heading_from", "?"))
            : std::string("0 (not measured)"),
        a->contains("created_utc") ? ", recorded " + a->value("created_utc", "?") : "");
  } else {
    out += "alignment:  none (acceleration in the chip's frame; accelctl level records one)\n";
  }
  return out;
}

std::string format_history(const protocol::History& h) {
  if (h.entries.empty())
    return "no earlier calibrations stored (each one a calibration replaces is kept here)\n";
  const auto mg = [](const std::optional<double>& v) {
    return v ? fmt::format("{:.3f}", *v) : std::string("unbounded");
  };
  std::string out = fmt::format("{:>3}  {:<20}  {:>12}  {:>11}  {:>5}  {:>6}\n", "#", "created",
                                "predicted mg", "residual mg", "holds", "temp C");
  for (const protocol::HistoryItem& e : h.entries) {
    if (e.error) {
      out += fmt::format("{:>3}  does not load: {}\n", e.number, *e.error);
      continue;
    }
    out +=
        fmt::format("{:>3}  {:<20}  {:>12}  {:>11}  {:>5}  {:>6}\n", e.number,
                    e.created_utc.value_or("?"), mg(e.predicted_error_mg),
                    e.residual_rms_mg ? fmt::format("{:.3f}", *e.residual_rms_mg) : "?",
                    e.orientations, e.temp_c ? fmt::format("{:.1f}", *e.temp_c) : std::string("-"));
  }
  out += "restore one with: accelctl restore NUMBER\n";
  return out;
}

}  // namespace accelcal::accelctl
