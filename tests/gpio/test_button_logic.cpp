#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "daemon/gpio/button_logic.hpp"
#include "edge_script.hpp"

namespace accelcal::gpio::test {
namespace {

using namespace std::chrono_literals;

// Plays the edges through the logic as the daemon's loop would: every edge when it happens,
// and a poll at every deadline in between (as the timerfd fires).
std::vector<Press> play(ButtonLogic& logic, const std::vector<LevelChange>& edges,
                        std::int64_t end_ns) {
  std::vector<Press> out;
  auto append = [&](const std::vector<Press>& p) { out.insert(out.end(), p.begin(), p.end()); };
  auto poll_until = [&](std::int64_t t) {
    while (auto deadline = logic.deadline_ns()) {
      if (*deadline > t)
        break;
      append(logic.poll(*deadline));
    }
  };
  for (const LevelChange& e : edges) {
    poll_until(e.t_ns);
    append(logic.on_edge(e));
  }
  poll_until(end_ns);
  append(logic.poll(end_ns));
  return out;
}

// The same edges read in one late batch (the loop was busy): no poll in between.
std::vector<Press> play_late(ButtonLogic& logic, const std::vector<LevelChange>& edges,
                             std::int64_t read_at_ns) {
  std::vector<Press> out;
  for (const LevelChange& e : edges) {
    const auto p = logic.on_edge(e);
    out.insert(out.end(), p.begin(), p.end());
  }
  const auto p = logic.poll(read_at_ns);
  out.insert(out.end(), p.begin(), p.end());
  return out;
}

struct Timing {
  std::chrono::nanoseconds debounce;
  const char* name;
  friend void PrintTo(const Timing& t, std::ostream* os) { *os << t.name; }
};

class ButtonLogicTest : public ::testing::TestWithParam<Timing> {
 protected:
  ButtonLogic logic() const { return ButtonLogic(GetParam().debounce, 2s); }
  // Bounces only make sense where something debounces them.
  int bounces() const { return GetParam().debounce.count() > 0 ? 3 : 0; }
};

TEST_P(ButtonLogicTest, ShortPressIsReportedOnRelease) {
  EdgeScript script;
  script.press(ms(100), ms(300), bounces());
  ButtonLogic l = logic();
  const auto presses = play(l, script.edges(), ms(3000));
  ASSERT_EQ(presses.size(), 1u);
  EXPECT_EQ(presses[0].kind, PressKind::short_press);
  EXPECT_EQ(presses[0].pressed_at_ns, ms(100));
  EXPECT_EQ(presses[0].held_ns, ms(300));
}

TEST_P(ButtonLogicTest, LongPressIsReportedWhileStillHeldAndOnlyOnce) {
  EdgeScript script;
  script.press(ms(100), ms(3500), bounces());
  ButtonLogic l = logic();
  std::vector<Press> presses;
  // Up to 2.1 s after the press: the long press is already out, before any release.
  std::vector<LevelChange> first_half, second_half;
  for (const auto& e : script.edges())
    (e.t_ns < ms(2200) ? first_half : second_half).push_back(e);
  presses = play(l, first_half, ms(2200));
  ASSERT_EQ(presses.size(), 1u);
  EXPECT_EQ(presses[0].kind, PressKind::long_press);
  EXPECT_EQ(presses[0].held_ns, ms(2000));
  EXPECT_TRUE(l.pressed());
  EXPECT_TRUE(play(l, second_half, ms(6000)).empty()) << "the release adds nothing";
  EXPECT_FALSE(l.pressed());
}

TEST_P(ButtonLogicTest, PressesAroundTheLongPressThresholdAreClassifiedByTheirDuration) {
  for (const double held_ms : {1990.0, 2010.0}) {
    EdgeScript script;
    script.press(ms(50), ms(held_ms), bounces());
    ButtonLogic l = logic();
    const auto presses = play(l, script.edges(), ms(5000));
    ASSERT_EQ(presses.size(), 1u) << held_ms;
    EXPECT_EQ(presses[0].kind, held_ms < 2000 ? PressKind::short_press : PressKind::long_press)
        << held_ms;
  }
}

TEST_P(ButtonLogicTest, ALateBatchReadGivesTheSameAnswerAsLiveReading) {
  EdgeScript script(7);
  script.press(ms(100), ms(250), bounces())
      .press(ms(800), ms(2600), bounces())
      .press(ms(4000), ms(120), bounces());
  ButtonLogic live = logic();
  ButtonLogic late = logic();
  const auto a = play(live, script.edges(), ms(9000));
  const auto b = play_late(late, script.edges(), ms(9000));
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].kind, b[i].kind) << i;
    EXPECT_EQ(a[i].pressed_at_ns, b[i].pressed_at_ns) << i;
  }
  EXPECT_EQ(a[0].kind, PressKind::short_press);
  EXPECT_EQ(a[1].kind, PressKind::long_press);
  EXPECT_EQ(a[2].kind, PressKind::short_press);
}

TEST_P(ButtonLogicTest, ButtonHeldAtStartUpIsNotAPress) {
  ButtonLogic l(GetParam().debounce, 2s, /*initially_pressed=*/true);
  EdgeScript script;
  script.transition(ms(500), false, bounces());
  EXPECT_TRUE(play(l, script.edges(), ms(4000)).empty());
}

INSTANTIATE_TEST_SUITE_P(Debounce, ButtonLogicTest,
                         ::testing::Values(Timing{std::chrono::milliseconds(30), "software"},
                                           Timing{std::chrono::nanoseconds(0), "kernel"}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(ButtonLogic, SoftwareDebounceTurnsABouncyPressIntoOneShortPress) {
  EdgeScript script(3);
  script.press(ms(10), ms(200), /*bounces=*/6);
  ButtonLogic l(30ms, 2s);
  const auto presses = play(l, script.edges(), ms(3000));
  ASSERT_EQ(presses.size(), 1u);
  EXPECT_EQ(presses[0].kind, PressKind::short_press);
  EXPECT_EQ(l.bounces_suppressed(), script.edges().size() - 2);
}

TEST(ButtonLogic, WithoutDebounceBouncesWouldBeManyPresses) {
  // The control for the test above: the same contact undebounced gives several presses.
  EdgeScript script(3);
  script.press(ms(10), ms(200), /*bounces=*/6);
  ButtonLogic l(0ns, 2s);
  EXPECT_GT(play(l, script.edges(), ms(3000)).size(), 1u);
}

}  // namespace
}  // namespace accelcal::gpio::test
