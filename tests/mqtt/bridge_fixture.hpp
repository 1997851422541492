// The pieces of an end-to-end bridge test: accelcald on its simulated sensor, a real
// Mosquitto, accelcal-mqtt between them, and readers of what the subscriber received.
#pragma once

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "../daemon/daemon_process.hpp"
#include "child_process.hpp"
#include "common/files.hpp"
#include "common/temp_dir.hpp"
#include "mqtt_subscriber.hpp"

namespace accelcal::test {

// accelcald at `rate_hz` in real time (time_scale 1), so samples arrive at the sensor's rate.
inline std::string realtime_sim_config(const std::filesystem::path& dir, int rate_hz) {
  return fmt::format(R"([sensor]
kind = "sim"
rate_hz = {1}
[sim]
seed = 7
time_scale = 1
operator = "still"
[calibration]
state_directory = "{0}/state"
start_when_uncalibrated = false
[socket]
path = "{0}/accelcald.sock"
[logging]
level = "info"
)",
                     dir.string(), rate_hz);
}

// Writes dir/<name>.toml (the [daemon] socket and [broker] port filled in) and starts the bridge.
inline std::unique_ptr<ChildProcess> start_bridge(const std::filesystem::path& dir,
                                                  const std::string& name,
                                                  const std::string& config_text) {
  const auto config = dir / (name + ".toml");
  spit(config, config_text);
  return std::make_unique<ChildProcess>(
      std::vector<std::string>{ACCELCAL_MQTT_PATH, "--config", config.string()},
      dir / (name + ".log"));
}

inline std::string bridge_config(const std::filesystem::path& socket, int port,
                                 const std::string& board, const std::string& extra = "") {
  return fmt::format(R"([daemon]
socket = "{}"
[broker]
host = "127.0.0.1"
port = {}
reconnect_min_s = 0.1
reconnect_max_s = 1.0
[topics]
prefix = "test/accelcal"
board_id = "{}"
[logging]
level = "debug"
{}
)",
                     socket.string(), port, board, extra);
}

// The seq of every sample in the batch messages received on `topic`.
inline std::vector<std::uint64_t> batch_seqs(const std::vector<Received>& messages,
                                             const std::string& topic) {
  std::vector<std::uint64_t> seqs;
  for (const auto& m : messages) {
    if (m.topic != topic)
      continue;
    const auto j = nlohmann::json::parse(m.payload);
    for (const auto& s : j.at("samples"))
      seqs.push_back(s.at(0).get<std::uint64_t>());
  }
  return seqs;
}

// The last health message received on `topic`, parsed.
inline nlohmann::json last_json(const std::vector<Received>& messages, const std::string& topic) {
  nlohmann::json last;
  for (const auto& m : messages)
    if (m.topic == topic)
      last = nlohmann::json::parse(m.payload);
  return last;
}

}  // namespace accelcal::test
