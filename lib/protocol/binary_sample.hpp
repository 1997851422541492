// The compact binary sample record for high-rate clients (?WATCH={"binary":true}). Every other
// object stays a JSON line; a reader tells them apart by the first byte: '{' starts JSON, 'A'
// starts a record (the magic "ACS1"). Fields are little-endian (all supported targets are).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "protocol/messages.hpp"

namespace accelcal::protocol {

inline constexpr std::array<char, 4> kBinarySampleMagic{'A', 'C', 'S', '1'};

// Flags in BinarySample::flags.
inline constexpr std::uint32_t kBinaryFlagCalibrated = 1u << 0;
inline constexpr std::uint32_t kBinaryFlagHasTemp = 1u << 1;

struct BinarySample {
  std::array<char, 4> magic = kBinarySampleMagic;  // offset 0
  std::uint32_t flags = 0;                         // 4
  std::uint64_t seq = 0;                           // 8
  std::int64_t t_mono_ns = 0;                      // 16
  std::array<float, 3> acc_mps2{};                 // 24
  std::array<float, 3> raw_g{};                    // 36
  float temp_c = 0.0f;                             // 48
  std::uint32_t reserved = 0;                      // 52
};
static_assert(sizeof(BinarySample) == 56, "documented layout in docs/protocol.md");
static_assert(offsetof(BinarySample, acc_mps2) == 24 && offsetof(BinarySample, temp_c) == 48);

BinarySample to_binary(const Sample& sample, const Vector3& raw_g);

// Decodes a record from `bytes` (at least sizeof(BinarySample)); nullopt if the magic is wrong.
std::optional<Sample> from_binary(std::span<const std::byte> bytes);

}  // namespace accelcal::protocol
