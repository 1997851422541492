// Shared by the sensor tests: a virtual-clock loop that steps the driver exactly as the daemon's
// event loop would (call poll() at next_poll_ns()), and physics with a little deterministic
// noise so the driver's stuck-data check sees a live sensor.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "sensor/clock.hpp"
#include "sensor/mpu6050.hpp"
#include "sensor/sim_chip.hpp"

namespace accelcal::sensor::testing {

inline constexpr std::int64_t kMs = 1'000'000;
inline constexpr std::int64_t kS = 1'000'000'000;

// `accel_g` plus +-`wiggle_g` of incommensurate sinusoids (a few LSB at any range).
inline PhysicsSource wiggling_physics(std::array<double, 3> accel_g = {0.0, 0.0, 1.0},
                                      double wiggle_g = 0.004, double temp_c = 25.0) {
  return [=](std::int64_t t_ns) {
    const double t = static_cast<double>(t_ns) * 1e-9;
    PhysicsSample s;
    for (std::size_t axis = 0; axis < 3; ++axis)
      s.accel_g[axis] =
          accel_g[axis] + wiggle_g * std::sin(2 * 3.14159265 * (37.3 + 11.1 * axis) * t);
    s.temp_c = temp_c;
    return s;
  };
}

struct Rig {
  VirtualClock clock;
  SimChip chip;
  Mpu6050 driver;
  std::vector<RawSample> samples;
  std::vector<PollStatus> statuses;

  explicit Rig(const Mpu6050Config& config = {}, SimChipOptions chip_options = {},
               PhysicsSource physics = wiggling_physics())
      : clock(1 * kS),
        chip(clock.source(), std::move(physics), chip_options),
        driver(chip, config) {}

  // Polls at the driver's requested times until `t_end_ns` (virtual).
  void run_until(std::int64_t t_end_ns) {
    while (true) {
      const std::int64_t next = std::max(driver.next_poll_ns(), clock.now_ns());
      if (next > t_end_ns) {
        clock.set(t_end_ns);
        return;
      }
      clock.set(next);
      statuses.push_back(driver.poll(samples, clock.now_ns()));
    }
  }
  void run_for(std::int64_t dt_ns) { run_until(clock.now_ns() + dt_ns); }
  // Runs until the driver streams (or `limit_ns` passes); returns whether it does.
  bool start(std::int64_t limit_ns = 2 * kS) {
    const std::int64_t end = clock.now_ns() + limit_ns;
    while (!driver.streaming() && clock.now_ns() < end) {
      clock.set(std::max(driver.next_poll_ns(), clock.now_ns()));
      statuses.push_back(driver.poll(samples, clock.now_ns()));
    }
    return driver.streaming();
  }
  std::size_t count(PollStatus s) const {
    std::size_t n = 0;
    for (auto st : statuses)
      n += st == s ? 1 : 0;
    return n;
  }
};

// True when consecutive samples' sequence numbers step by exactly one.
inline bool contiguous(const std::vector<RawSample>& samples) {
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (samples[i].seq != samples[i - 1].seq + 1)
      return false;
  }
  return true;
}

}  // namespace accelcal::sensor::testing
