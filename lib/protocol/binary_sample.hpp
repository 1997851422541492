// The compact binary sample records for high-rate clients. Every other object stays a JSON line;
// a reader tells them apart by the first byte: '{' starts JSON, 'A' starts a record, whose magic
// says its version. Fields are little-endian (all supported targets are).
// - "ACS2" (80 bytes, protocol 1.6; ?WATCH={"binary":2}): the sample with the gyroscope's rates.
// - "ACS1" (56 bytes; ?WATCH={"binary":true}): the accelerometer only, kept for clients written
//   before 1.6. It is byte for byte the first 56 bytes of an ACS2 record (but for the magic and
//   the gyro flag), so a writer makes one from the other without converting a field.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "protocol/messages.hpp"

namespace accelcal::protocol {

inline constexpr std::array<char, 4> kBinarySampleMagic{'A', 'C', 'S', '2'};
inline constexpr std::array<char, 4> kBinarySampleMagicV1{'A', 'C', 'S', '1'};

// Flags in BinarySample::flags.
inline constexpr std::uint32_t kBinaryFlagCalibrated = 1u << 0;
inline constexpr std::uint32_t kBinaryFlagHasTemp = 1u << 1;
inline constexpr std::uint32_t kBinaryFlagHasGyro = 1u << 2;  // ACS2 only: gyro fields valid

// ACS2, the current record.
struct BinarySample {
  std::array<char, 4> magic = kBinarySampleMagic;  // offset 0
  std::uint32_t flags = 0;                         // 4
  std::uint64_t seq = 0;                           // 8
  std::int64_t t_mono_ns = 0;                      // 16
  std::array<float, 3> acc_mps2{};                 // 24
  std::array<float, 3> raw_g{};                    // 36
  float temp_c = 0.0f;                             // 48
  std::uint32_t reserved = 0;                      // 52
  std::array<float, 3> gyro_rad_s{};               // 56: corrected rate
  std::array<float, 3> gyro_raw_rad_s{};           // 68: the driver's, at the nominal scale
};
static_assert(sizeof(BinarySample) == 80, "documented layout in docs/protocol.md");
static_assert(offsetof(BinarySample, acc_mps2) == 24 && offsetof(BinarySample, temp_c) == 48 &&
              offsetof(BinarySample, gyro_rad_s) == 56 &&
              offsetof(BinarySample, gyro_raw_rad_s) == 68);

// ACS1: the first 56 bytes of the layout above.
inline constexpr std::size_t kBinarySampleV1Size = offsetof(BinarySample, gyro_rad_s);

// Bytes of the record that starts with `magic`; 0 if it is not a record's magic.
std::size_t binary_record_size(std::span<const char, 4> magic);

// The ACS2 record of `sample`; `raw_g` and `gyro_raw_rad_s` are what the record carries as the
// driver's readings (a SAMPLE's optional raw fields are absent unless WATCH raw).
BinarySample to_binary(const Sample& sample, const Vector3& raw_g, const Vector3& gyro_raw_rad_s);

// The ACS1 record of the same sample: the first kBinarySampleV1Size bytes of `record`, with
// the ACS1 magic and without the gyro flag.
std::array<std::byte, kBinarySampleV1Size> to_binary_v1(const BinarySample& record);

// Decodes an ACS2 or ACS1 record from the front of `bytes` (at least binary_record_size of its
// magic); nullopt if the magic is neither or `bytes` is too short.
std::optional<Sample> from_binary(std::span<const std::byte> bytes);

}  // namespace accelcal::protocol
