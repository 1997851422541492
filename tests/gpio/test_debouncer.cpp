#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "daemon/gpio/debouncer.hpp"
#include "edge_script.hpp"

namespace accelcal::gpio::test {
namespace {

using namespace std::chrono_literals;

// Feeds every edge, polling at each deadline the way the timerfd would.
std::vector<LevelChange> run(Debouncer& d, const std::vector<LevelChange>& edges,
                             std::int64_t end_ns) {
  std::vector<LevelChange> out;
  auto poll_until = [&](std::int64_t t) {
    while (auto deadline = d.deadline_ns()) {
      if (*deadline > t)
        break;
      if (auto c = d.poll(*deadline))
        out.push_back(*c);
    }
  };
  for (const LevelChange& e : edges) {
    poll_until(e.t_ns);
    d.on_edge(e);
  }
  poll_until(end_ns);
  return out;
}

TEST(Debouncer, BouncingPressAndReleaseGiveOneChangeEachAtTheFirstEdge) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    EdgeScript script(seed);
    script.press(ms(100), ms(400), /*bounces=*/4);
    Debouncer d(30ms);
    const auto changes = run(d, script.edges(), ms(1000));
    ASSERT_EQ(changes.size(), 2u) << "seed " << seed;
    EXPECT_TRUE(changes[0].active);
    EXPECT_EQ(changes[0].t_ns, ms(100));
    EXPECT_FALSE(changes[1].active);
    EXPECT_EQ(changes[1].t_ns, ms(500));
    EXPECT_EQ(d.bounces_suppressed(), script.edges().size() - 2);
  }
}

TEST(Debouncer, GlitchShorterThanThePeriodIsNoChange) {
  EdgeScript script;
  script.glitch(ms(10), ms(5));
  Debouncer d(30ms);
  EXPECT_TRUE(run(d, script.edges(), ms(200)).empty());
  EXPECT_FALSE(d.active());
  EXPECT_EQ(d.bounces_suppressed(), 2u);
}

TEST(Debouncer, ChangeIsReportedOnlyAfterThePeriodOfQuiet) {
  Debouncer d(30ms);
  d.on_edge({ms(0), true});
  d.on_edge({ms(20), false});
  d.on_edge({ms(25), true});
  ASSERT_TRUE(d.deadline_ns().has_value());
  EXPECT_EQ(*d.deadline_ns(), ms(55));
  EXPECT_FALSE(d.poll(ms(54)).has_value());
  const auto c = d.poll(ms(55));
  ASSERT_TRUE(c.has_value());
  EXPECT_TRUE(c->active);
  EXPECT_EQ(c->t_ns, ms(0));
  EXPECT_FALSE(d.deadline_ns().has_value());
}

TEST(Debouncer, ZeroPeriodPassesEveryRealChangeThrough) {
  EdgeScript script;
  script.press(ms(0), ms(100)).press(ms(300), ms(50));
  Debouncer d(0ns);
  const auto changes = run(d, script.edges(), ms(1000));
  ASSERT_EQ(changes.size(), 4u);
  for (std::size_t i = 0; i < changes.size(); ++i) {
    EXPECT_EQ(changes[i].t_ns, script.edges()[i].t_ns);
    EXPECT_EQ(changes[i].active, script.edges()[i].active);
  }
}

TEST(Debouncer, RepeatedLevelFromALostEdgeIsNotAChange) {
  Debouncer d(0ns, /*initially_active=*/true);
  d.on_edge({ms(5), true});
  EXPECT_FALSE(d.poll(ms(5)).has_value());
}

}  // namespace
}  // namespace accelcal::gpio::test
