// A well-behaved watcher at 1 kHz while hostile clients do what issue 15 found and then send
// random lines for a bounded time: the daemon must keep serving it without dropping a sample
// for it (no OVERFLOW, and every sequence gap accounted for by the sensor's own FIFO losses,
// which a loaded CI machine can cause by stalling the whole process for the ~70 ms the FIFO
// holds at 1 kHz), answer a fresh client afterwards and not exit.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>

#include <atomic>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "accelcal/error.hpp"
#include "accelcal/unique_fd.hpp"
#include "daemon_process.hpp"

namespace accelcal::test {
namespace {

// A raw client: writes whatever it is given, reads only when asked (or never).
class RawClient {
 public:
  explicit RawClient(const std::filesystem::path& socket) {
    fd_.reset(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, socket.c_str(), sizeof addr.sun_path - 1);
    if (::connect(fd_.get(), reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
      throw SystemError(socket.string(), "cannot connect", errno);
  }
  // Best effort: a daemon that dropped us (queue full, line too long) is not a failure here.
  void send(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n =
          ::send(fd_.get(), bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n <= 0)
        return;
      sent += static_cast<std::size_t>(n);
    }
  }
  void shut_write() { ::shutdown(fd_.get(), SHUT_WR); }

 private:
  UniqueFd fd_;
};

std::string random_line(std::mt19937& rng) {
  static const std::vector<std::string> pieces{
      "?",       "WATCH",       "POLL",       "STATUS",     "CALIBRATE", "CANCEL",
      "FINISH",  "CALIBRATION", "=",          ";",          "{",         "}",
      "[",       "]",           "\"enable\"", ":",          "true",      "false",
      "null",    "1e400",       "-1e400",     "4294967297", "\"raw\"",   "\"binary\"",
      "\"shm\"", ",",           "\\u0000",    "\xff\xfe",   " ",         "\t"};
  std::string line;
  const int n = std::uniform_int_distribution<int>(0, 24)(rng);
  for (int i = 0; i < n; ++i) {
    if (std::uniform_int_distribution<int>(0, 4)(rng) == 0)
      line += static_cast<char>(std::uniform_int_distribution<int>(1, 255)(rng));
    else
      line += pieces[std::uniform_int_distribution<std::size_t>(0, pieces.size() - 1)(rng)];
  }
  if (line.find('\n') != std::string::npos)
    line.erase(line.find('\n'));
  return line + "\n";
}

TEST(DaemonHostileClients, WatcherLosesNoSampleWhileHostileClientsAreHandled) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fmt::format(R"([sensor]
kind = "sim"
rate_hz = 1000
[sim]
operator = "still"
[calibration]
state_directory = "{0}/state"
start_when_uncalibrated = false
[socket]
path = "{0}/accelcald.sock"
max_line = 4096
[logging]
level = "info"
)",
                                               dir.path().string()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();

  auto control = daemon.connect();  // not watching: asks for the driver's loss counter
  const auto first_status = ask_status(control);
  ASSERT_TRUE(first_status) << daemon.log();

  // The well-behaved watcher, reading as fast as samples come.
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> received{0}, missing{0}, overflows{0};
  auto watcher = daemon.connect();
  watcher.send_line("?WATCH={\"enable\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Watch>(watcher, 5s)) << daemon.log();
  std::thread reader([&] {
    std::optional<std::uint64_t> last;
    while (!stop) {
      auto m = watcher.read(200ms);
      if (!m)
        continue;
      if (const auto* s = std::get_if<protocol::Sample>(&*m)) {
        if (last && s->seq != *last + 1)
          missing += s->seq - *last - 1;
        last = s->seq;
        ++received;
      } else if (std::holds_alternative<protocol::Overflow>(*m)) {
        ++overflows;
      }
    }
  });
  // Let it settle into the stream first.
  while (received < 200 && !daemon.wait_exit(10ms)) {
  }

  const auto& sock = daemon.socket_path();
  // Connect, ask, close at once (the use-after-free of issue 15 item 1), many times.
  for (int i = 0; i < 200; ++i) {
    RawClient c(sock);
    c.send("?STATUS;\n");
  }
  // A watcher that never reads, then 300 pipelined polls (the queue-full path).
  {
    RawClient stalled(sock);
    stalled.send("?WATCH={\"enable\":true};\n");
    std::string polls;
    for (int i = 0; i < 300; ++i)
      polls += "?POLL;\n";
    stalled.send(polls);
    std::this_thread::sleep_for(500ms);
  }
  // Numbers no double holds, integers beyond their type, an over-long line, 780 bad lines
  // pipelined before EOF, control commands back to back.
  {
    RawClient c(sock);
    c.send("?WATCH={\"enable\":1e400};\n?WATCH={\"enable\":4294967297};\n");
    c.send(std::string(10000, 'A') + "\n");
    std::string bad;
    for (int i = 0; i < 780; ++i)
      bad += "?NOPE;\n";
    c.send(bad);
    c.send("?CALIBRATE;\n?CANCEL;\n?FINISH;\n?CALIBRATE;\n?CANCEL;\n");
    c.shut_write();
  }
  // Random lines from several clients for a bounded time.
  std::mt19937 rng(15);
  const auto until = std::chrono::steady_clock::now() + 3s;
  std::vector<RawClient> clients;
  for (int i = 0; i < 8; ++i)
    clients.emplace_back(sock);
  while (std::chrono::steady_clock::now() < until) {
    auto& c = clients[std::uniform_int_distribution<std::size_t>(0, clients.size() - 1)(rng)];
    std::string batch;
    for (int i = 0; i < 20; ++i)
      batch += random_line(rng);
    c.send(batch);
    std::this_thread::sleep_for(2ms);
  }
  clients.clear();

  // The watcher goes on receiving; a new client is answered; the daemon is alive.
  const std::uint64_t before = received;
  std::this_thread::sleep_for(500ms);
  EXPECT_GT(received.load(), before + 100) << daemon.log();
  auto fresh = daemon.connect();
  fresh.send_line("?STATUS;\n");
  EXPECT_TRUE(wait_for<protocol::Status>(fresh, 5s)) << daemon.log();
  stop = true;
  reader.join();
  EXPECT_FALSE(daemon.wait_exit(10ms)) << daemon.log();
  const auto last_status = ask_status(control);
  ASSERT_TRUE(last_status) << daemon.log();
  const auto lost_before = counter(first_status->driver, "dropped_samples");
  const auto lost_after = counter(last_status->driver, "dropped_samples");
  ASSERT_TRUE(lost_before && lost_after);
  const std::uint64_t sensor_lost = *lost_after - *lost_before;
  // Whatever the watcher missed, the sensor lost before the daemon saw it; and a stall long
  // enough to lose more than 1 % of the stream would be the daemon's doing, not the machine's.
  EXPECT_LE(missing.load(), sensor_lost) << "samples dropped for the watcher; " << received
                                         << " received, the sensor lost " << sensor_lost;
  EXPECT_LE(sensor_lost, received / 100) << "the daemon stalled the sensor's FIFO";
  EXPECT_EQ(overflows.load(), 0u);
  EXPECT_GT(received.load(), 4000u);  // ~5 s at 1 kHz
  EXPECT_EQ(daemon.log().find("internal error"), std::string::npos) << daemon.log();
  EXPECT_EQ(daemon.log().find("critical"), std::string::npos) << daemon.log();
}

}  // namespace
}  // namespace accelcal::test
