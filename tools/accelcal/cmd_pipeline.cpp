#include "cmd_pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "command.hpp"
#include "io/format_error.hpp"

namespace accelcal::tool {

namespace {

// A hold counts as saturated on an axis when at least this share of its samples sit exactly at
// that axis' extreme over the whole file: real noise never repeats one value that often, a
// clamped reading always does.
constexpr double kSaturatedShare = 0.5;

// Magnitude-based guess for files that do not say their units.
InputUnits guess_units(const std::vector<Sample>& samples) {
  std::vector<double> norms;
  bool any_negative = false;
  const std::size_t step = std::max<std::size_t>(1, samples.size() / 2000);
  for (std::size_t i = 0; i < samples.size(); i += step) {
    norms.push_back(samples[i].v.norm());
    any_negative = any_negative || (samples[i].v.array() < 0.0).any();
  }
  std::nth_element(norms.begin(), norms.begin() + static_cast<long>(norms.size() / 2), norms.end());
  const double median = norms[norms.size() / 2];
  if (median > 0.5 && median < 2.0)
    return InputUnits::kG;
  if (median > 5.0 && median < 20.0)
    return InputUnits::kMps2;
  if (any_negative && median > 1000.0 && median < 40000.0)
    return InputUnits::kCounts;
  return InputUnits::kRaw;
}

void reject_constant_axes(const io::SampleFile& file) {
  Eigen::Vector3d lo = file.samples.front().v, hi = lo;
  for (const Sample& s : file.samples) {
    lo = lo.cwiseMin(s.v);
    hi = hi.cwiseMax(s.v);
  }
  const Eigen::Array3d span = hi - lo;
  if ((span == 0.0).all()) {
    throw io::FormatError(file.source, "",
                          fmt::format("constant data: all {} samples read {}; the sensor is not "
                                      "moving, or not connected",
                                      file.samples.size(), format_vector(lo)));
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (span[axis] == 0.0) {
      throw io::FormatError(file.source, "",
                            fmt::format("axis {} is constant: all {} samples read {}; a dead, "
                                        "stuck or saturated axis cannot be calibrated",
                                        "xyz"[axis], file.samples.size(), lo[axis]));
    }
  }
}

void reject_saturated_holds(const Input& input, const std::vector<Segment>& segments) {
  const auto& samples = input.file.samples;
  Eigen::Vector3d lo = samples.front().v, hi = lo;
  for (const Sample& s : samples) {
    lo = lo.cwiseMin(s.v);
    hi = hi.cwiseMax(s.v);
  }
  for (const Segment& seg : segments) {
    const std::size_t first = static_cast<std::size_t>(seg.first_index);
    const std::size_t last = std::min(samples.size(), first + seg.count);
    for (int axis = 0; axis < 3; ++axis) {
      for (const double extreme : {lo[axis], hi[axis]}) {
        const auto at_extreme = std::count_if(
            samples.begin() + static_cast<long>(first), samples.begin() + static_cast<long>(last),
            [&](const Sample& s) { return s.v[axis] == extreme; });
        if (static_cast<double>(at_extreme) >= kSaturatedShare * static_cast<double>(seg.count)) {
          throw io::FormatError(
              input.file.source, input.file.lines[first], 0,
              fmt::format("axis {} saturates: {} of the {} samples of the hold from line {} to {} "
                          "(t {:.2f} to {:.2f} s) sit at {}; use a larger range or leave that "
                          "pose out",
                          "xyz"[axis], at_extreme, seg.count, input.file.lines[first],
                          input.file.lines[last - 1], seg.start_t_s, seg.end_t_s, extreme));
        }
      }
    }
  }
}

}  // namespace

int run_reporting_bad_input(const std::function<int()>& action) {
  try {
    return action();
  } catch (const io::FormatError& e) {
    std::cerr << "accelcal: " << e.what() << '\n';
    return kExitBadInput;
  }
}

InputUnits parse_units(const std::string& name) {
  const auto units = input_units_from_string(name);
  if (!units)
    throw io::FormatError("--units", "", "unknown units '" + name + "' (g, mps2, counts or raw)");
  return *units;
}

Input read_input(const std::string& path, const std::string& units_name) {
  Input in;
  in.file = io::read_samples(path);
  if (!units_name.empty()) {
    in.units = parse_units(units_name);
    in.units_origin = "--units";
  } else if (in.file.units) {
    in.units = *in.file.units;
    in.units_origin = "the file's '# units:' comment";
  } else {
    in.units = guess_units(in.file.samples);
    in.units_origin = "guessed from the magnitudes; say --units to be sure";
  }
  reject_constant_axes(in.file);
  return in;
}

std::vector<Eigen::Vector3d> read_gyro(const Input& input, const std::string& gyro_path) {
  const io::SampleFile& acc = input.file;
  if (gyro_path.empty())
    return acc.gyro;
  if (!acc.gyro.empty()) {
    throw io::FormatError("--gyro", "", acc.source + " has gyro columns already; give them once");
  }
  const io::SampleFile g = io::read_samples(gyro_path);
  if (!g.gyro.empty() || g.has_temperature) {
    throw io::FormatError(g.source, g.lines.front(), 0,
                          "expected 4 columns (t, gx, gy, gz) in a gyro file");
  }
  if (g.samples.size() != acc.samples.size()) {
    throw io::FormatError(g.source, "",
                          fmt::format("{} rate samples for {} accelerometer samples in {}: the "
                                      "two files must share their time stamps row by row",
                                      g.samples.size(), acc.samples.size(), acc.source));
  }
  std::vector<Eigen::Vector3d> rates;
  rates.reserve(g.samples.size());
  for (std::size_t i = 0; i < g.samples.size(); ++i) {
    const double ta = acc.samples[i].t_s, tg = g.samples[i].t_s;
    if (std::abs(ta - tg) > 1e-9 * std::max(1.0, std::abs(ta))) {
      throw io::FormatError(g.source, g.lines[i], 1,
                            fmt::format("time {} s differs from the accelerometer's {} s ({} "
                                        "line {})",
                                        tg, ta, acc.source, acc.lines[i]));
    }
    rates.push_back(g.samples[i].v);
  }
  return rates;
}

GyroUnits gyro_units_for(const std::vector<Eigen::Vector3d>& rates, const std::string& name,
                         std::string& origin) {
  if (!name.empty()) {
    const auto units = gyro_units_from_string(name);
    if (!units) {
      throw io::FormatError("--gyro-units", "",
                            "unknown units '" + name + "' (rad/s, deg/s, counts or raw)");
    }
    origin = "--gyro-units";
    return *units;
  }
  origin = "guessed from the magnitudes; say --gyro-units to be sure";
  std::vector<double> mags;
  bool any_negative = false;
  const std::size_t step = std::max<std::size_t>(1, rates.size() / 2000);
  for (std::size_t i = 0; i < rates.size(); i += step) {
    mags.push_back(rates[i].cwiseAbs().maxCoeff());
    any_negative = any_negative || (rates[i].array() < 0.0).any();
  }
  std::nth_element(mags.begin(), mags.begin() + static_cast<long>(mags.size() / 2), mags.end());
  const double median = mags[mags.size() / 2];
  // At rest or turning by hand: under ~10 rad/s, under ~600 deg/s; offset-binary counts sit
  // near 32768 and are never negative.
  if (!any_negative && median > 1000.0)
    return GyroUnits::kRaw;
  if (median > 50.0)
    return GyroUnits::kCounts;
  return median > 1.0 ? GyroUnits::kDegPerS : GyroUnits::kRadPerS;
}

Detection detect(const Input& input, const DetectionOptions& options) {
  calib::OrientationSetOptions set_options;
  set_options.max_angle_deg = options.max_angle_deg;
  set_options.centre_mode =
      input.units == InputUnits::kRaw ? calib::CentreMode::kAuto : calib::CentreMode::kZero;
  Detection d{{}, {}, calib::OrientationSet(set_options), 0, {}, 0.0};
  calib::OrientationSetOptions count_options = set_options;
  count_options.max_angle_deg = options.distinct_angle_deg;
  calib::OrientationSet counting(count_options);
  calib::StaticDetector detector(options.detector);
  for (const Sample& s : input.file.samples) {
    if (auto seg = detector.push(s))
      d.segments.push_back(*seg);
  }
  if (auto seg = detector.flush())
    d.segments.push_back(*seg);
  d.counters = detector.counters();
  d.noise_rms = detector.noise_rms();
  reject_saturated_holds(input, d.segments);
  for (const Segment& seg : d.segments) {
    d.set.add(seg);
    counting.add(seg);
  }
  d.distinct = counting.size();
  // Map each segment to the orientation whose direction is nearest (re-clustering may have
  // renumbered them since the segment was added).
  const auto centre = d.set.centre().value_or(Eigen::Vector3d::Zero());
  for (const Segment& seg : d.segments) {
    const Eigen::Vector3d dir = (seg.mean - centre).normalized();
    std::size_t best = 0;
    double best_dot = -2.0;
    for (std::size_t i = 0; i < d.set.size(); ++i) {
      const double dot = dir.dot(d.set.direction(i));
      if (dot > best_dot) {
        best_dot = dot;
        best = i;
      }
    }
    d.orientation_of_segment.push_back(best);
  }
  return d;
}

std::string format_direction(const Eigen::Vector3d& v) {
  return fmt::format("({:+.3f}, {:+.3f}, {:+.3f})", v.x(), v.y(), v.z());
}

std::string format_vector(const Eigen::Vector3d& v, int precision) {
  return fmt::format("({:.{}g}, {:.{}g}, {:.{}g})", v.x(), precision, v.y(), precision, v.z(),
                     precision);
}

}  // namespace accelcal::tool
