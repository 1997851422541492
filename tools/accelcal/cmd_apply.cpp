// accelcal apply: a recording corrected with a calibration, as CSV in m/s^2 (and the gyro's
// rates in rad/s, when both the recording and the calibration have a gyro).
#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <memory>

#include "calib/corrector.hpp"
#include "cmd_pipeline.hpp"
#include "command.hpp"
#include "io/calibration_file.hpp"
#include "io/format_error.hpp"
#include "io/gyro_calibration_json.hpp"
#include "io/sample_reader.hpp"
#include "io/sample_writer.hpp"

namespace accelcal::tool {
namespace {

struct ApplyArgs {
  std::string calibration;
  std::string input;
  std::string output;
  std::string gyro_file;
};

int run_apply(const ApplyArgs& a) {
  const Calibration cal = io::load_calibration(a.calibration);
  io::SampleFile file = io::read_samples(a.input);
  if (file.units && *file.units != cal.input_units) {
    throw io::FormatError(
        file.source, "",
        fmt::format("the samples are in {} but {} corrects readings in {}", to_string(*file.units),
                    a.calibration, to_string(cal.input_units)));
  }
  const calib::Corrector corrector(cal);
  const auto gyro = io::load_gyro_calibration(a.calibration);
  Input in{std::move(file), cal.input_units, ""};
  const std::vector<Eigen::Vector3d> rates = read_gyro(in, a.gyro_file);
  if (!rates.empty() && !gyro) {
    throw io::FormatError(a.calibration, "gyro",
                          "the samples have gyro rates but the calibration has no gyro object "
                          "(solve it with the gyro)");
  }
  if (cal.temperature && !in.file.has_temperature) {
    std::cerr << fmt::format(
        "accelcal apply: warning: {} has no temperature column; every line is corrected at the "
        "calibration's reference temperature, {:.1f} C\n",
        in.file.source, cal.temperature->reference_c);
  }
  std::ofstream out_file;
  if (!a.output.empty()) {
    out_file.open(a.output, std::ios::binary | std::ios::trunc);
    if (!out_file)
      throw SystemError(a.output, "cannot create", errno);
  }
  std::ostream& out = a.output.empty() ? std::cout : out_file;
  io::SampleWriterOptions wopt;
  wopt.with_temperature = in.file.has_temperature;
  wopt.with_gyro = !rates.empty();
  wopt.units = InputUnits::kMps2;
  wopt.comment = "corrected with " + a.calibration + " (a = M (p - b), m/s^2" +
                 (rates.empty() ? ")" : "; w = Mg (r - bg), rad/s)");
  io::SampleWriter writer(out, wopt);
  // Every number written is finite: a reading whose correction overflows (1e300 in a file) is
  // left out and counted, and the run then ends as bad input naming the first such line.
  std::size_t refused = 0;
  std::size_t first_refused_line = 0;
  for (std::size_t i = 0; i < in.file.samples.size(); ++i) {
    Sample& s = in.file.samples[i];
    s.v = corrector.apply(s.v, s.temp_c);
    const Eigen::Vector3d w = rates.empty() ? Eigen::Vector3d::Zero() : gyro->apply(rates[i]);
    if (!s.v.allFinite() || !w.allFinite()) {
      if (refused++ == 0)
        first_refused_line = i < in.file.lines.size() ? in.file.lines[i] : 0;
      continue;
    }
    if (rates.empty())
      writer.write(s);
    else
      writer.write(s, w);
  }
  writer.flush();
  if (!out)
    throw SystemError(a.output.empty() ? "<stdout>" : a.output, "cannot write", errno);
  if (refused > 0) {
    throw io::FormatError(in.file.source, first_refused_line, 0,
                          fmt::format("{} of {} samples left out: their corrected values are not "
                                      "finite (a reading far outside the sensor's range)",
                                      refused, in.file.samples.size()));
  }
  return kExitOk;
}

const bool registered = register_command({
    "apply",
    "Correct a recording with a calibration: CSV in m/s^2 on stdout",
    [](CLI::App& sub) -> std::function<int()> {
      auto a = std::make_shared<ApplyArgs>();
      sub.add_option("-c,--calibration", a->calibration, "calibration JSON")->required();
      sub.add_option("FILE", a->input, "samples, or - for stdin")->required();
      sub.add_option("-o,--output", a->output, "write here instead of stdout");
      sub.add_option("--gyro", a->gyro_file,
                     "the gyro's rates (t gx gy gz, FILE's time stamps) to correct as well");
      return [a] { return run_reporting_bad_input([&] { return run_apply(*a); }); };
    },
});

}  // namespace
}  // namespace accelcal::tool
