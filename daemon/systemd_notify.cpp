#include "systemd_notify.hpp"

#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <cstdint>
#include <string>

#include "accelcal/error.hpp"

namespace accelcal::systemd {

namespace {

// sd_notify takes newline-separated assignments: a newline inside a status text would start a
// new (bogus) assignment, so it is flattened.
std::string one_line(std::string_view text) {
  std::string line(text);
  for (char& c : line)
    if (c == '\n' || c == '\r')
      c = ' ';
  return line;
}

bool send(const std::string& state) {
  return sd_notify(0, state.c_str()) > 0;
}

}  // namespace

bool notify_ready(std::string_view status) {
  return send("READY=1\nSTATUS=" + one_line(status));
}
bool notify_status(std::string_view status) {
  return send("STATUS=" + one_line(status));
}
bool notify_reloading() {
  return send("RELOADING=1");
}
bool notify_stopping() {
  return send("STOPPING=1");
}
bool notify_watchdog() {
  return send("WATCHDOG=1");
}

std::optional<std::chrono::microseconds> watchdog_ping_interval() {
  std::uint64_t timeout_us = 0;
  if (sd_watchdog_enabled(0, &timeout_us) <= 0 || timeout_us == 0)
    return std::nullopt;
  return std::chrono::microseconds(timeout_us / 2);
}

std::optional<int> take_listening_socket() {
  const int count = sd_listen_fds(1);
  if (count < 0)
    throw SystemError("LISTEN_FDS", "cannot read the sockets passed by systemd", -count);
  if (count == 0)
    return std::nullopt;
  if (count > 1) {
    for (int fd = SD_LISTEN_FDS_START; fd < SD_LISTEN_FDS_START + count; ++fd)
      ::close(fd);
    throw Error("LISTEN_FDS=" + std::to_string(count),
                "systemd passed more than one socket; accelcald.socket must have exactly one "
                "ListenStream=");
  }
  const int fd = SD_LISTEN_FDS_START;
  if (sd_is_socket_unix(fd, SOCK_STREAM, 1, nullptr, 0) <= 0) {
    ::close(fd);
    throw Error("fd " + std::to_string(fd) + " from systemd",
                "not a listening AF_UNIX stream socket; accelcald.socket must use "
                "ListenStream=/path");
  }
  return fd;
}

}  // namespace accelcal::systemd
