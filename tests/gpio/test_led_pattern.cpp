#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "daemon/gpio/led_pattern.hpp"

namespace accelcal::gpio::test {
namespace {

constexpr std::int64_t kMs = 1'000'000;

// The light sampled every 10 ms over `window_ms`, as an operator's eye would see it.
std::vector<bool> trace(LedPattern pattern, int window_ms, std::int64_t start_ns = 0) {
  LedSequencer s;
  s.show(pattern, start_ns);
  std::vector<bool> out;
  for (int t = 0; t < window_ms; t += 10) {
    s.poll(start_ns + t * kMs);
    out.push_back(s.lit());
  }
  return out;
}

const std::vector<LedPattern> kAll{LedPattern::off,
                                   LedPattern::streaming_calibrated,
                                   LedPattern::streaming_uncalibrated,
                                   LedPattern::calibrating,
                                   LedPattern::holding_still,
                                   LedPattern::solving,
                                   LedPattern::success,
                                   LedPattern::failure};

TEST(LedPattern, EveryPatternLooksDifferent) {
  std::set<std::vector<bool>> seen;
  for (LedPattern p : kAll)
    EXPECT_TRUE(seen.insert(trace(p, 4000)).second) << to_string(p) << " looks like another";
}

TEST(LedPattern, DutyCyclesMatchTheirMeaning) {
  auto duty = [](LedPattern p) {
    const auto t = trace(p, 4000);
    return static_cast<double>(std::count(t.begin(), t.end(), true)) /
           static_cast<double>(t.size());
  };
  EXPECT_EQ(duty(LedPattern::off), 0.0);
  EXPECT_EQ(duty(LedPattern::streaming_calibrated), 1.0);
  EXPECT_NEAR(duty(LedPattern::streaming_uncalibrated), 0.05, 0.01);
  EXPECT_NEAR(duty(LedPattern::calibrating), 0.5, 0.01);
  EXPECT_NEAR(duty(LedPattern::holding_still), 0.5, 0.01);
}

TEST(LedPattern, TransientPatternsReturnToTheBase) {
  for (LedPattern transient : {LedPattern::success, LedPattern::failure}) {
    LedSequencer s;
    s.show(LedPattern::streaming_calibrated, 0);
    s.show(transient, 0);
    EXPECT_EQ(s.pattern(), transient);
    EXPECT_EQ(s.base(), LedPattern::streaming_calibrated);
    // Step through at the deadlines until the pattern has played.
    int steps = 0;
    while (s.pattern() == transient && steps < 1000) {
      ASSERT_TRUE(s.deadline_ns().has_value());
      s.poll(*s.deadline_ns());
      ++steps;
    }
    EXPECT_EQ(s.pattern(), LedPattern::streaming_calibrated) << to_string(transient);
    EXPECT_TRUE(s.lit());
    EXPECT_FALSE(s.deadline_ns().has_value()) << "steady on needs no timer";
  }
}

TEST(LedPattern, LateWakeUpKeepsTheRhythm) {
  // Polling 3 periods late lands in the same phase as polling on time.
  LedSequencer on_time;
  LedSequencer late;
  on_time.show(LedPattern::calibrating, 0);
  late.show(LedPattern::calibrating, 0);
  for (int t = 0; t <= 3250; t += 50)
    on_time.poll(t * kMs);
  late.poll(3250 * kMs);
  EXPECT_EQ(on_time.lit(), late.lit());
  EXPECT_EQ(on_time.deadline_ns(), late.deadline_ns());
}

}  // namespace
}  // namespace accelcal::gpio::test
