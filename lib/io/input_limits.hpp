// The largest input of each kind accelcal reads (docs/security.md lists them). A file beyond
// its limit, or a special file (directory, device, FIFO, socket) where a file is expected, is
// refused before it is read: /dev/zero as a sample file or a symlink to it as the stored
// calibration would otherwise grow memory until the machine runs out.
#pragma once

#include <cstddef>

namespace accelcal::io {

// Sample text files and standard input: ~1.9 h of 1 kHz samples at ~40 bytes a line.
inline constexpr std::size_t kMaxSampleFileBytes = std::size_t{256} << 20;
// A calibration file is ~2 KiB; its optional report sections stay far below this.
inline constexpr std::size_t kMaxCalibrationFileBytes = std::size_t{1} << 20;
// The daemon's kept holds (hold_store.hpp): at most 192 holds of ~220 bytes.
inline constexpr std::size_t kMaxHoldFileBytes = std::size_t{1} << 20;
// accelcald.toml, the MQTT bridge's configuration.
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t{1} << 20;
// `accelcal simulate --poses` scripts (one pose a line).
inline constexpr std::size_t kMaxPoseScriptBytes = std::size_t{1} << 20;

}  // namespace accelcal::io
