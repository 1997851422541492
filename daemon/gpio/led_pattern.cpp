#include "daemon/gpio/led_pattern.hpp"

#include <array>

namespace accelcal::gpio {
namespace {

using std::chrono::milliseconds;
constexpr LedStep on(int ms) {
  return {true, milliseconds(ms)};
}
constexpr LedStep off(int ms) {
  return {false, milliseconds(ms)};
}

constexpr std::array kOff{off(0)};
constexpr std::array kCalibrated{on(0)};
constexpr std::array kUncalibrated{on(100), off(1900)};
constexpr std::array kCalibrating{on(500), off(500)};
constexpr std::array kHoldingStill{on(100), off(100)};
constexpr std::array kSolving{on(100), off(100), on(100), off(700)};
constexpr std::array kSuccess{on(600), off(200), on(600), off(200), on(600), off(200)};

// Ten rapid flashes and a pause, three times.
constexpr auto make_failure() {
  std::array<LedStep, 63> steps{};
  std::size_t i = 0;
  for (int burst = 0; burst < 3; ++burst) {
    for (int flash = 0; flash < 10; ++flash) {
      steps[i++] = on(50);
      steps[i++] = off(50);
    }
    steps[i++] = off(500);
  }
  return steps;
}
constexpr auto kFailure = make_failure();

bool transient(LedPattern p) {
  return p == LedPattern::success || p == LedPattern::failure;
}

}  // namespace

std::string_view to_string(LedPattern pattern) {
  switch (pattern) {
    case LedPattern::off:
      return "off";
    case LedPattern::streaming_calibrated:
      return "streaming-calibrated";
    case LedPattern::streaming_uncalibrated:
      return "streaming-uncalibrated";
    case LedPattern::calibrating:
      return "calibrating";
    case LedPattern::holding_still:
      return "holding-still";
    case LedPattern::solving:
      return "solving";
    case LedPattern::success:
      return "success";
    case LedPattern::failure:
      return "failure";
  }
  return "?";
}

LedProgram program_of(LedPattern pattern) {
  switch (pattern) {
    case LedPattern::off:
      return {kOff, true};
    case LedPattern::streaming_calibrated:
      return {kCalibrated, true};
    case LedPattern::streaming_uncalibrated:
      return {kUncalibrated, true};
    case LedPattern::calibrating:
      return {kCalibrating, true};
    case LedPattern::holding_still:
      return {kHoldingStill, true};
    case LedPattern::solving:
      return {kSolving, true};
    case LedPattern::success:
      return {kSuccess, false};
    case LedPattern::failure:
      return {kFailure, false};
  }
  return {kOff, true};
}

void LedSequencer::show(LedPattern pattern, std::int64_t now_ns) {
  if (!transient(pattern))
    base_ = pattern;
  current_ = pattern;
  enter_step(0, now_ns);
}

void LedSequencer::enter_step(std::size_t step, std::int64_t start_ns) {
  const LedStep& s = program_of(current_).steps[step];
  step_ = step;
  lit_ = s.on;
  timed_ = s.duration.count() > 0;
  step_end_ns_ = start_ns + std::chrono::nanoseconds(s.duration).count();
}

std::optional<std::int64_t> LedSequencer::deadline_ns() const {
  if (!timed_)
    return std::nullopt;
  return step_end_ns_;
}

bool LedSequencer::poll(std::int64_t now_ns) {
  const bool before = lit_;
  // After a long stall (suspend, debugger) restart the pattern instead of replaying it.
  constexpr std::int64_t kMaxCatchUpNs = 10'000'000'000;
  if (timed_ && now_ns - step_end_ns_ > kMaxCatchUpNs) {
    if (!program_of(current_).repeats)
      current_ = base_;
    enter_step(0, now_ns);
    return lit_ != before;
  }
  // Catch up step by step from the scheduled end times, so a late wake-up keeps the rhythm.
  while (timed_ && now_ns >= step_end_ns_) {
    const LedProgram program = program_of(current_);
    const std::int64_t start = step_end_ns_;
    if (step_ + 1 < program.steps.size()) {
      enter_step(step_ + 1, start);
    } else if (program.repeats) {
      enter_step(0, start);
    } else {
      current_ = base_;
      enter_step(0, start);
    }
  }
  return lit_ != before;
}

}  // namespace accelcal::gpio
