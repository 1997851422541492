// A real MQTT subscriber for tests, on libmosquitto (its own network thread): subscribes to a
// filter at QoS 1 with a persistent session (so a broker restart loses nothing queued for it)
// and records every message with its arrival time.
#pragma once

#include <mosquitto.h>

#include <chrono>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace accelcal::test {

struct Received {
  std::string topic;
  std::string payload;
  bool retained = false;
  std::chrono::steady_clock::time_point at;
};

struct SubscriberOptions {
  std::string client_id = "accelcal-test-subscriber";
  bool persistent = true;  // clean_session false
  std::string username, password;
  std::string ca_file;  // non-empty: TLS
};

// A subscriber with a clean session (sees only what comes after it connects, and retained).
inline SubscriberOptions transient(std::string client_id, std::string username = "",
                                   std::string password = "", std::string ca_file = "") {
  SubscriberOptions o;
  o.client_id = std::move(client_id);
  o.persistent = false;
  o.username = std::move(username);
  o.password = std::move(password);
  o.ca_file = std::move(ca_file);
  return o;
}

class MqttSubscriber {
 public:
  MqttSubscriber(int port, std::string filter, SubscriberOptions options = {})
      : filter_(std::move(filter)) {
    mosquitto_lib_init();
    mosq_ = mosquitto_new(options.client_id.c_str(), !options.persistent, this);
    if (mosq_ == nullptr)
      throw std::runtime_error("mosquitto_new failed");
    mosquitto_int_option(mosq_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311);
    if (!options.username.empty())
      mosquitto_username_pw_set(mosq_, options.username.c_str(), options.password.c_str());
    if (!options.ca_file.empty())
      mosquitto_tls_set(mosq_, options.ca_file.c_str(), nullptr, nullptr, nullptr, nullptr);
    mosquitto_connect_callback_set(mosq_, [](mosquitto* m, void* self, int rc) {
      auto* s = static_cast<MqttSubscriber*>(self);
      if (rc == 0)
        mosquitto_subscribe(m, nullptr, s->filter_.c_str(), 1);
      std::lock_guard lock(s->mutex_);
      s->connack_ = rc;
    });
    mosquitto_message_callback_set(mosq_, [](mosquitto*, void* self, const mosquitto_message* m) {
      auto* s = static_cast<MqttSubscriber*>(self);
      std::lock_guard lock(s->mutex_);
      s->messages_.push_back({m->topic,
                              std::string(static_cast<const char*>(m->payload),
                                          static_cast<std::size_t>(m->payloadlen)),
                              m->retain, std::chrono::steady_clock::now()});
    });
    mosquitto_reconnect_delay_set(mosq_, 1, 1, false);
    mosquitto_connect_async(mosq_, "127.0.0.1", port, 10);
    mosquitto_loop_start(mosq_);
  }
  MqttSubscriber(const MqttSubscriber&) = delete;
  MqttSubscriber& operator=(const MqttSubscriber&) = delete;
  ~MqttSubscriber() {
    mosquitto_disconnect(mosq_);
    mosquitto_loop_stop(mosq_, true);
    mosquitto_destroy(mosq_);
    mosquitto_lib_cleanup();
  }

  std::vector<Received> messages() const {
    std::lock_guard lock(mutex_);
    return messages_;
  }
  std::optional<int> connack() const {
    std::lock_guard lock(mutex_);
    return connack_;
  }

  // Waits until some message satisfies `pred`; the first such one.
  std::optional<Received> wait_for(const std::function<bool(const Received&)>& pred,
                                   std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::size_t seen = 0;
    do {
      {
        std::lock_guard lock(mutex_);
        for (; seen < messages_.size(); ++seen)
          if (pred(messages_[seen]))
            return messages_[seen];
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    } while (std::chrono::steady_clock::now() < deadline);
    return std::nullopt;
  }
  std::optional<Received> wait_for_topic(const std::string& topic,
                                         std::chrono::milliseconds timeout) const {
    return wait_for([&](const Received& r) { return r.topic == topic; }, timeout);
  }

 private:
  std::string filter_;
  mosquitto* mosq_ = nullptr;
  mutable std::mutex mutex_;
  std::vector<Received> messages_;
  std::optional<int> connack_;
};

}  // namespace accelcal::test
