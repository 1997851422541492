// Status LED patterns: one light tells the operator what the daemon is doing.
//
//   pattern                 | looks like                                  | lasts
//   ------------------------+---------------------------------------------+-------------------
//   off                     | dark                                        | (daemon stopped)
//   streaming_calibrated    | steady on                                   | until changed
//   streaming_uncalibrated  | short blip every 2 s (0.1 s on, 1.9 s off)  | until changed
//   calibrating             | slow blink, 1 Hz (0.5 s on, 0.5 s off)      | until changed
//   holding_still           | fast blink, 5 Hz (0.1 s on, 0.1 s off)      | until changed
//   solving                 | double blink every second                   | until changed
//   success                 | three long pulses (0.6 s on, 0.2 s off)     | 2.4 s, then base
//   failure                 | 10 rapid flashes (0.05 s on/off), 0.5 s off,| 3 s, then base
//                           | three times                                 |
//
// The steady patterns become the "base"; success and failure play once and return to it.
// Pure logic on CLOCK_MONOTONIC nanoseconds, like the debouncer.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace accelcal::gpio {

enum class LedPattern {
  off,
  streaming_calibrated,
  streaming_uncalibrated,
  calibrating,
  holding_still,
  solving,
  success,
  failure,
};
std::string_view to_string(LedPattern pattern);

struct LedStep {
  bool on = false;
  std::chrono::milliseconds duration{0};  // 0: hold forever
};

// The steps of a pattern and whether it repeats (steady) or plays once (transient).
struct LedProgram {
  std::span<const LedStep> steps;
  bool repeats = true;
};
LedProgram program_of(LedPattern pattern);

class LedSequencer {
 public:
  // Starts `pattern` at `now_ns`. A transient pattern keeps the current base.
  void show(LedPattern pattern, std::int64_t now_ns);
  // Whether the LED is lit now.
  bool lit() const { return lit_; }
  LedPattern pattern() const { return current_; }
  LedPattern base() const { return base_; }
  std::optional<std::int64_t> deadline_ns() const;
  // Advances to `now_ns`; returns true when the light changed.
  bool poll(std::int64_t now_ns);

 private:
  void enter_step(std::size_t step, std::int64_t start_ns);

  LedPattern current_ = LedPattern::off;
  LedPattern base_ = LedPattern::off;
  std::size_t step_ = 0;
  std::int64_t step_end_ns_ = 0;
  bool timed_ = false;
  bool lit_ = false;
};

}  // namespace accelcal::gpio
