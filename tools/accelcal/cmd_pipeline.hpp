// What the `accelcal` subcommands share (not a subcommand itself): reading a sample file with
// its units, running the static detector and the orientation set over it, the bad-input checks
// (constant data, a saturated axis) and the mapping of errors to exit codes.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/gyro_calibration.hpp"
#include "accelcal/segment.hpp"
#include "calib/orientation_set.hpp"
#include "calib/static_detector.hpp"
#include "io/sample_reader.hpp"

namespace accelcal::tool {

// Runs `action`; bad input (io::FormatError, or a CLI value out of range) prints
// "accelcal: <message>" and gives kExitBadInput. Other errors propagate to main (exit 1).
int run_reporting_bad_input(const std::function<int()>& action);

struct Input {
  io::SampleFile file;
  InputUnits units = InputUnits::kG;
  std::string units_origin;  // "--units", "the file's '# units:' comment", "guessed from the data"
};

// Reads FILE (or "-"), settles the units (an explicit --units name wins over the file's
// comment, which wins over a guess from the magnitudes) and rejects constant data or a dead
// (constant) axis with io::FormatError.
Input read_input(const std::string& path, const std::string& units_name);

// Parses a --units value; throws io::FormatError naming the option.
InputUnits parse_units(const std::string& name);

// The gyro's rates for `input`'s samples: its own columns (t ax ay az gx gy gz), or `gyro_path`
// (t gx gy gz, the same time stamps row by row, as IMU-TK's xsens_gyro.mat). Empty when there is
// neither. Throws io::FormatError for a file whose rows or times do not match (naming the line),
// or gyro columns given twice.
std::vector<Eigen::Vector3d> read_gyro(const Input& input, const std::string& gyro_path);

// The gyro's units: `name` (--gyro-units) when given, else a guess from the magnitudes;
// `origin` says which. Throws io::FormatError for an unknown name.
GyroUnits gyro_units_for(const std::vector<Eigen::Vector3d>& rates, const std::string& name,
                         std::string& origin);

struct DetectionOptions {
  calib::DetectorOptions detector;
  // Holds closer than this are merged into one orientation for the solver. Small on purpose:
  // the mean of two holds theta apart is shorter than g by 1 - cos(theta/2) (3 mg at 9 deg),
  // which biases the fit; revisits are just more equations for the solver.
  double max_angle_deg = 1.0;
  // Angle for counting "distinct" orientations in reports (as an operator would count them).
  double distinct_angle_deg = 10.0;
};

struct Detection {
  std::vector<Segment> segments;
  std::vector<std::size_t> orientation_of_segment;  // index into set.orientations()
  calib::OrientationSet set;
  std::size_t distinct = 0;  // orientations at distinct_angle_deg
  calib::DetectorCounters counters;
  double noise_rms = 0.0;  // per axis, input units
};

// Runs the detector over every sample and groups the segments into orientations (centred on
// zero, or estimated from the data for raw units). Throws io::FormatError when a hold has an
// axis stuck at the extreme of its range (saturation).
Detection detect(const Input& input, const DetectionOptions& options = {});

// "(+0.577, -0.577, +0.577)"
std::string format_direction(const Eigen::Vector3d& v);
// "(33124.2, 33275.2, 32364.4)" with `precision` significant digits.
std::string format_vector(const Eigen::Vector3d& v, int precision = 6);

}  // namespace accelcal::tool
