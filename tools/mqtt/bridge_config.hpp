// accelcal-mqtt's configuration (config/accelcal-mqtt.toml documents every key): where the
// daemon's socket is, which broker to use and how, what to publish and at what rate.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace accelcal::mqtt {

struct DaemonConfig {
  std::string socket = "/run/accelcald/accelcald.sock";
  double reconnect_max_s = 2.0;  // back-off ceiling when the daemon is away
};

struct BrokerConfig {
  std::string host = "127.0.0.1";
  int port = 1883;
  std::string protocol = "v5";  // "v5" (falls back to 3.1.1 if the broker refuses) or "v311"
  int keepalive_s = 30;
  std::string client_id;         // "" : accelcal-<board_id>
  std::string credentials_file;  // "" : anonymous; else a 0600 TOML file (username, password)
  bool tls = false;
  std::string ca_file;    // with tls: the CA that signed the broker's certificate
  std::string cert_file;  // with tls: client certificate (optional, with key_file)
  std::string key_file;
  double reconnect_min_s = 0.25;  // back-off: first retry delay, doubled up to reconnect_max_s
  double reconnect_max_s = 2.0;
  double connect_timeout_s = 10.0;  // no CONNACK by then: drop the attempt and retry
  int max_inflight = 16;            // messages handed to the broker and not yet acknowledged
};

struct Credentials {
  std::string username;
  std::string password;
};

struct TopicConfig {
  std::string prefix = "accelcal";
  std::string board_id;  // "" : the host name
};

struct SamplesConfig {
  std::string mode = "batch";  // "batch": every sample; "mean": one mean per period; "off"
  double rate_hz = 10.0;       // messages per second
  int max_batch = 200;         // samples per message at most (a full batch goes out early)
  int queue_messages = 600;    // sample messages held while the broker is away (oldest dropped)
  int qos = 1;
};

struct HealthConfig {
  double interval_s = 10.0;  // period of the retained health message and of ?STATUS refreshes
};

struct CommandConfig {
  bool enable = false;  // subscribe to <prefix>/<board>/command (needs an authenticated broker)
};

struct HomeAssistantConfig {
  bool enable = false;
  std::string discovery_prefix = "homeassistant";
};

struct GpsdConfig {
  bool enable = false;
  std::string address = "127.0.0.1";  // loopback only
  int port = 2947;
  int max_clients = 8;
  double rate_hz = 0.0;                       // ATT objects per second; 0: every sample
  std::size_t max_buffer_bytes = 256 * 1024;  // per client; a slower client loses lines
};

struct BridgeConfig {
  std::string source;  // the file read, for messages
  DaemonConfig daemon;
  BrokerConfig broker;
  TopicConfig topics;
  SamplesConfig samples;
  HealthConfig health;
  CommandConfig command;
  HomeAssistantConfig homeassistant;
  GpsdConfig gpsd;
  std::string log_level = "info";
};

// Reads and validates a configuration file. Throws accelcal::Error naming file:line:col and
// the key for a syntax error, an unknown key, a wrong type or a value out of range.
BridgeConfig load_config(const std::filesystem::path& file);
// The same from text (tests, -o overrides); `source` names it in messages.
BridgeConfig parse_config(const std::string& text, const std::string& source);

// Reads the credentials file: TOML with `username` and `password`. Refuses (accelcal::Error
// naming the file) a file that its group or others may read or that another user owns.
Credentials load_credentials(const std::filesystem::path& file);

}  // namespace accelcal::mqtt
