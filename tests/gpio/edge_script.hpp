// Synthetic button edges for the tests: a contact that bounces like a real one (a burst of
// alternating edges over a few milliseconds, ending at the new level), at chosen times.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "daemon/gpio/debouncer.hpp"

namespace accelcal::gpio::test {

constexpr std::int64_t ms(double v) {
  return static_cast<std::int64_t>(v * 1e6);
}

class EdgeScript {
 public:
  explicit EdgeScript(unsigned seed = 1) : rng_(seed) {}

  // A transition to `active` starting at t_ns: `bounces` extra edge pairs spread over at most
  // `bounce_span_ns`, the last edge leaving the line at `active`.
  EdgeScript& transition(std::int64_t t_ns, bool active, int bounces = 0,
                         std::int64_t bounce_span_ns = ms(5)) {
    std::uniform_int_distribution<std::int64_t> gap(ms(0.05), bounce_span_ns / (2 * bounces + 1));
    std::int64_t t = t_ns;
    edges_.push_back({t, active});
    for (int i = 0; i < bounces; ++i) {
      t += gap(rng_);
      edges_.push_back({t, !active});
      t += gap(rng_);
      edges_.push_back({t, active});
    }
    return *this;
  }
  // A press of `held_ns` from t_ns, bouncing at both ends.
  EdgeScript& press(std::int64_t t_ns, std::int64_t held_ns, int bounces = 0) {
    transition(t_ns, true, bounces);
    return transition(t_ns + held_ns, false, bounces);
  }
  // A glitch: the line goes active for `width_ns` and back (noise, not a press).
  EdgeScript& glitch(std::int64_t t_ns, std::int64_t width_ns) {
    edges_.push_back({t_ns, true});
    edges_.push_back({t_ns + width_ns, false});
    return *this;
  }

  const std::vector<LevelChange>& edges() const { return edges_; }

 private:
  std::mt19937 rng_;
  std::vector<LevelChange> edges_;
};

}  // namespace accelcal::gpio::test
