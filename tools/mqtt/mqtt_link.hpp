// The bridge's connection to the MQTT broker, on libmosquitto driven from the bridge's own
// poll loop (mosquitto_socket / loop_read / loop_write / loop_misc): no extra thread, and
// libmosquitto never holds more than the bridge hands it (max_inflight), so the only queue
// that can grow is the bridge's bounded PublishQueue. Each connection gets a fresh libmosquitto
// client, so nothing of a broken connection is re-sent behind the bridge's back: the bridge
// re-queues what was not acknowledged. Reconnects with back-off; a broker that refuses the
// login is fatal (a wrong password does not get better by retrying).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "backoff.hpp"
#include "bridge_config.hpp"
#include "publish_queue.hpp"

struct mosquitto;
struct mosquitto_message;

namespace accelcal::mqtt {

struct LinkCallbacks {
  std::function<void()> connected;  // CONNACK accepted
  // The connection broke (or an attempt failed): messages not acknowledged will never be.
  std::function<void()> disconnected;
  std::function<void(int mid)> published;                               // PUBACK (QoS 0: sent)
  std::function<void(const std::string&, const std::string&)> message;  // topic, payload
};

struct LastWill {
  std::string topic;
  std::string payload;
};

class MqttLink {
 public:
  using Clock = std::chrono::steady_clock;

  MqttLink(const BrokerConfig& config, std::optional<Credentials> credentials, LastWill will,
           LinkCallbacks callbacks);
  ~MqttLink();
  MqttLink(const MqttLink&) = delete;
  MqttLink& operator=(const MqttLink&) = delete;

  // Poll loop integration: the socket (-1 while there is none), whether it wants POLLOUT.
  int fd() const;
  bool wants_write() const;
  void handle_readable();
  void handle_writable();
  // Starts a connection attempt when one is due, keeps the connection alive, gives up an
  // attempt that got no CONNACK in time. Call at least at next_deadline().
  void tick(Clock::time_point now);
  Clock::time_point next_deadline() const;

  bool connected() const { return connected_; }
  // Hands one message to libmosquitto; its message id, or nullopt when not connected or it
  // refused (the caller keeps the message).
  std::optional<int> publish(const OutMessage& message);
  void subscribe(const std::string& topic, int qos);

  // Set once the broker refused the login (bad user name or password, not authorized).
  const std::optional<std::string>& fatal_error() const { return fatal_; }
  std::uint64_t connects() const { return connects_; }
  std::uint64_t connection_losses() const { return losses_; }
  std::string endpoint() const;

 private:
  static void on_connect(mosquitto*, void* self, int rc);
  static void on_disconnect(mosquitto*, void* self, int rc);
  static void on_publish(mosquitto*, void* self, int mid);
  static void on_message(mosquitto*, void* self, const mosquitto_message* message);

  void create_client();
  void start_attempt(Clock::time_point now);
  void lost(const std::string& why);
  void after_io(int rc, const char* what);

  BrokerConfig config_;
  std::optional<Credentials> credentials_;
  LastWill will_;
  LinkCallbacks callbacks_;
  std::unique_ptr<mosquitto, void (*)(mosquitto*)> mosq_;
  Backoff backoff_;
  int protocol_;             // MQTT_PROTOCOL_V5 or MQTT_PROTOCOL_V311
  bool attempting_ = false;  // a socket exists (connecting or connected)
  bool connected_ = false;
  bool stale_client_ = false;  // the client of a broken connection: replaced before the next
  Clock::time_point next_attempt_{};
  Clock::time_point attempt_deadline_{};
  Clock::time_point next_misc_{};
  std::optional<std::string> fatal_;
  std::uint64_t connects_ = 0;
  std::uint64_t losses_ = 0;
  std::string last_failure_;
};

}  // namespace accelcal::mqtt
