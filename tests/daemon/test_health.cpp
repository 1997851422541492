// The daemon's in-service health check as configured by [health]: the check's window and its
// verdict reach watchers and STATUS; `enabled = false` switches it off entirely.
#include <gtest/gtest.h>

#include <string>
#include <thread>

#include "daemon_process.hpp"

namespace accelcal::test {
namespace {

// No calibration is stored, so every still window says "recalibrate" (nothing to check with);
// at 100 Hz a 2 s window closes on the first sample 2 s of sample time after its first one:
// about 200 samples (the sample clock has jitter) where the default 10 s window has 1000.
TEST(DaemonHealth, AStillSensorIsCheckedOverTheConfiguredWindow) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path(), "[health]\nwindow_s = 2\n"));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  const auto health = wait_for<protocol::Health>(c, 10s);
  ASSERT_TRUE(health) << daemon.log();
  EXPECT_EQ(health->verdict, "recalibrate") << health->why;
  EXPECT_NEAR(static_cast<double>(health->samples), 200.0, 20.0);
  const auto status = ask_status(c);
  ASSERT_TRUE(status);
  ASSERT_TRUE(status->health);
  EXPECT_EQ(status->health->verdict, "recalibrate");
}

TEST(DaemonHealth, DisabledMeansNoHealthMessageAndNoneInStatus) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path(),
                                                   "[health]\nenabled = false\n"
                                                   "window_s = 1\n"));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Sample>(c, 5s)) << daemon.log();
  // 3 s of wall time is 60 simulated seconds at x20: sixty windows, had the check been on.
  EXPECT_FALSE(wait_for<protocol::Health>(c, 3s)) << daemon.log();
  const auto status = ask_status(c);
  ASSERT_TRUE(status);
  EXPECT_FALSE(status->health);
}

}  // namespace
}  // namespace accelcal::test
