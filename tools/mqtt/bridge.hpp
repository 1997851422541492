// accelcal-mqtt's whole process: one poll loop over accelcald's socket, the broker's socket,
// the gpsd listener and a signalfd. The daemon's objects become MQTT messages (status,
// calibration, health retained; events; sample batches or means) that wait in a bounded
// PublishQueue while the broker is away. Single-threaded, so nothing here needs a lock.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "accelcal/unique_fd.hpp"
#include "bridge_config.hpp"
#include "daemon_link.hpp"
#include "gpsd_server.hpp"
#include "mqtt_link.hpp"
#include "publish_queue.hpp"
#include "sample_batcher.hpp"
#include "topic_names.hpp"

namespace accelcal::mqtt {

struct BridgeCounters {
  std::uint64_t samples_in = 0;
  std::uint64_t sensor_gap_samples = 0;  // seq gaps: samples the daemon's sensor lost
  std::uint64_t samples_published = 0;   // acknowledged by the broker (QoS 1) or sent (QoS 0)
  std::uint64_t sample_messages_published = 0;
  std::uint64_t messages_resent = 0;  // not acknowledged on a connection that broke
  std::uint64_t commands_accepted = 0;
  std::uint64_t commands_ignored = 0;
};

class Bridge {
 public:
  Bridge(BridgeConfig config, std::optional<Credentials> credentials);
  ~Bridge();

  // Runs until SIGTERM/SIGINT (returns 0) or the broker refuses the login (returns 1, after
  // logging why).
  int run();

 private:
  using Clock = std::chrono::steady_clock;

  // daemon side
  void on_daemon_connected(const protocol::Version& version);
  void on_daemon_lost(const std::string& why);
  void on_sample(const protocol::Sample& sample);
  void on_status(const protocol::Status& status, const std::string& line);
  void on_calibration(const std::string& line);
  void on_progress(const protocol::CalProgress& progress);
  void on_result(const protocol::CalResult& result);
  void on_daemon_error(const std::string& message);

  // broker side
  void on_broker_connected();
  void on_broker_disconnected();
  void on_published(int mid);
  void on_command(const std::string& topic, const std::string& payload);

  void push_event(const std::string& name, nlohmann::json detail = nlohmann::json::object());
  void push_health();
  void push_discovery();
  void queue_batch(BatchMessage batch);
  void drain();
  void shutdown();
  Clock::time_point next_deadline() const;

  BridgeConfig config_;
  TopicNames topics_;
  PublishQueue queue_;
  std::unique_ptr<MqttLink> link_;
  std::unique_ptr<DaemonLink> daemon_;
  std::unique_ptr<GpsdServer> gpsd_;
  std::optional<SampleBatcher> batcher_;
  UniqueFd signals_;

  // Messages handed to libmosquitto and not yet acknowledged, by message id, with the order
  // they were sent in (re-queued in that order when the connection breaks). Bounded by
  // [broker] max_inflight.
  struct InFlight {
    OutMessage message;
    std::uint64_t order = 0;
  };
  std::unordered_map<int, InFlight> inflight_;
  std::uint64_t sent_ = 0;
  std::unordered_set<int> early_acks_;  // acknowledged before mosquitto_publish returned

  BridgeCounters counters_;
  std::optional<protocol::Status> last_status_;
  std::optional<std::uint64_t> last_seq_;
  nlohmann::json daemon_health_;
  bool command_pending_ = false;
  Clock::time_point next_flush_{};
  Clock::time_point next_health_{};
};

}  // namespace accelcal::mqtt
