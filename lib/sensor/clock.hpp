// Time sources for the sensor room. Everything runs on CLOCK_MONOTONIC nanoseconds; tests and
// benchmarks swap in a VirtualClock so a simulated second costs microseconds and runs the same
// on every machine.
#pragma once

#include <cstdint>
#include <ctime>
#include <functional>

namespace accelcal::sensor {

using ClockSource = std::function<std::int64_t()>;  // nanoseconds, monotonic

inline std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// A clock that only moves when told to. Not copyable: source() captures its address.
class VirtualClock {
 public:
  explicit VirtualClock(std::int64_t start_ns = 0) : now_ns_(start_ns) {}
  VirtualClock(const VirtualClock&) = delete;
  VirtualClock& operator=(const VirtualClock&) = delete;

  std::int64_t now_ns() const { return now_ns_; }
  void set(std::int64_t t_ns) { now_ns_ = t_ns; }
  void advance(std::int64_t dt_ns) { now_ns_ += dt_ns; }
  ClockSource source() {
    return [this] { return now_ns_; };
  }

 private:
  std::int64_t now_ns_;
};

}  // namespace accelcal::sensor
