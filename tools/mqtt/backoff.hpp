// Exponential back-off between reconnection attempts: min, 2 min, 4 min, ... up to max, reset
// by a success. Deterministic (no jitter): a fleet that restarts together is spread by the
// brokers' and daemons' own timing, and tests can rely on the ceiling.
#pragma once

#include <algorithm>
#include <chrono>

namespace accelcal::mqtt {

class Backoff {
 public:
  using Duration = std::chrono::steady_clock::duration;
  Backoff(Duration min, Duration max) : min_(min), max_(max), next_(min) {}

  // The delay before the next attempt; each call doubles the following one.
  Duration next() {
    const Duration now = next_;
    next_ = std::min(max_, next_ * 2);
    return now;
  }
  void reset() { next_ = min_; }

 private:
  Duration min_, max_, next_;
};

inline std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

}  // namespace accelcal::mqtt
