// Test harness: an accelcald process started from a config written to a directory (a
// tests/common TempDir), and clients connected to its socket. Every wait is bounded; the
// destructor stops the daemon (SIGTERM, then SIGKILL).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "accelcal/calibration.hpp"
#include "common/temp_dir.hpp"
#include "protocol/connection.hpp"

namespace accelcal::test {

using namespace std::chrono_literals;

// A simulated-sensor configuration fast enough for tests: 100 Hz at time_scale 20.
std::string fast_sim_config(const std::filesystem::path& dir, const std::string& extra = "");

class DaemonProcess {
 public:
  // Writes `config_text` to dir/accelcald.toml and starts accelcald on it.
  DaemonProcess(const std::filesystem::path& dir, const std::string& config_text);
  ~DaemonProcess();

  // Waits until the socket accepts connections (or the daemon exits); false on timeout.
  bool wait_ready(std::chrono::milliseconds timeout = 10s);
  protocol::Connection connect();  // reads the VERSION greeting
  void signal(int signo);
  // Waits for the exit; the exit status, or nullopt on timeout.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout);
  std::string log() const;  // what the daemon wrote to stderr
  const std::filesystem::path& socket_path() const { return socket_; }
  const std::filesystem::path& config_path() const { return config_; }
  const std::filesystem::path& state_dir() const { return state_; }

 private:
  std::filesystem::path dir_, config_, socket_, state_, log_;
  pid_t pid_ = -1;
};

// Reads messages until `pred` holds for one of type T (returned) or the timeout passes.
template <typename T>
std::optional<T> wait_for(protocol::Connection& c, std::chrono::milliseconds timeout,
                          const std::function<bool(const T&)>& pred = {}) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    auto m = c.read(std::max(left, 1ms));
    if (!m)
      continue;
    if (auto* t = std::get_if<T>(&*m); t && (!pred || pred(*t)))
      return *t;
  }
  return std::nullopt;
}

// Asks for STATUS on `c` and returns the reply (nullopt: none within 5 s).
// A STATUS counter ("driver" or "server" list) by its name; nullopt when it is not there.
inline std::optional<std::uint64_t> counter(
    const std::vector<std::pair<std::string, std::uint64_t>>& list, const std::string& name) {
  for (const auto& [n, v] : list)
    if (n == name)
      return v;
  return std::nullopt;
}

inline std::optional<protocol::Status> ask_status(protocol::Connection& c) {
  c.send_line("?STATUS;\n");
  return wait_for<protocol::Status>(c, 5s);
}

}  // namespace accelcal::test
