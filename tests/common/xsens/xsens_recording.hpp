// The real multi-position recording IMU-TK publishes as its test data (../shared/data/xsens,
// README there): its files' columns, its authors' gravity, and the holds our detector finds, in
// one place for every test and benchmark that uses it. Absent in a user's clone: callers skip.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "accelcal/orientation.hpp"
#include "accelcal/sample.hpp"
#include "accelcal/segment.hpp"
#include "calib/static_detector.hpp"

namespace accelcal::test {

inline constexpr double kXsensGravity = 9.81744;  // its authors' local gravity, m/s^2

inline std::filesystem::path xsens_dir() {
  return std::filesystem::path(ACCELCAL_SHARED_DATA_DIR) / "xsens";
}

inline bool xsens_present() {
  return std::filesystem::exists(xsens_dir() / "xsens_acc.mat");
}

// One of its four-column files (t x y z, raw counts): xsens_acc.mat or xsens_gyro.mat. Empty
// when absent. A test loader on purpose: the product's reader (lib/io) is tested on its own.
inline std::vector<Sample> load_xsens_columns(const std::string& name) {
  std::vector<Sample> samples;
  std::ifstream in(xsens_dir() / name);
  Sample s;
  while (in >> s.t_s >> s.v.x() >> s.v.y() >> s.v.z())
    samples.push_back(s);
  return samples;
}

// The holds the default StaticDetector finds in `samples`, in order.
inline std::vector<Segment> detect_holds(const std::vector<Sample>& samples) {
  calib::StaticDetector detector;
  std::vector<Segment> holds;
  for (const auto& s : samples) {
    if (auto seg = detector.push(s))
      holds.push_back(*seg);
  }
  if (auto seg = detector.flush())
    holds.push_back(*seg);
  return holds;
}

// Every hold its own residual, as `accelcal solve` keeps them from this recording: merging
// revisits whose directions differ by a degree or two would put the merged mean inside the
// sphere (cos 1 deg = 1 - 150e-6, 0.15 mg).
inline std::vector<Orientation> one_orientation_per_hold(const std::vector<Segment>& holds) {
  std::vector<Orientation> out;
  for (const auto& h : holds) {
    Orientation o;
    o.mean = h.mean;
    o.variance = h.variance;
    o.samples = h.count;
    o.segments = 1;
    out.push_back(o);
  }
  return out;
}

}  // namespace accelcal::test
