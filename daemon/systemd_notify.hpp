// What accelcald tells systemd (sd_notify) and takes from it (socket activation), in one place.
// Outside systemd (started by hand) every call is a harmless no-op and no socket is inherited,
// so the daemon needs no "am I under systemd?" branches of its own.
#pragma once

#include <chrono>
#include <optional>
#include <string_view>

namespace accelcal::systemd {

// Type=notify messages. Each returns true if systemd received it, false when not run by
// systemd (no NOTIFY_SOCKET) or when sending failed: a lost notification is never fatal.
bool notify_ready(std::string_view status);   // READY=1 and STATUS=<status>
bool notify_status(std::string_view status);  // STATUS=<status>, shown by `systemctl status`
bool notify_reloading();                      // RELOADING=1 (then notify_ready when done)
bool notify_stopping();                       // STOPPING=1
bool notify_watchdog();                       // WATCHDOG=1: the service is alive

// How often to call notify_watchdog(): half the unit's WatchdogSec (as systemd recommends),
// or nullopt when the watchdog is off or the daemon was not started by systemd.
std::optional<std::chrono::microseconds> watchdog_ping_interval();

// The listening Unix stream socket passed by accelcald.socket (socket activation), or nullopt
// when none was passed (started by hand or without the socket unit). The caller owns the
// returned descriptor (it is close-on-exec). The LISTEN_* variables are removed so that
// children do not see them. Throws accelcal::Error if systemd passed something else (more
// than one socket, or one that is not a listening AF_UNIX stream socket), naming the fd.
std::optional<int> take_listening_socket();

}  // namespace accelcal::systemd
