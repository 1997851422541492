#include "protocol/binary_sample.hpp"

#include <cmath>
#include <cstring>

namespace accelcal::protocol {

BinarySample to_binary(const Sample& sample, const Vector3& raw_g) {
  BinarySample record;
  record.flags = (sample.calibrated ? kBinaryFlagCalibrated : 0u) |
                 (sample.temp_c && std::isfinite(*sample.temp_c) ? kBinaryFlagHasTemp : 0u);
  record.seq = sample.seq;
  record.t_mono_ns = sample.t_mono_ns;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    record.acc_mps2[axis] = static_cast<float>(sample.acc_mps2[axis]);
    record.raw_g[axis] = static_cast<float>(raw_g[axis]);
  }
  record.temp_c = (record.flags & kBinaryFlagHasTemp) ? static_cast<float>(*sample.temp_c) : 0.0f;
  return record;
}

std::optional<Sample> from_binary(std::span<const std::byte> bytes) {
  BinarySample record;
  if (bytes.size() < sizeof record)
    return std::nullopt;
  std::memcpy(&record, bytes.data(), sizeof record);
  if (record.magic != kBinarySampleMagic)
    return std::nullopt;
  Sample sample;
  sample.seq = record.seq;
  sample.t_mono_ns = record.t_mono_ns;
  sample.calibrated = (record.flags & kBinaryFlagCalibrated) != 0;
  Vector3 raw{};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    sample.acc_mps2[axis] = record.acc_mps2[axis];
    raw[axis] = record.raw_g[axis];
  }
  sample.raw_g = raw;
  if (record.flags & kBinaryFlagHasTemp)
    sample.temp_c = record.temp_c;
  return sample;
}

}  // namespace accelcal::protocol
