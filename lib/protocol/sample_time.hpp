// SAMPLE's wall-clock `time` from its CLOCK_MONOTONIC acquisition time, as the daemon writes
// it; a binary record carries only the monotonic time, and a reader on the same host gets the
// same wall time back with this (docs/protocol.md, the binary sample stream).
#pragma once

#include <cstdint>

namespace accelcal::protocol {

// CLOCK_REALTIME at the CLOCK_MONOTONIC instant `t_mono_ns`, in s since 1970.
double wall_time_s(std::int64_t t_mono_ns);

}  // namespace accelcal::protocol
