// accelcal solve: samples in, calibration JSON out (stdout), human summary on stderr.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <optional>

#include "accelcal/gravity.hpp"
#include "calib/error_metric.hpp"
#include "calib/solver.hpp"
#include "cmd_pipeline.hpp"
#include "command.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "io/format_error.hpp"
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
  std::string truth;  // a true calibration (accelcal simulate --truth-out) to compare with
};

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
  if (!r.accepted && !a.emit_rejected) {
    std::cerr << "accelcal: " << in.file.source << ": no acceptable calibration: " << r.reason
              << '\n';
    return kExitRejected;
  }
  if (a.output.empty())
    std::cout << io::calibration_to_text(cal) << std::flush;
  else
    io::save_calibration(a.output, cal);
  return r.accepted ? kExitOk : kExitRejected;
}

const bool registered = register_command({
    "solve",
    "Solve a calibration from a recording: JSON on stdout, a summary on stderr",
    [](CLI::App& sub) -> std::function<int()> {
      auto a = std::make_shared<SolveArgs>();
      sub.add_option("FILE", a->input, "samples: t ax ay az [temp] per line, or - for stdin")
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
      sub.add_flag("-q,--quiet", a->quiet, "no summary on stderr");
      sub.add_flag("--emit-rejected", a->emit_rejected,
                   "print the calibration even when the quality gate rejects it (exit 3)");
      return [a] { return run_reporting_bad_input([&] { return run_solve(*a); }); };
    },
});

}  // namespace
}  // namespace accelcal::tool
