#include "protocol/binary_sample.hpp"

#include <cmath>
#include <cstring>

namespace accelcal::protocol {

namespace {

std::array<float, 3> to_floats(const Vector3& v) {
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

Vector3 to_vector(const std::array<float, 3>& v) {
  return {v[0], v[1], v[2]};
}

}  // namespace

std::size_t binary_record_size(std::span<const char, 4> magic) {
  if (std::memcmp(magic.data(), kBinarySampleMagic.data(), 4) == 0)
    return sizeof(BinarySample);
  if (std::memcmp(magic.data(), kBinarySampleMagicV1.data(), 4) == 0)
    return kBinarySampleV1Size;
  return 0;
}

BinarySample to_binary(const Sample& sample, const Vector3& raw_g, const Vector3& gyro_raw_rad_s) {
  BinarySample record;
  record.flags = (sample.calibrated ? kBinaryFlagCalibrated : 0u) |
                 (sample.temp_c && std::isfinite(*sample.temp_c) ? kBinaryFlagHasTemp : 0u) |
                 (sample.gyro_rad_s ? kBinaryFlagHasGyro : 0u);
  record.seq = sample.seq;
  record.t_mono_ns = sample.t_mono_ns;
  record.acc_mps2 = to_floats(sample.acc_mps2);
  record.raw_g = to_floats(raw_g);
  record.temp_c = (record.flags & kBinaryFlagHasTemp) ? static_cast<float>(*sample.temp_c) : 0.0f;
  if (sample.gyro_rad_s) {
    record.gyro_rad_s = to_floats(*sample.gyro_rad_s);
    record.gyro_raw_rad_s = to_floats(gyro_raw_rad_s);
  }
  return record;
}

std::array<std::byte, kBinarySampleV1Size> to_binary_v1(const BinarySample& record) {
  BinarySample v1 = record;
  v1.magic = kBinarySampleMagicV1;
  v1.flags &= ~kBinaryFlagHasGyro;
  std::array<std::byte, kBinarySampleV1Size> bytes;
  std::memcpy(bytes.data(), &v1, bytes.size());
  return bytes;
}

std::optional<Sample> from_binary(std::span<const std::byte> bytes) {
  if (bytes.size() < 4)
    return std::nullopt;
  std::array<char, 4> magic;
  std::memcpy(magic.data(), bytes.data(), magic.size());
  const std::size_t size = binary_record_size(magic);
  if (size == 0 || bytes.size() < size)
    return std::nullopt;
  BinarySample record;  // an ACS1 record fills the first 56 bytes; the gyro flag is then clear
  std::memcpy(&record, bytes.data(), size);
  if (size < sizeof record)
    record.flags &= ~kBinaryFlagHasGyro;
  Sample sample;
  sample.seq = record.seq;
  sample.t_mono_ns = record.t_mono_ns;
  sample.calibrated = (record.flags & kBinaryFlagCalibrated) != 0;
  sample.acc_mps2 = to_vector(record.acc_mps2);
  sample.raw_g = to_vector(record.raw_g);
  if (record.flags & kBinaryFlagHasTemp)
    sample.temp_c = record.temp_c;
  if (record.flags & kBinaryFlagHasGyro) {
    sample.gyro_rad_s = to_vector(record.gyro_rad_s);
    sample.gyro_raw_rad_s = to_vector(record.gyro_raw_rad_s);
  }
  return sample;
}

}  // namespace accelcal::protocol
