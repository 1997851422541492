#include "protocol/sample_time.hpp"

#include <time.h>

namespace accelcal::protocol {

double wall_time_s(std::int64_t t_mono_ns) {
  timespec real{}, mono{};
  ::clock_gettime(CLOCK_REALTIME, &real);
  ::clock_gettime(CLOCK_MONOTONIC, &mono);
  const std::int64_t offset_ns =
      (static_cast<std::int64_t>(real.tv_sec) - mono.tv_sec) * 1'000'000'000 +
      (real.tv_nsec - mono.tv_nsec);
  return static_cast<double>(t_mono_ns + offset_ns) * 1e-9;
}

}  // namespace accelcal::protocol
