// accelcal solve: samples in, calibration JSON out (stdout), human summary on stderr.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <optional>

#include "accelcal/gravity.hpp"
#include "calib/error_metric.hpp"
#include "calib/gyro_calibration.hpp"
#include "calib/solver.hpp"
#include "cmd_pipeline.hpp"
#include "command.hpp"
#include "io/atomic_file.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "io/format_error.hpp"
#include "io/gyro_calibration_json.hpp"
#include "io/utc_time.hpp"

namespace accelcal::tool {
namespace {

struct SolveArgs {
  std::string input;
  std::string model = "auto";
  std::string units;  // empty: the file's comment, else a guess
  std::optional<double> gravity;
  std::optional<double> latitude;
  double height_m = 0.0;
  double max_angle_deg = 1.0;
  double min_hold_s = 1.0;
  std::string output;  // empty: stdout
  bool quiet = false;
  bool emit_rejected = false;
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

void print_summary(const Input& in, const Detection& d, const calib::SolveResult& r, double gravity,
                   double max_angle_deg) {
  const auto& f = in.file;
  const Calibration& cal = r.calibration;
  std::cerr << fmt::format("{}: {} samples over {:.1f} s, units {} ({}), noise {:.3g} rms\n",
                           f.source, f.samples.size(), f.samples.back().t_s - f.samples.front().t_s,
                           to_string(in.units), in.units_origin, d.noise_rms);
  double still_s = 0.0;
  for (const Segment& s : d.segments)
    still_s += s.duration_s();
  std::cerr << fmt::format(
      "{} still holds ({:.1f} s), {} distinct orientations (within 10 deg), "
      "{} solved as separate orientations (within {} deg)\n",
      d.segments.size(), still_s, d.distinct, d.set.size(), max_angle_deg);
  std::cerr << "   #  direction (up)             holds  samples  residual mg\n";
  for (std::size_t i = 0; i < cal.orientations.size(); ++i) {
    const OrientationRecord& o = cal.orientations[i];
    const Eigen::Vector3d up = cal.apply(o.mean).normalized();
    std::cerr << fmt::format(
        "  {:2}  {}  {:5}  {:7}  {:>10}{}\n", i + 1, format_direction(up), o.segments, o.samples,
        std::isfinite(o.residual_mg) ? fmt::format("{:+.2f}", o.residual_mg) : "-",
        o.rejected ? "  rejected: " + o.reject_reason : "");
  }
  const auto& q = cal.quality;
  std::cerr << fmt::format("model {}, g = {:.5f} m/s^2: {} in {} iterations\n",
                           to_string(cal.model), gravity,
                           q.converged ? "converged" : "did not converge", q.iterations);
  std::cerr << fmt::format(
      "residual rms {:.3f} mg, max {:.3f} mg; predicted error {:.3f} mg rms "
      "over all directions\n",
      q.residual_rms_mg, q.residual_max_mg, q.predicted_rms_error_mg);
  if (!cal.prior_dominated.empty()) {
    std::cerr << "resting on the datasheet prior (not yet determined by the data):";
    for (const auto& name : cal.prior_dominated)
      std::cerr << ' ' << name;
    std::cerr << '\n';
  }
  if (r.next_best_direction.squaredNorm() > 0.0) {
    std::cerr << fmt::format("next best orientation: hold {} up -> predicted {:.3f} mg\n",
                             format_direction(r.next_best_direction), r.next_best_predicted_mg);
  }
  std::cerr << (r.accepted ? "accepted\n" : "rejected: " + r.reason + "\n");
}

int run_solve(const SolveArgs& a) {
  const Input in = read_input(a.input, a.units);
  const auto model = model_from_string(a.model);
  if (!model) {
    throw io::FormatError("--model", "",
                          "unknown model '" + a.model + "' (auto, paper, bias-scale or full)");
  }
  DetectionOptions dopt;
  dopt.max_angle_deg = a.max_angle_deg;
  dopt.detector.min_hold_s = a.min_hold_s;
  const Detection d = detect(in, dopt);

  calib::SolverOptions sopt;
  sopt.model = *model;
  sopt.units = in.units;
  sopt.gravity_mps2 = local_gravity(a);
  calib::SolveResult r = calib::solve(d.set.orientations(), sopt);
  Calibration& cal = r.calibration;
  cal.created_utc = io::utc_timestamp();
  cal.sensor.kind = "file";
  cal.sensor.source = in.file.source;

  if (!a.quiet)
    print_summary(in, d, r, sopt.gravity_mps2, a.max_angle_deg);
  const auto gyro = solve_gyro_for(a, in, d, cal, a.quiet);
  if (!a.truth.empty()) {
    const Calibration truth = io::load_calibration(a.truth);
    if (truth.input_units != cal.input_units) {
      throw io::FormatError(a.truth, "",
                            fmt::format("the truth corrects readings in {}, the "
                                        "samples are in {}",
                                        to_string(truth.input_units), to_string(cal.input_units)));
    }
    std::cerr << fmt::format(
        "achieved error against {}: {:.3f} mg rms over the sphere "
        "(predicted {:.3f} mg)\n",
        a.truth, calib::achieved_rms_error_mg(cal, truth), cal.quality.predicted_rms_error_mg);
  }
  const bool accepted = r.accepted && (!gyro || gyro->accepted);
  if (!accepted && !a.emit_rejected) {
    std::cerr << "accelcal: " << in.file.source << ": no acceptable calibration: "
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
      sub.add_option("FILE", a->input,
                     "samples: t ax ay az [gx gy gz] [temp] per line, or - for stdin")
          ->required();
      sub.add_option("--model", a->model, "auto (default), paper, bias-scale or full");
      sub.add_option("--units", a->units,
                     "g, mps2, counts or raw (default: the file's '# units:' comment, else a "
                     "guess from the magnitudes)");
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
