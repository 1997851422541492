#include <gtest/gtest.h>

#include "daemon/gpio/button_router.hpp"

namespace accelcal::gpio::test {
namespace {

Press short_press() {
  return {PressKind::short_press, 0, 300'000'000};
}
Press long_press() {
  return {PressKind::long_press, 0, 2'000'000'000};
}

TEST(ButtonRouter, ShortPressStartsThenFinishes) {
  ButtonRouter r;
  const auto start = r.on_press(short_press(), SessionState::streaming);
  EXPECT_EQ(start.disposition, Disposition::act);
  EXPECT_EQ(start.command, ButtonCommand::start_calibration);
  const auto finish = r.on_press(short_press(), SessionState::calibrating);
  EXPECT_EQ(finish.disposition, Disposition::act);
  EXPECT_EQ(finish.command, ButtonCommand::finish_calibration);
}

TEST(ButtonRouter, LongPressCancelsARunningCalibration) {
  ButtonRouter r;
  const auto d = r.on_press(long_press(), SessionState::calibrating);
  EXPECT_EQ(d.disposition, Disposition::act);
  EXPECT_EQ(d.command, ButtonCommand::cancel_calibration);
}

TEST(ButtonRouter, EveryRefusalSaysWhy) {
  ButtonRouter r;
  const auto idle_cancel = r.on_press(long_press(), SessionState::streaming);
  EXPECT_EQ(idle_cancel.disposition, Disposition::refused);
  EXPECT_FALSE(idle_cancel.command.has_value());
  EXPECT_NE(idle_cancel.message.find("nothing to cancel"), std::string::npos);
  const auto solving = r.on_press(short_press(), SessionState::solving);
  EXPECT_EQ(solving.disposition, Disposition::refused);
  EXPECT_NE(solving.message.find("solved"), std::string::npos);
  EXPECT_EQ(r.refused(), 2u);
  EXPECT_EQ(r.presses(), 2u);
}

TEST(ButtonRouter, LongPressDuringSolvingIsQueuedAndComesBackOnce) {
  ButtonRouter r;
  EXPECT_FALSE(r.on_solve_finished().has_value());
  const auto d = r.on_press(long_press(), SessionState::solving);
  EXPECT_EQ(d.disposition, Disposition::queued);
  EXPECT_TRUE(r.cancel_queued());
  const auto later = r.on_solve_finished();
  ASSERT_TRUE(later.has_value());
  EXPECT_EQ(later->disposition, Disposition::act);
  EXPECT_EQ(later->command, ButtonCommand::cancel_calibration);
  EXPECT_FALSE(r.cancel_queued());
  EXPECT_FALSE(r.on_solve_finished().has_value());
}

}  // namespace
}  // namespace accelcal::gpio::test
