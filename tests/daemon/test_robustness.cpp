// Clients that misbehave and a sensor that fails: the daemon keeps serving everyone else.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>

#include <cstdint>
#include <iostream>
#include <thread>

#include "accelcal/error.hpp"
#include "daemon_process.hpp"

namespace accelcal::test {
namespace {

std::string with_socket_limits(const std::filesystem::path& dir, const std::string& limits,
                               const std::string& extra = "") {
  std::string config = fast_sim_config(dir, extra);
  config.replace(config.find("[socket]\n"), 9, "[socket]\n" + limits);
  return config;
}

TEST(DaemonRobustness, ClientThatStopsReadingIsDroppedAndOthersLoseNothing) {
  TempDir dir;
  // 100 Hz x 20 = 2000 samples per wall second; the stalled client is cut off after 300 losses.
  DaemonProcess daemon(dir.path(),
                       with_socket_limits(dir.path(), "queue_messages = 16\ndrop_limit = 300\n"));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto stalled = daemon.connect();
  const int small = 4096;
  ::setsockopt(stalled.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  stalled.send_line("?WATCH={\"enable\":true};\n");
  auto reader = daemon.connect();
  reader.send_line("?WATCH={\"enable\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Watch>(reader, 5s));
  std::optional<std::uint64_t> last_seq;
  std::uint64_t gaps = 0, samples = 0, overflows = 0;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < until) {
    auto m = reader.read(1s);
    ASSERT_TRUE(m);
    if (auto* s = std::get_if<protocol::Sample>(&*m)) {
      if (last_seq && s->seq != *last_seq + 1)
        ++gaps;
      last_seq = s->seq;
      ++samples;
    }
    overflows += std::holds_alternative<protocol::Overflow>(*m) ? 1 : 0;
  }
  EXPECT_GT(samples, 1000u);
  // The server never dropped a sample for this client (a sequence gap could only come from
  // the sensor itself: the FIFO overflows when the loop stalls for 64 ms of wall time here).
  EXPECT_EQ(overflows, 0u);
  EXPECT_LE(gaps, 2u);
  // The stalled client was told what it lost and why it is dropped, then disconnected:
  // draining its socket ends in EOF after an OVERFLOW of at least drop_limit samples.
  bool closed = false;
  std::uint64_t told = 0;
  std::optional<std::string> why;
  try {
    for (int i = 0; i < 100000; ++i) {
      auto m = stalled.read(2s);
      if (!m)
        break;
      if (auto* o = std::get_if<protocol::Overflow>(&*m))
        told += o->dropped;
      if (auto* e = std::get_if<protocol::ErrorMessage>(&*m))
        why = e->message;
    }
  } catch (const Error&) {
    closed = true;
  }
  EXPECT_TRUE(closed) << daemon.log();
  EXPECT_GE(told, 300u) << "the OVERFLOW before the close counts every lost sample";
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("not reading"), std::string::npos) << *why;
  EXPECT_NE(daemon.log().find("not reading"), std::string::npos);
  reader.send_line("?STATUS;\n");
  const auto status = wait_for<protocol::Status>(reader, 5s);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->clients, 1);
}

// The sequence gap around the first OVERFLOW notice is the samples the server dropped for this
// client plus any the sensor lost itself: at x20 its FIFO holds about 40 ms, which a loaded
// machine can stall the daemon for (the driver counts those in "dropped_samples", and the sequence
// jumps by as many). Every run's gap must lie between the notice's count and that plus the
// sensor's losses; the exact count is checked on a run in which the sensor lost nothing, and up
// to five runs are made to get one.
TEST(DaemonRobustness, SlowReaderIsToldHowManySamplesItLost) {
  constexpr int kRuns = 5;
  for (int run = 1; run <= kRuns; ++run) {
    TempDir dir;
    DaemonProcess daemon(
        dir.path(), with_socket_limits(dir.path(), "queue_messages = 8\ndrop_limit = 100000\n"));
    ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
    auto control = daemon.connect();  // not watching: it is never behind
    const auto first_status = ask_status(control);
    ASSERT_TRUE(first_status);
    auto slow = daemon.connect();
    const int small = 4096;
    ::setsockopt(slow.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    slow.send_line("?WATCH={\"enable\":true};\n");
    std::this_thread::sleep_for(1s);  // fall behind
    std::optional<protocol::Overflow> overflow;
    std::optional<std::uint64_t> before, after;
    for (int i = 0; i < 20000 && !after; ++i) {
      auto m = slow.read(5s);
      ASSERT_TRUE(m);
      if (auto* s = std::get_if<protocol::Sample>(&*m))
        (overflow ? after : before) = s->seq;
      if (auto* o = std::get_if<protocol::Overflow>(&*m); o && !overflow)
        overflow = *o;
    }
    ASSERT_TRUE(overflow);
    ASSERT_TRUE(before && after);
    const auto last_status = ask_status(control);
    ASSERT_TRUE(last_status);
    const auto lost_before = counter(first_status->driver, "dropped_samples");
    const auto lost_after = counter(last_status->driver, "dropped_samples");
    ASSERT_TRUE(lost_before && lost_after);
    // A superset of what the sensor lost between the two samples: all it lost while watched.
    const std::uint64_t sensor_lost = *lost_after - *lost_before;
    const std::uint64_t gap = *after - *before - 1;
    EXPECT_GE(gap, overflow->dropped) << "run " << run;
    EXPECT_LE(gap, overflow->dropped + sensor_lost) << "run " << run;
    if (sensor_lost == 0) {
      // Exactly the samples between the last one before the notice and the first after it.
      EXPECT_EQ(gap, overflow->dropped) << "run " << run;
      return;
    }
    std::cerr << "run " << run << ": the sensor itself lost " << sensor_lost
              << " samples (a stalled daemon), so the exact count is checked on another run\n";
  }
  FAIL() << "the sensor lost samples in each of " << kRuns
         << " runs: the exact count was never checked";
}

TEST(DaemonRobustness, VanishingClientsDoNotDisturbTheDaemon) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  for (int i = 0; i < 20; ++i) {
    auto c = protocol::Connection::connect(daemon.socket_path().string());
    c.send_line(i % 2 ? "?WATCH={\"enable\":true};\n" : "?STAT");  // half a command, then gone
    if (i % 3 == 0)
      ::shutdown(c.fd(), SHUT_RDWR);
  }
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  EXPECT_TRUE(wait_for<protocol::Sample>(c, 5s));
  c.send_line("?STATUS;\n");
  const auto status =
      wait_for<protocol::Status>(c, 5s, [](const auto& s) { return s.clients == 1; });
  EXPECT_TRUE(status) << daemon.log();
}

TEST(DaemonRobustness, SensorDisconnectIsReportedAndStreamingResumes) {
  TempDir dir;
  // At x20: the chip is gone from 2 to 4 simulated seconds (0.1 to 0.2 s of wall time after
  // start, give or take the start-up).
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path(), R"([[sim.fault]]
kind = "disconnect"
at_s = 20.0
duration_s = 20.0
)"));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  const auto first = wait_for<protocol::Sample>(c, 5s);
  ASSERT_TRUE(first);
  const auto lost =
      wait_for<protocol::Status>(c, 10s, [](const auto& s) { return s.sensor == "lost"; });
  ASSERT_TRUE(lost) << daemon.log();
  ASSERT_TRUE(lost->message);
  const auto back =
      wait_for<protocol::Status>(c, 10s, [](const auto& s) { return s.sensor == "ok"; });
  ASSERT_TRUE(back) << daemon.log();
  const auto resumed = wait_for<protocol::Sample>(c, 5s);
  ASSERT_TRUE(resumed);
  EXPECT_GT(resumed->seq, first->seq);
  const auto status = ask_status(c);
  ASSERT_TRUE(status);
  EXPECT_GE(status->sensor_resets, 2u);  // the first start and the recovery
  EXPECT_GT(status->sensor_errors, 0u);
}

TEST(DaemonRobustness, TermStopsCleanlyAndRemovesTheSocket) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  daemon.signal(SIGTERM);
  const auto status = daemon.wait_exit(10s);
  ASSERT_TRUE(status);
  EXPECT_EQ(*status, 0);
  EXPECT_FALSE(std::filesystem::exists(daemon.socket_path()));
}

}  // namespace
}  // namespace accelcal::test
