#include "sample_batcher.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>

namespace accelcal::mqtt {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

void append_vector(std::string& out, const protocol::Vector3& v) {
  fmt::format_to(std::back_inserter(out), "[{:.6f},{:.6f},{:.6f}]", v[0], v[1], v[2]);
}

// "gyro_mean": the corrected rate's mean over the samples that carried one (rad/s).
void append_gyro_mean(std::string& out, const protocol::Vector3& sum, std::size_t count) {
  if (count == 0)
    return;
  const double n = static_cast<double>(count);
  out += ",\"gyro_mean\":";
  append_vector(out, {sum[0] / n, sum[1] / n, sum[2] / n});
}

void append_tilt(std::string& out, const protocol::Vector3& acc) {
  const Tilt t = tilt_of(acc);
  fmt::format_to(std::back_inserter(out),
                 ",\"tilt_deg\":{:.3f},\"roll_deg\":{:.3f},\"pitch_deg\":{:.3f}", t.tilt_deg,
                 t.roll_deg, t.pitch_deg);
}

}  // namespace

Tilt tilt_of(const protocol::Vector3& a) {
  const double norm = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  Tilt t;
  if (norm <= 0.0)
    return t;
  t.tilt_deg = std::acos(std::clamp(a[2] / norm, -1.0, 1.0)) * kDegPerRad;
  t.roll_deg = std::atan2(a[1], a[2]) * kDegPerRad;
  t.pitch_deg = std::atan2(-a[0], std::hypot(a[1], a[2])) * kDegPerRad;
  return t;
}

SampleBatcher::SampleBatcher(BatchMode mode, std::size_t max_batch)
    : mode_(mode), max_batch_(std::max<std::size_t>(1, max_batch)) {
  if (mode_ == BatchMode::kBatch)
    batch_.reserve(max_batch_);
}

std::optional<BatchMessage> SampleBatcher::add(const protocol::Sample& sample) {
  if (count_ == 0) {
    first_ = sample;
    min_ = max_ = sample.acc_mps2;
    sum_ = {};
    calibrated_ = true;
  }
  ++count_;
  last_ = sample;
  calibrated_ = calibrated_ && sample.calibrated;
  if (sample.gyro_rad_s) {
    for (int i = 0; i < 3; ++i)
      gyro_sum_[i] += (*sample.gyro_rad_s)[i];
    ++gyro_count_;
  }
  if (mode_ == BatchMode::kBatch) {
    batch_.push_back(sample);
    for (int i = 0; i < 3; ++i)
      sum_[i] += sample.acc_mps2[i];
    if (batch_.size() >= max_batch_)
      return make_batch();
    return std::nullopt;
  }
  for (int i = 0; i < 3; ++i) {
    sum_[i] += sample.acc_mps2[i];
    min_[i] = std::min(min_[i], sample.acc_mps2[i]);
    max_[i] = std::max(max_[i], sample.acc_mps2[i]);
  }
  return std::nullopt;
}

std::optional<BatchMessage> SampleBatcher::flush() {
  if (count_ == 0)
    return std::nullopt;
  return mode_ == BatchMode::kBatch ? make_batch() : make_mean();
}

BatchMessage SampleBatcher::make_batch() {
  BatchMessage m;
  m.samples = batch_.size();
  std::string& out = m.payload;
  out.reserve(96 + batch_.size() * 64);
  const double n = static_cast<double>(count_);
  const protocol::Vector3 mean{sum_[0] / n, sum_[1] / n, sum_[2] / n};
  fmt::format_to(std::back_inserter(out),
                 "{{\"first_seq\":{},\"count\":{},\"time\":{:.6f},\"calibrated\":{},\"mean\":",
                 first_.seq, batch_.size(), first_.time_unix_s, calibrated_);
  append_vector(out, mean);
  append_tilt(out, mean);
  append_gyro_mean(out, gyro_sum_, gyro_count_);
  out += ",\"samples\":[";
  for (std::size_t i = 0; i < batch_.size(); ++i) {
    const auto& s = batch_[i];
    fmt::format_to(std::back_inserter(out), "{}[{},{}.{:09d},{:.6f},{:.6f},{:.6f}",
                   i == 0 ? "" : ",", s.seq, s.t_mono_ns / 1000000000, s.t_mono_ns % 1000000000,
                   s.acc_mps2[0], s.acc_mps2[1], s.acc_mps2[2]);
    if (s.gyro_rad_s)  // the gyro on: three more columns, rad/s
      fmt::format_to(std::back_inserter(out), ",{:.6f},{:.6f},{:.6f}", (*s.gyro_rad_s)[0],
                     (*s.gyro_rad_s)[1], (*s.gyro_rad_s)[2]);
    out += ']';
  }
  out += "]}";
  reset();
  return m;
}

BatchMessage SampleBatcher::make_mean() {
  BatchMessage m;
  m.samples = count_;
  const double n = static_cast<double>(count_);
  const protocol::Vector3 mean{sum_[0] / n, sum_[1] / n, sum_[2] / n};
  std::string& out = m.payload;
  fmt::format_to(std::back_inserter(out),
                 "{{\"first_seq\":{},\"last_seq\":{},\"count\":{},\"time\":{:.6f},"
                 "\"calibrated\":{},\"mean\":",
                 first_.seq, last_.seq, count_, first_.time_unix_s, calibrated_);
  append_vector(out, mean);
  out += ",\"min\":";
  append_vector(out, min_);
  out += ",\"max\":";
  append_vector(out, max_);
  append_tilt(out, mean);
  append_gyro_mean(out, gyro_sum_, gyro_count_);
  out += "}";
  reset();
  return m;
}

void SampleBatcher::reset() {
  count_ = 0;
  batch_.clear();
  sum_ = {};
  gyro_sum_ = {};
  gyro_count_ = 0;
}

}  // namespace accelcal::mqtt
