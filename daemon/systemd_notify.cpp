#include "systemd_notify.hpp"

#include <unistd.h>

#include <cstdint>
#include <string>

#include "accelcal/error.hpp"

// Built with libsystemd whenever its header is there (then it must be linked: PkgConfig::SYSTEMD),
// so a build that forgot it fails to link instead of silently never notifying.
#if __has_include(<systemd/sd-daemon.h>)
#define ACCELCAL_HAVE_SYSTEMD 1
#include <systemd/sd-daemon.h>
#endif

namespace accelcal::systemd {

namespace {

#ifdef ACCELCAL_HAVE_SYSTEMD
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
#endif

}  // namespace

#ifdef ACCELCAL_HAVE_SYSTEMD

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

#else  // built without libsystemd: never run by systemd as far as this binary can tell

bool notify_ready(std::string_view) {
  return false;
}
bool notify_status(std::string_view) {
  return false;
}
bool notify_reloading() {
  return false;
}
bool notify_stopping() {
  return false;
}
bool notify_watchdog() {
  return false;
}
std::optional<std::chrono::microseconds> watchdog_ping_interval() {
  return std::nullopt;
}
std::optional<int> take_listening_socket() {
  return std::nullopt;
}

#endif

}  // namespace accelcal::systemd
