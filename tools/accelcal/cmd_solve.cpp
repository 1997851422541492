// accelcal solve: samples in, calibration JSON out (stdout), human summary on stderr.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>

#include "accelcal/gravity.hpp"
#include "calib/error_metric.hpp"
#include "calib/gyro_calibration.hpp"
#include "calib/solver.hpp"
#include "cmd_pipeline.hpp"
#include "command.hpp"
#include "counts_range.hpp"
#include "io/atomic_file.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "io/format_error.hpp"
#include "io/gyro_calibration_json.hpp"
#include "io/utc_time.hpp"

namespace accelcal::tool {
namespace {

struct SolveArgs {
  std::vector<std::string> inputs;  // several: their holds pooled into one solve
  std::string model = "auto";
  std::string temperature = "auto";
  std::vector<double> at_temps;        // print the predicted (and achieved) error at these
  std::string units;                   // empty: the file's comment, else a guess
  std::optional<int> range_g;          // counts: the chip's full-scale range
  std::optional<double> counts_per_g;  // counts or raw: what one g reads
  std::optional<double> gravity;
  std::optional<double> latitude;
  double height_m = 0.0;
  double max_angle_deg = 1.0;
  double min_hold_s = 1.0;
  std::string output;  // empty: stdout
  bool quiet = false;
  bool emit_rejected = false;
  double reachable_tilt_deg = 0.0;  // a tilt-limited carrier: 0 = every direction
  std::string truth;       // a true calibration (accelcal simulate --truth-out) to compare with
  std::string gyro_file;   // t gx gy gz, same time stamps (else the input's gyro columns)
  std::string gyro_units;  // empty: a guess
  int gyro_range_dps = 250;
};

// The gyro, when the input has one: bias, scale and misalignment from the same holds, in the
// frame of the accelerometer calibration just solved.
std::optional<calib::GyroSolveResult> solve_gyro_for(const SolveArgs& a, const Input& in,
                                                     const Detection& d, const Calibration& acc,
                                                     bool quiet) {
  const std::vector<Eigen::Vector3d> rates = read_gyro(in, a.gyro_file);
  if (rates.empty())
    return std::nullopt;
  std::string origin;
  calib::GyroSolverOptions o;
  o.units = gyro_units_for(rates, a.gyro_units, origin);
  o.range_dps = a.gyro_range_dps;
  if (o.units == GyroUnits::kCounts && calib::nominal_gyro_scale(o.units, o.range_dps) == 0.0) {
    throw io::FormatError("--gyro-range", "",
                          fmt::format("{}: expected 250, 500, 1000 or 2000", a.gyro_range_dps));
  }
  std::vector<double> t;
  t.reserve(in.file.samples.size());
  for (const Sample& s : in.file.samples)
    t.push_back(s.t_s);
  std::vector<calib::GyroHold> holds;
  for (const Segment& seg : d.segments) {
    const auto first = static_cast<std::size_t>(seg.first_index);
    holds.push_back(calib::make_gyro_hold(in.file.samples, first, first + seg.count - 1, acc));
  }
  calib::GyroSolveResult r = calib::solve_gyro(t, rates, holds, o);
  if (!quiet) {
    const GyroCalibration& g = r.calibration;
    std::cerr << fmt::format(
        "gyro: units {} ({}), {} holds, {} of {} turns used; residual {:.3f} deg rms, max "
        "{:.3f} deg (nominal {:.2f} deg); bias std {:.4f} deg/s, hold-to-hold spread {:.4f} "
        "deg/s\n",
        to_string(o.units), origin, g.holds.size(), g.quality.pairs, g.pairs.size(),
        g.quality.residual_rms_deg, g.quality.residual_max_deg, g.quality.uncalibrated_rms_deg,
        g.quality.bias_std_dps, g.quality.bias_spread_dps);
    for (std::size_t i = 0; i < g.pairs.size(); ++i) {
      if (g.pairs[i].rejected)
        std::cerr << fmt::format("  turn {}: rejected: {}\n", i + 1, g.pairs[i].reject_reason);
    }
    std::cerr << (r.accepted ? "gyro accepted\n" : "gyro rejected: " + r.reason + "\n");
  }
  return r;
}

double local_gravity(const SolveArgs& a) {
  if (a.gravity) {
    if (!std::isfinite(*a.gravity) || *a.gravity < 9.0 || *a.gravity > 10.5)
      throw io::FormatError("--gravity", "",
                            fmt::format("expected m/s^2 in [9.0, 10.5], got {}", *a.gravity));
    return *a.gravity;
  }
  if (a.latitude) {
    try {
      return wgs84_gravity(*a.latitude, a.height_m);
    } catch (const Error& e) {
      throw io::FormatError("--latitude/--height", "", e.what());
    }
  }
  return kStandardGravity;
}

// One recording as read and detected (several are pooled into one solve).
struct Recording {
  Input in;
  Detection d;
};

void print_recording(const Recording& rec, double max_angle_deg) {
  const auto& f = rec.in.file;
  const Detection& d = rec.d;
  std::cerr << fmt::format("{}: {} samples over {:.1f} s, units {} ({}), noise {:.3g} rms\n",
                           f.source, f.samples.size(), f.samples.back().t_s - f.samples.front().t_s,
                           to_string(rec.in.units), rec.in.units_origin, d.noise_rms);
  double still_s = 0.0;
  for (const Segment& s : d.segments)
    still_s += s.duration_s();
  std::cerr << fmt::format(
      "{} still holds ({:.1f} s), {} distinct orientations (within 10 deg), "
      "{} solved as separate orientations (within {} deg)\n",
      d.segments.size(), still_s, d.distinct, d.set.size(), max_angle_deg);
}

void print_temperature(const Calibration& cal, const std::vector<double>& at_temps) {
  if (!cal.temperature)
    return;
  const TemperatureModel& t = *cal.temperature;
  std::cerr << fmt::format(
      "temperature: reference {:.1f} C, seen {:.1f} to {:.1f} C; offset drift ({:+.3g}, {:+.3g}, "
      "{:+.3g}) units/C, scale drift ({:+.2g}, {:+.2g}, {:+.2g}) %/C\n",
      t.reference_c, t.min_seen_c, t.max_seen_c, t.bias_per_c.x(), t.bias_per_c.y(),
      t.bias_per_c.z(), 100.0 * t.scale_per_c.x(), 100.0 * t.scale_per_c.y(),
      100.0 * t.scale_per_c.z());
  std::vector<double> temps = at_temps;
  if (temps.empty())
    temps = {t.min_seen_c - 10.0, t.reference_c, t.max_seen_c + 10.0};
  std::string line = "predicted error at";
  for (double temp : temps)
    line += fmt::format(" {:.1f} C: {:.3f} mg;", temp, cal.predicted_rms_error_mg(temp));
  line.back() = '\n';
  std::cerr << line;
}

void print_summary(const calib::SolveResult& r, double gravity,
                   const std::vector<double>& at_temps) {
  const Calibration& cal = r.calibration;
  std::cerr << "   #  direction (up)             holds  samples  temp C  residual mg\n";
  for (std::size_t i = 0; i < cal.orientations.size(); ++i) {
    const OrientationRecord& o = cal.orientations[i];
    const Eigen::Vector3d up = cal.apply(o.mean, o.temp_c).normalized();
    std::cerr << fmt::format(
        "  {:2}  {}  {:5}  {:7}  {:>6}  {:>10}{}\n", i + 1, format_direction(up), o.segments,
        o.samples, std::isfinite(o.temp_c) ? fmt::format("{:.1f}", o.temp_c) : "-",
        std::isfinite(o.residual_mg) ? fmt::format("{:+.2f}", o.residual_mg) : "-",
        o.rejected ? "  rejected: " + o.reject_reason : "");
  }
  const auto& q = cal.quality;
  std::cerr << fmt::format("model {}, g = {:.5f} m/s^2: {} in {} iterations\n",
                           to_string(cal.model), gravity,
                           q.converged ? "converged" : "did not converge", q.iterations);
  std::cerr << fmt::format(
      "residual rms {:.3f} mg, max {:.3f} mg; predicted error {:.3f} mg rms "
      "over all directions{}\n",
      q.residual_rms_mg, q.residual_max_mg, q.predicted_rms_error_mg,
      cal.temperature ? fmt::format(" at {:.1f} C", cal.temperature->reference_c) : "");
  if (cal.reachable) {
    std::cerr << fmt::format(
        "reachable: up within {:.1f} deg of {}: predicted error {:.3f} mg rms over those "
        "directions, 90 % below {:.3f} mg ({:.3f} mg over all)\n",
        cal.reachable->tilt_deg, format_direction(cal.reachable->up),
        cal.reachable->predicted_rms_error_mg, cal.reachable->predicted_bound_mg,
        q.predicted_rms_error_mg);
  }
  if (cal.model_selection) {
    std::cerr << fmt::format("model selection: {} terms kept ({}): {}\n",
                             cal.model_selection->kept == Model::kFull ? 9 : 6,
                             to_string(cal.model_selection->kept), cal.model_selection->reason);
  }
  print_temperature(cal, at_temps);
  if (!r.temperature_note.empty())
    std::cerr << "temperature: " << r.temperature_note << '\n';
  if (!cal.prior_dominated.empty()) {
    std::cerr << "resting on the datasheet prior (not yet determined by the data):";
    for (const auto& name : cal.prior_dominated)
      std::cerr << ' ' << name;
    std::cerr << '\n';
  }
  if (r.next_best_direction.squaredNorm() > 0.0) {
    std::cerr << fmt::format("next best orientation: hold {} up -> predicted {:.3f} mg{}{}\n",
                             format_direction(r.next_best_direction), r.next_best_predicted_mg,
                             cal.reachable ? " over the reachable directions" : "",
                             r.more_poses_help ? "" : " (more poses would not help much)");
  }
  std::cerr << (r.accepted ? "accepted\n" : "rejected: " + r.reason + "\n");
}

calib::TemperatureTerms parse_temperature_terms(const std::string& name) {
  if (name == "auto")
    return calib::TemperatureTerms::kAuto;
  if (name == "off")
    return calib::TemperatureTerms::kOff;
  throw io::FormatError("--temperature", "", "unknown value '" + name + "' (auto or off)");
}

// Reads and detects every recording; they must agree on their units, and when there are
// several, each needs its temperature column (pooling holds whose temperatures are unknown
// would mix temperatures the solve cannot tell apart).
std::vector<Recording> read_recordings(const SolveArgs& a, CountsScale& scale) {
  DetectionOptions dopt;
  dopt.max_angle_deg = a.max_angle_deg;
  dopt.detector.min_hold_s = a.min_hold_s;
  std::vector<Recording> recs;
  for (const std::string& path : a.inputs) {
    Input in = read_input(path, a.units);
    if (!recs.empty() && in.units != recs.front().in.units) {
      throw io::FormatError(
          in.file.source, "",
          fmt::format("the samples are in {} ({}) but {} is in {}; say --units",
                      to_string(in.units), in.units_origin, recs.front().in.file.source,
                      to_string(recs.front().in.units)));
    }
    if (a.inputs.size() > 1 && !in.file.has_temperature) {
      throw io::FormatError(in.file.source, "",
                            "no temperature column: pooling several recordings needs each "
                            "one's temp_c (t ax ay az [gx gy gz] temp_c)");
    }
    if (recs.empty())
      scale = counts_scale(in.units, a.range_g, a.counts_per_g);
    Detection d = detect(in, dopt);
    require_rest_fits_range(in.file, in.units, d.segments, scale);
    recs.push_back({std::move(in), std::move(d)});
  }
  return recs;
}

int run_solve(const SolveArgs& a) {
  const auto model = model_from_string(a.model);
  if (!model) {
    throw io::FormatError("--model", "",
                          "unknown model '" + a.model + "' (auto, paper, bias-scale or full)");
  }
  const calib::TemperatureTerms temperature = parse_temperature_terms(a.temperature);
  CountsScale scale;
  const std::vector<Recording> recs = read_recordings(a, scale);
  const Input& in = recs.front().in;
  std::vector<Orientation> orientations;
  std::string sources;
  for (const Recording& rec : recs) {
    const auto& o = rec.d.set.orientations();
    orientations.insert(orientations.end(), o.begin(), o.end());
    sources += (sources.empty() ? "" : " ") + rec.in.file.source;
  }

  calib::SolverOptions sopt;
  sopt.model = *model;
  sopt.units = in.units;
  sopt.counts_per_g = scale.counts_per_g;
  sopt.temperature = temperature;
  sopt.gravity_mps2 = local_gravity(a);
  sopt.reachable_tilt_deg = a.reachable_tilt_deg;
  calib::SolveResult r = calib::solve(orientations, sopt);
  Calibration& cal = r.calibration;
  cal.created_utc = io::utc_timestamp();
  cal.sensor.kind = "file";
  cal.sensor.source = sources;
  cal.sensor.range_g = scale.range_g;

  if (!a.quiet) {
    for (const Recording& rec : recs)
      print_recording(rec, a.max_angle_deg);
    if (scale.counts_per_g > 0.0)
      std::cerr << fmt::format("scale: {:g} counts per g ({})\n", scale.counts_per_g, scale.origin);
    print_summary(r, sopt.gravity_mps2, a.at_temps);
  }
  // The gyro's turns are between consecutive holds of one recording.
  std::optional<calib::GyroSolveResult> gyro;
  if (recs.size() == 1)
    gyro = solve_gyro_for(a, in, recs.front().d, cal, a.quiet);
  else if (!a.gyro_file.empty())
    throw io::FormatError("--gyro", "", "takes one recording; several FILEs were given");
  else if (!a.quiet && std::any_of(recs.begin(), recs.end(),
                                   [](const Recording& rec) { return !rec.in.file.gyro.empty(); }))
    std::cerr << "gyro: not solved from several recordings (solve it from one)\n";
  if (!a.truth.empty()) {
    const Calibration truth = io::load_calibration(a.truth);
    if (truth.input_units != cal.input_units) {
      throw io::FormatError(a.truth, "",
                            fmt::format("the truth corrects readings in {}, the "
                                        "samples are in {}",
                                        to_string(truth.input_units), to_string(cal.input_units)));
    }
    const double reference = cal.temperature ? cal.temperature->reference_c : NAN;
    std::cerr << fmt::format(
        "achieved error against {}: {:.3f} mg rms over the sphere "
        "(predicted {:.3f} mg){}\n",
        a.truth, calib::achieved_rms_error_mg(cal, truth, reference),
        cal.quality.predicted_rms_error_mg,
        cal.temperature ? fmt::format(" at {:.1f} C", reference) : "");
    if (cal.reachable) {
      std::cerr << fmt::format(
          "achieved error over the reachable directions: {:.3f} mg rms (predicted {:.3f} mg, 90 % "
          "below {:.3f} mg)\n",
          calib::achieved_reachable_rms_error_mg(cal, truth, reference),
          cal.reachable->predicted_rms_error_mg, cal.reachable->predicted_bound_mg);
    }
    for (double temp : a.at_temps) {
      std::cerr << fmt::format("achieved error at {:.1f} C: {:.3f} mg (predicted {:.3f} mg)\n",
                               temp, calib::achieved_rms_error_mg(cal, truth, temp),
                               cal.predicted_rms_error_mg(temp));
    }
  }
  const bool accepted = r.accepted && (!gyro || gyro->accepted);
  if (!accepted && !a.emit_rejected) {
    std::cerr << "accelcal: " << sources << ": no acceptable calibration: "
              << (r.accepted ? "gyro: " + gyro->reason : r.reason) << '\n';
    return kExitRejected;
  }
  nlohmann::ordered_json doc = io::calibration_to_json(cal);
  if (gyro)
    doc["gyro"] = io::gyro_calibration_to_json(gyro->calibration);
  const std::string text = io::json_to_text(doc);
  if (a.output.empty())
    std::cout << text << std::flush;
  else
    io::write_file_atomically(a.output, text);
  return accepted ? kExitOk : kExitRejected;
}

const bool registered = register_command({
    "solve",
    "Solve a calibration from a recording: JSON on stdout, a summary on stderr",
    [](CLI::App& sub) -> std::function<int()> {
      auto a = std::make_shared<SolveArgs>();
      sub.add_option("FILE", a->inputs,
                     "samples: t ax ay az [gx gy gz] [temp_c] per line, or - for stdin; several "
                     "recordings (each with temp_c, e.g. one cold, one warm) are solved as one")
          ->required();
      sub.add_option("--temperature", a->temperature,
                     "auto (default: temperature terms when the holds have temperatures) or off "
                     "(temperature-blind)");
      sub.add_option("--at-temp", a->at_temps,
                     "print the predicted error (and with --truth the achieved one) at these "
                     "temperatures, C");
      sub.add_option("--model", a->model, "auto (default), paper, bias-scale or full");
      sub.add_option("--units", a->units,
                     "g, mps2, counts or raw (default: the file's '# units:' comment, else a "
                     "guess from the magnitudes)");
      auto* range = sub.add_option(
          "--range-g", a->range_g,
          "full-scale range of the chip for --units counts: 2, 4, 8 or 16 (default 2); the "
          "priors scale with it");
      auto* cpg = sub.add_option("--counts-per-g", a->counts_per_g,
                                 "what one g reads, for --units counts or raw (instead of "
                                 "--range-g, e.g. for another chip)");
      range->excludes(cpg);
      auto* g = sub.add_option("--gravity", a->gravity, "local gravity, m/s^2 (default 9.80665)");
      auto* lat = sub.add_option("--latitude", a->latitude,
                                 "latitude in degrees: local gravity from WGS-84");
      sub.add_option("--height", a->height_m, "height above the ellipsoid, m (with --latitude)");
      g->excludes(lat);
      sub.add_option(
          "--max-angle", a->max_angle_deg,
          "holds closer than this (degrees) are one orientation (default 1: merging holds "
          "further apart shortens their mean and biases the fit)");
      sub.add_option("--min-hold", a->min_hold_s, "shortest hold kept, s (default 1)");
      sub.add_option("-o,--output", a->output,
                     "write the calibration to this file (atomically) instead of stdout");
      sub.add_option("--reachable-tilt", a->reachable_tilt_deg,
                     "a carrier that tilts at most DEG from its resting level (the first hold): "
                     "guidance within it, the predicted error also over those directions")
          ->check(CLI::Range(0.0, 180.0));
      sub.add_option("--truth", a->truth,
                     "a true calibration (simulate --truth-out): print the achieved error");
      sub.add_option("--gyro", a->gyro_file,
                     "the gyro's rates: t gx gy gz per line, the same time stamps as FILE "
                     "(else FILE's columns t ax ay az gx gy gz [temp], if it has them)");
      sub.add_option("--gyro-units", a->gyro_units,
                     "rad/s, deg/s, counts or raw (default: a guess from the magnitudes)");
      sub.add_option("--gyro-range", a->gyro_range_dps,
                     "gyro full-scale range in deg/s for --gyro-units counts (default 250)");
      sub.add_flag("-q,--quiet", a->quiet, "no summary on stderr");
      sub.add_flag("--emit-rejected", a->emit_rejected,
                   "print the calibration even when the quality gate rejects it (exit 3)");
      return [a] { return run_reporting_bad_input([&] { return run_solve(*a); }); };
    },
});

}  // namespace
}  // namespace accelcal::tool
