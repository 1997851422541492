// daemon/systemd_notify against a stand-in for systemd: a datagram socket as NOTIFY_SOCKET, and
// a listening socket placed at fd 3 with LISTEN_FDS/LISTEN_PID, as systemd passes them.
#include "systemd_notify.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "accelcal/error.hpp"
#include "accelcal/unique_fd.hpp"
#include "common/temp_dir.hpp"
#include "gtest/gtest.h"

namespace accelcal::systemd {
namespace {

namespace fs = std::filesystem;

sockaddr_un address_of(const fs::path& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  path.native().copy(addr.sun_path, sizeof(addr.sun_path) - 1);
  return addr;
}

// A socket bound at `path`, at fd 10 or above so that it is never one of the low fds that the
// tests place sockets at.
int bound_socket(int type, const fs::path& path) {
  const int low = ::socket(AF_UNIX, type | SOCK_CLOEXEC, 0);
  const int fd = ::fcntl(low, F_DUPFD_CLOEXEC, 10);
  ::close(low);
  const sockaddr_un addr = address_of(path);
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0)
    ADD_FAILURE() << "cannot bind " << path;
  return fd;
}

// A fresh directory for socket files, and the environment systemd would set, undone after.
class SystemdNotify : public ::testing::Test {
 protected:
  void TearDown() override {
    for (const char* var : {"NOTIFY_SOCKET", "WATCHDOG_USEC", "WATCHDOG_PID", "LISTEN_FDS",
                            "LISTEN_PID", "LISTEN_FDNAMES"})
      ::unsetenv(var);
  }
  test::TempDir temp_{"accelcal-sdnotify"};
  const fs::path& dir_ = temp_.path();
};

std::string receive(int fd) {
  char buffer[512];
  const ssize_t n = ::recv(fd, buffer, sizeof(buffer), MSG_DONTWAIT);
  return n < 0 ? std::string("<nothing received>") : std::string(buffer, static_cast<size_t>(n));
}

TEST_F(SystemdNotify, ReadySendsReadyAndAOneLineStatus) {
  UniqueFd systemd(bound_socket(SOCK_DGRAM, dir_ / "notify"));
  ::setenv("NOTIFY_SOCKET", (dir_ / "notify").c_str(), 1);

  EXPECT_TRUE(notify_ready("streaming\nuncalibrated"));
  EXPECT_EQ(receive(systemd.get()), "READY=1\nSTATUS=streaming uncalibrated");
}

TEST_F(SystemdNotify, EachMessageSendsItsAssignment) {
  UniqueFd systemd(bound_socket(SOCK_DGRAM, dir_ / "notify"));
  ::setenv("NOTIFY_SOCKET", (dir_ / "notify").c_str(), 1);

  EXPECT_TRUE(notify_status("calibrating: 4 orientations"));
  EXPECT_EQ(receive(systemd.get()), "STATUS=calibrating: 4 orientations");
  EXPECT_TRUE(notify_watchdog());
  EXPECT_EQ(receive(systemd.get()), "WATCHDOG=1");
  EXPECT_TRUE(notify_reloading());
  EXPECT_EQ(receive(systemd.get()), "RELOADING=1");
  EXPECT_TRUE(notify_stopping());
  EXPECT_EQ(receive(systemd.get()), "STOPPING=1");
}

TEST_F(SystemdNotify, OutsideSystemdNothingIsSent) {
  ::unsetenv("NOTIFY_SOCKET");
  EXPECT_FALSE(notify_ready("streaming"));
  EXPECT_FALSE(notify_watchdog());
}

TEST_F(SystemdNotify, WatchdogPingsAtHalfTheTimeout) {
  ::setenv("WATCHDOG_USEC", "10000000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  const auto interval = watchdog_ping_interval();
  ASSERT_TRUE(interval.has_value());
  EXPECT_EQ(interval->count(), 5000000);
}

TEST_F(SystemdNotify, WatchdogMeantForAnotherProcessIsOff) {
  ::setenv("WATCHDOG_USEC", "10000000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  EXPECT_FALSE(watchdog_ping_interval().has_value());
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  EXPECT_FALSE(watchdog_ping_interval().has_value());
}

// Puts `fd` at `target` (3 is SD_LISTEN_FDS_START) as systemd would, keeping whatever was there.
class PlacedAt {
 public:
  PlacedAt(int fd, int target) : target_(target), saved_(::fcntl(target, F_DUPFD_CLOEXEC, 100)) {
    EXPECT_EQ(::dup2(fd, target), target);
    ::close(fd);
  }
  PlacedAt(const PlacedAt&) = delete;
  PlacedAt& operator=(const PlacedAt&) = delete;
  ~PlacedAt() {
    if (saved_ >= 0) {
      ::dup2(saved_, target_);
      ::close(saved_);
    } else {
      ::close(target_);
    }
  }

 private:
  int target_;
  int saved_;
};

void pass_fds(int count) {
  ::setenv("LISTEN_FDS", std::to_string(count).c_str(), 1);
  ::setenv("LISTEN_PID", std::to_string(::getpid()).c_str(), 1);
}

TEST_F(SystemdNotify, NoSocketWhenNonePassed) {
  ::unsetenv("LISTEN_FDS");
  EXPECT_FALSE(take_listening_socket().has_value());
}

TEST_F(SystemdNotify, TakesThePassedListeningSocket) {
  const fs::path path = dir_ / "accelcald.sock";
  const int listener = bound_socket(SOCK_STREAM, path);
  ASSERT_EQ(::listen(listener, 4), 0);
  PlacedAt slot(listener, 3);
  pass_fds(1);

  const std::optional<int> fd = take_listening_socket();
  ASSERT_TRUE(fd.has_value());
  EXPECT_EQ(*fd, 3);
  EXPECT_EQ(std::getenv("LISTEN_FDS"), nullptr) << "children must not inherit LISTEN_FDS";
  EXPECT_TRUE(::fcntl(*fd, F_GETFD) & FD_CLOEXEC);

  // It is the socket at `path`: a client connecting there is accepted on it.
  UniqueFd client(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  const sockaddr_un addr = address_of(path);
  ASSERT_EQ(::connect(client.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)), 0);
  UniqueFd accepted(::accept4(*fd, nullptr, nullptr, SOCK_CLOEXEC));
  EXPECT_GE(accepted.get(), 0);
}

TEST_F(SystemdNotify, RejectsASocketThatDoesNotListen) {
  PlacedAt slot(bound_socket(SOCK_DGRAM, dir_ / "datagram"), 3);
  pass_fds(1);
  EXPECT_THROW(take_listening_socket(), accelcal::Error);
  EXPECT_EQ(::fcntl(3, F_GETFD), -1) << "the rejected fd is closed";
}

TEST_F(SystemdNotify, RejectsMoreThanOneSocket) {
  PlacedAt first(bound_socket(SOCK_STREAM, dir_ / "one"), 3);
  PlacedAt second(bound_socket(SOCK_STREAM, dir_ / "two"), 4);
  pass_fds(2);
  EXPECT_THROW(take_listening_socket(), accelcal::Error);
  EXPECT_EQ(::fcntl(3, F_GETFD), -1) << "both passed fds are closed";
  EXPECT_EQ(::fcntl(4, F_GETFD), -1);
}

}  // namespace
}  // namespace accelcal::systemd
