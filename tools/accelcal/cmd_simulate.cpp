// accelcal simulate: a recording of an operator turning a sensor with known errors, written as
// the CSV `accelcal solve` reads, plus the true calibration (--truth-out) in the same JSON
// schema. The physics is lib/sim's; this file only wires options to it.
#include <fmt/format.h>

#include <charconv>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "cmd_pipeline.hpp"
#include "command.hpp"
#include "io/calibration_file.hpp"
#include "io/format_error.hpp"
#include "io/input_limits.hpp"
#include "io/sample_writer.hpp"
#include "io/utc_time.hpp"
#include "io/whole_file.hpp"
#include "sim/simulated_accelerometer.hpp"

namespace accelcal::tool {
namespace {

// Bounds on what one run may simulate (docs/security.md): a hold or turn of at most an hour
// and at most 10 million samples in all (~0.5 GB of text), so `--hold 1e9` is refused at once
// instead of running for ever.
constexpr double kMaxHoldS = 3600.0;
constexpr double kMaxTurnS = 3600.0;
constexpr double kMaxSimulatedSamples = 1e7;

struct SimulateArgs {
  std::uint64_t seed = 1;
  std::string poses = "12";  // N random poses, "faces", or a file of directions
  double hold_s = 3.0;
  double turn_s = 1.5;
  double rate_hz = 100.0;
  double noise_mg = 3.5;
  std::string units = "g";
  int range_g = 2;
  double gravity_mps2 = 9.80665;
  std::string truth_in;  // a calibration file: simulate this error instead of a random one
  std::string truth_out;
  bool perfect = false;  // no error at all (identity correction)
  double jolt_probability = 0.0;
  double tremor_mg = 0.0;
  double wobble_deg = 0.0;
  bool hand_held = false;
  std::string temp_profile = "warm-up";  // constant, ramp, warm-up
  double temp_start_c = 25.0;
  double temp_end_c = 32.0;
  double temp_tau_s = 300.0;    // warm-up time constant
  double temp_ramp_s = 600.0;   // ramp duration
  std::string tempco = "none";  // "datasheet": temperature coefficients drawn within it
  double dt_jitter_s = 0.0;
  double max_tilt_deg = 0.0;  // a tilt-limited carrier (0: none), resting lying level
  std::string output;         // empty: stdout
};

// "x y z [hold_s]" per line, '#' comments: the caller's own poses.
std::vector<sim::Pose> read_pose_file(const std::string& path, double hold_s, double turn_s) {
  const std::string text = io::read_whole_file(path, io::kMaxPoseScriptBytes);
  std::istringstream lines(text);
  std::string line;
  std::vector<sim::Pose> poses;
  for (std::size_t n = 1; std::getline(lines, line); ++n) {
    const auto hash = line.find('#');
    if (hash != std::string::npos)
      line.resize(hash);
    for (char& c : line) {
      if (c == ',' || c == ';')
        c = ' ';
    }
    std::istringstream fields(line);
    std::vector<double> v;
    std::string token;
    while (fields >> token) {
      double x = 0.0;
      const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), x);
      if (ec != std::errc() || end != token.data() + token.size() || !std::isfinite(x))
        throw io::FormatError(path, n, line.find(token) + 1,
                              "expected a number, got '" + token + "'");
      v.push_back(x);
    }
    if (v.empty())
      continue;
    if (v.size() != 3 && v.size() != 4)
      throw io::FormatError(path, n, 1, "expected 'x y z' or 'x y z hold_s'");
    const Eigen::Vector3d up(v[0], v[1], v[2]);
    if (!(up.norm() > 0.0))
      throw io::FormatError(path, n, 1, "a pose direction cannot be zero");
    if (v.size() == 4 && !(v[3] > 0.0 && v[3] <= kMaxHoldS))
      throw io::FormatError(path, n, 1, fmt::format("hold time must be in (0, {:g}] s", kMaxHoldS));
    poses.push_back({up.normalized(), v.size() == 4 ? v[3] : hold_s, turn_s});
  }
  if (poses.empty())
    throw io::FormatError(path, "", "no poses");
  return poses;
}

std::vector<sim::Pose> make_poses(const SimulateArgs& a) {
  if (a.poses == "faces")
    return sim::six_face_poses(a.hold_s, a.turn_s);
  std::size_t n = 0;
  const auto [end, ec] = std::from_chars(a.poses.data(), a.poses.data() + a.poses.size(), n);
  if (ec == std::errc() && end == a.poses.data() + a.poses.size()) {
    if (n < 1 || n > 10000)
      throw io::FormatError("--poses", "", "expected 1 to 10000 poses, 'faces' or a file");
    return sim::random_poses(n, a.seed, a.hold_s, a.turn_s);
  }
  return read_pose_file(a.poses, a.hold_s, a.turn_s);
}

void check_ranges(const SimulateArgs& a) {
  auto bad = [](const char* option, const std::string& what) {
    throw io::FormatError(option, "", what);
  };
  if (!(a.rate_hz >= 1.0 && a.rate_hz <= 100000.0))
    bad("--rate", "expected 1 to 100000 Hz");
  if (!(a.hold_s > 0.0 && a.hold_s <= kMaxHoldS))
    bad("--hold", fmt::format("expected (0, {:g}] s", kMaxHoldS));
  if (!(a.turn_s > 0.0 && a.turn_s <= kMaxTurnS))
    bad("--turn", fmt::format("expected (0, {:g}] s", kMaxTurnS));
  if (!(a.noise_mg >= 0.0))
    bad("--noise-mg", "must be >= 0");
  if (!(a.jolt_probability >= 0.0 && a.jolt_probability <= 1.0))
    bad("--jolts", "a probability per hold, 0 to 1");
  if (a.range_g != 2 && a.range_g != 4 && a.range_g != 8 && a.range_g != 16)
    bad("--range", "expected 2, 4, 8 or 16");
  if (a.tempco != "none" && a.tempco != "datasheet")
    bad("--tempco", "expected none or datasheet");
  if (!(a.max_tilt_deg >= 0.0 && a.max_tilt_deg < 90.0))
    bad("--max-tilt", "expected 0 (none) or an angle below 90 degrees");
}

sim::TemperatureProfile temperature_profile(const SimulateArgs& a) {
  const auto shape = sim::temperature_shape_from_string(a.temp_profile);
  if (!shape)
    throw io::FormatError("--temp-profile", "", "expected constant, ramp or warm-up");
  sim::TemperatureProfile p{*shape, a.temp_start_c, a.temp_end_c, a.temp_tau_s, a.temp_ramp_s};
  if (*shape == sim::TemperatureShape::kConstant)
    p.end_c = p.start_c;
  try {
    p.validate("temperature");
  } catch (const Error& e) {
    throw io::FormatError("--temp-start/--temp-end/--temp-tau/--temp-ramp", "", e.what());
  }
  return p;
}

Calibration make_truth(const SimulateArgs& a, InputUnits units) {
  if (!a.truth_in.empty())
    return io::load_calibration(a.truth_in);
  if (a.perfect)
    return sim::correction_for_error(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), units,
                                     a.range_g, a.gravity_mps2);
  sim::Mpu6050Tolerance tolerance;
  tolerance.temperature = a.tempco == "datasheet";
  return sim::random_mpu6050_error(a.seed, units, a.range_g, a.gravity_mps2, tolerance);
}

int run_simulate(const SimulateArgs& a) {
  check_ranges(a);
  const InputUnits units = parse_units(a.units);
  sim::OperatorScript script;
  script.poses = make_poses(a);
  if (a.max_tilt_deg > 0.0) {
    // A carrier that tilts at most this far from lying level: it starts at rest (the solver's
    // --reachable-tilt takes the first hold as the resting up), and a pose beyond the limit is
    // held at the nearest reachable one.
    script.max_tilt_deg = a.max_tilt_deg;
    script.poses.insert(script.poses.begin(),
                        sim::Pose{Eigen::Vector3d::UnitZ(), a.hold_s, a.turn_s});
  }
  double total_s = 0.0;
  for (const sim::Pose& pose : script.poses)
    total_s += pose.hold_s + pose.turn_s;
  if (total_s * a.rate_hz > kMaxSimulatedSamples) {
    throw io::FormatError(
        "--poses/--hold/--turn/--rate", "",
        fmt::format("{:.3g} samples ({:.0f} s at {:g} Hz) exceed the limit of {:.0f} per run",
                    total_s * a.rate_hz, total_s, a.rate_hz, kMaxSimulatedSamples));
  }
  script.seed = a.seed;
  script.motion = a.hand_held ? sim::MotionOptions::hand_held() : sim::MotionOptions::table();
  if (a.tremor_mg > 0.0)
    script.motion.tremor_g = a.tremor_mg / 1000.0;
  if (a.wobble_deg > 0.0)
    script.motion.wobble_deg = a.wobble_deg;
  script.motion.jolt_probability = a.jolt_probability;
  script.motion.temperature = temperature_profile(a);

  Calibration truth = make_truth(a, units);
  truth.created_utc = io::utc_timestamp();
  truth.sensor.kind = "sim";
  truth.sensor.source = fmt::format("accelcal simulate --seed {}", a.seed);

  sim::SensorModelOptions model;
  model.noise_g = a.noise_mg / 1000.0;
  model.range_g = a.range_g;
  sim::SamplingOptions sampling;
  sampling.rate_hz = a.rate_hz;
  sampling.dt_jitter_s = a.dt_jitter_s;
  sampling.seed = a.seed ^ 0x5eedULL;
  sim::SimulatedAccelerometer acc(sim::Operator(script), sim::SensorModel(truth, model), sampling);

  if (!a.truth_out.empty())
    io::save_calibration(a.truth_out, truth);

  std::ofstream file;
  if (!a.output.empty()) {
    file.open(a.output, std::ios::binary | std::ios::trunc);
    if (!file)
      throw SystemError(a.output, "cannot create", errno);
  }
  std::ostream& out = a.output.empty() ? std::cout : file;
  io::SampleWriterOptions wopt;
  wopt.with_temperature = true;
  wopt.units = truth.input_units;
  wopt.comment = fmt::format("accelcal simulate --seed {}: {} poses, {} Hz, noise {} mg", a.seed,
                             script.poses.size(), a.rate_hz, a.noise_mg);
  io::SampleWriter writer(out, wopt);
  while (!acc.finished())
    writer.write(acc.next());
  writer.flush();
  if (!out)
    throw SystemError(a.output.empty() ? "<stdout>" : a.output, "cannot write", errno);
  if (acc.saturated_samples() > 0) {
    std::cerr << fmt::format("accelcal simulate: {} samples saturated (range +-{} g)\n",
                             acc.saturated_samples(), a.range_g);
  }
  return kExitOk;
}

const bool registered = register_command({
    "simulate",
    "Write a simulated calibration session (CSV) from a sensor with known errors",
    [](CLI::App& sub) -> std::function<int()> {
      auto a = std::make_shared<SimulateArgs>();
      sub.add_option("--seed", a->seed, "seed for the true error, poses, motion and noise");
      sub.add_option("--poses", a->poses,
                     "N random poses (default 12), 'faces', or a file of "
                     "'x y z [hold_s]' lines");
      sub.add_option("--hold", a->hold_s, "seconds held still per pose (default 3)");
      sub.add_option("--turn", a->turn_s, "seconds of each turn (default 1.5)");
      sub.add_option("--max-tilt", a->max_tilt_deg,
                     "a carrier that tilts at most this many degrees from lying level: it starts "
                     "lying level, a pose beyond is held at the limit (default 0: none)");
      sub.add_option("--rate", a->rate_hz, "sample rate, Hz (default 100)");
      sub.add_option("--noise-mg", a->noise_mg, "white noise per sample and axis, mg (3.5)");
      sub.add_option("--units", a->units, "g (default), mps2, counts or raw (offset-binary)");
      sub.add_option("--range", a->range_g, "full-scale range in g: 2, 4, 8, 16 (default 2)");
      sub.add_option("--gravity", a->gravity_mps2, "local gravity, m/s^2 (default 9.80665)");
      sub.add_option("--truth", a->truth_in, "simulate the error of this calibration file");
      sub.add_option("--truth-out", a->truth_out, "write the true calibration (JSON) here");
      sub.add_flag("--perfect", a->perfect, "a sensor without error (identity correction)");
      sub.add_option("--jolts", a->jolt_probability, "probability that a hold has a jolt (0)");
      sub.add_flag("--hand-held", a->hand_held, "tremor and wobble of a hand-held sensor");
      sub.add_option("--tremor-mg", a->tremor_mg, "hand tremor, mg rms");
      sub.add_option("--wobble-deg", a->wobble_deg, "slow wander of a hand-held pose, degrees");
      sub.add_option("--temp-profile", a->temp_profile,
                     "temperature over the session: constant, ramp or warm-up (default)");
      sub.add_option("--temp-start", a->temp_start_c, "temperature at the start, C (25)");
      sub.add_option("--temp-end", a->temp_end_c, "temperature it ends at, C (32)");
      sub.add_option("--temp-tau", a->temp_tau_s, "warm-up time constant, s (300)");
      sub.add_option("--temp-ramp", a->temp_ramp_s, "ramp duration, s (600)");
      sub.add_option("--tempco", a->tempco,
                     "temperature coefficients of the true error: none (default) or datasheet "
                     "(offset and scale drift drawn within the MPU6050 datasheet, reference "
                     "25 C; --truth-out writes them)");
      sub.add_option("--dt-jitter", a->dt_jitter_s, "time stamp jitter, s (0)");
      sub.add_option("-o,--output", a->output, "write the samples here instead of stdout");
      return [a] { return run_reporting_bad_input([&] { return run_simulate(*a); }); };
    },
});

}  // namespace
}  // namespace accelcal::tool
