#include "mqtt_link.hpp"

#include <fmt/format.h>
#include <mosquitto.h>
#include <mqtt_protocol.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "accelcal/error.hpp"

namespace accelcal::mqtt {

namespace {

// libmosquitto's process-wide set-up (OpenSSL, sockets), once.
void init_library() {
  static const struct Library {
    Library() { mosquitto_lib_init(); }
    ~Library() { mosquitto_lib_cleanup(); }
  } library;
}

bool login_refused(int protocol, int rc) {
  if (protocol == MQTT_PROTOCOL_V5)
    return rc == MQTT_RC_BAD_USERNAME_OR_PASSWORD || rc == MQTT_RC_NOT_AUTHORIZED;
  return rc == CONNACK_REFUSED_BAD_USERNAME_PASSWORD || rc == CONNACK_REFUSED_NOT_AUTHORIZED;
}

std::string connack_text(int protocol, int rc) {
  return protocol == MQTT_PROTOCOL_V5 ? mosquitto_reason_string(rc) : mosquitto_connack_string(rc);
}

std::string error_text(int rc) {
  if (rc == MOSQ_ERR_ERRNO)
    return std::strerror(errno);
  return mosquitto_strerror(rc);
}

void check_readable(const std::string& key, const std::string& file) {
  if (!file.empty() && ::access(file.c_str(), R_OK) != 0)
    throw SystemError(file, fmt::format("[broker] {} cannot be read", key), errno);
}

}  // namespace

MqttLink::MqttLink(const BrokerConfig& config, std::optional<Credentials> credentials,
                   LastWill will, LinkCallbacks callbacks)
    : config_(config),
      credentials_(std::move(credentials)),
      will_(std::move(will)),
      callbacks_(std::move(callbacks)),
      mosq_(nullptr, mosquitto_destroy),
      backoff_(seconds(config.reconnect_min_s), seconds(config.reconnect_max_s)),
      protocol_(config.protocol == "v5" ? MQTT_PROTOCOL_V5 : MQTT_PROTOCOL_V311) {
  init_library();
  create_client();
}

MqttLink::~MqttLink() {
  if (connected_) {
    attempting_ = connected_ = false;   // on_disconnect, called from inside, has nothing to do
    mosquitto_disconnect(mosq_.get());  // a clean DISCONNECT: the broker drops the will
  }
}

std::string MqttLink::endpoint() const {
  return fmt::format("mqtt{}://{}:{}", config_.tls ? "s" : "", config_.host, config_.port);
}

void MqttLink::create_client() {
  mosq_.reset(mosquitto_new(config_.client_id.c_str(), true, this));
  if (!mosq_)
    throw SystemError(endpoint(), "cannot create the MQTT client", errno);
  stale_client_ = false;
  mosquitto* m = mosq_.get();
  mosquitto_int_option(m, MOSQ_OPT_PROTOCOL_VERSION, protocol_);
  mosquitto_int_option(m, MOSQ_OPT_TCP_NODELAY, 1);
  mosquitto_connect_callback_set(m, &MqttLink::on_connect);
  mosquitto_disconnect_callback_set(m, &MqttLink::on_disconnect);
  mosquitto_publish_callback_set(m, &MqttLink::on_publish);
  mosquitto_message_callback_set(m, &MqttLink::on_message);
  if (credentials_) {
    const int rc = mosquitto_username_pw_set(m, credentials_->username.c_str(),
                                             credentials_->password.c_str());
    if (rc != MOSQ_ERR_SUCCESS)
      throw Error(endpoint(), "cannot set the user name: " + error_text(rc));
  }
  if (config_.tls) {
    check_readable("ca_file", config_.ca_file);
    check_readable("cert_file", config_.cert_file);
    check_readable("key_file", config_.key_file);
    const int rc =
        mosquitto_tls_set(m, config_.ca_file.c_str(), nullptr,
                          config_.cert_file.empty() ? nullptr : config_.cert_file.c_str(),
                          config_.key_file.empty() ? nullptr : config_.key_file.c_str(), nullptr);
    if (rc != MOSQ_ERR_SUCCESS)
      throw Error(endpoint(),
                  "TLS set-up failed (ca_file, cert_file, key_file): " + error_text(rc));
  }
  const int rc = mosquitto_will_set(m, will_.topic.c_str(), static_cast<int>(will_.payload.size()),
                                    will_.payload.data(), 1, true);
  if (rc != MOSQ_ERR_SUCCESS)
    throw Error(endpoint(),
                fmt::format("last will on '{}' refused: {}", will_.topic, error_text(rc)));
}

int MqttLink::fd() const {
  return attempting_ ? mosquitto_socket(mosq_.get()) : -1;
}

bool MqttLink::wants_write() const {
  return attempting_ && mosquitto_want_write(mosq_.get());
}

void MqttLink::after_io(int rc, const char* what) {
  if (rc != MOSQ_ERR_SUCCESS && attempting_)
    lost(fmt::format("{}: {}", what, error_text(rc)));
}

void MqttLink::handle_readable() {
  if (attempting_)
    after_io(mosquitto_loop_read(mosq_.get(), 1), "read");
}

void MqttLink::handle_writable() {
  if (attempting_)
    after_io(mosquitto_loop_write(mosq_.get(), 1), "write");
}

void MqttLink::start_attempt(Clock::time_point now) {
  if (stale_client_)
    create_client();  // here, not in lost(): that may run inside one of the client's callbacks
  const int rc =
      mosquitto_connect_async(mosq_.get(), config_.host.c_str(), config_.port, config_.keepalive_s);
  if (rc != MOSQ_ERR_SUCCESS) {
    const std::string why = error_text(rc);
    if (why != last_failure_)
      spdlog::warn("{}: cannot connect: {}; retrying with back-off", endpoint(), why);
    last_failure_ = why;
    next_attempt_ = now + backoff_.next();
    return;
  }
  attempting_ = true;
  attempt_deadline_ = now + seconds(config_.connect_timeout_s);
  next_misc_ = now + std::chrono::seconds(1);
}

void MqttLink::tick(Clock::time_point now) {
  if (fatal_)
    return;
  if (!attempting_) {
    if (now >= next_attempt_)
      start_attempt(now);
    return;
  }
  if (!connected_ && now >= attempt_deadline_) {
    lost(fmt::format("no CONNACK within {} s", config_.connect_timeout_s));
    return;
  }
  if (now >= next_misc_) {
    next_misc_ = now + std::chrono::seconds(1);
    after_io(mosquitto_loop_misc(mosq_.get()), "keepalive");
  }
}

MqttLink::Clock::time_point MqttLink::next_deadline() const {
  if (fatal_)
    return Clock::time_point::max();
  if (!attempting_)
    return next_attempt_;
  return connected_ ? next_misc_ : std::min(next_misc_, attempt_deadline_);
}

void MqttLink::lost(const std::string& why) {
  const bool was_connected = connected_;
  const bool had_socket = attempting_;
  // Cleared first: mosquitto_disconnect calls on_disconnect from inside, which must not come
  // back here.
  attempting_ = false;
  connected_ = false;
  if (had_socket) {
    mosquitto_disconnect(mosq_.get());
    stale_client_ = true;
  }
  next_attempt_ = Clock::now() + backoff_.next();
  if (had_socket && callbacks_.disconnected)
    callbacks_.disconnected();
  if (was_connected) {
    ++losses_;
    spdlog::warn("{}: connection lost ({}); reconnecting", endpoint(), why);
  } else if (why != last_failure_) {
    spdlog::warn("{}: connection attempt failed ({}); retrying with back-off", endpoint(), why);
  }
  last_failure_ = why;
}

void MqttLink::on_connect(mosquitto*, void* self_ptr, int rc) {
  auto* self = static_cast<MqttLink*>(self_ptr);
  if (rc == 0) {
    self->connected_ = true;
    self->backoff_.reset();
    self->last_failure_.clear();
    ++self->connects_;
    spdlog::info("{}: connected (MQTT {}{})", self->endpoint(),
                 self->protocol_ == MQTT_PROTOCOL_V5 ? "5" : "3.1.1",
                 self->credentials_ ? ", user " + self->credentials_->username : "");
    if (self->callbacks_.connected)
      self->callbacks_.connected();
    return;
  }
  const std::string text = connack_text(self->protocol_, rc);
  if (login_refused(self->protocol_, rc)) {
    self->fatal_ = fmt::format(
        "{}: the broker refused the login{}: {}", self->endpoint(),
        self->credentials_ ? " of user '" + self->credentials_->username + "'" : " (anonymous)",
        text);
  } else if (self->protocol_ == MQTT_PROTOCOL_V5 && (rc == MQTT_RC_UNSUPPORTED_PROTOCOL_VERSION ||
                                                     rc == CONNACK_REFUSED_PROTOCOL_VERSION)) {
    spdlog::info("{}: the broker has no MQTT 5; using 3.1.1", self->endpoint());
    self->protocol_ = MQTT_PROTOCOL_V311;
    mosquitto_int_option(self->mosq_.get(), MOSQ_OPT_PROTOCOL_VERSION, self->protocol_);
  }
  self->lost("refused: " + text);
}

void MqttLink::on_disconnect(mosquitto*, void* self_ptr, int rc) {
  auto* self = static_cast<MqttLink*>(self_ptr);
  if (self->attempting_)
    self->lost(rc == 0 ? "disconnected" : error_text(rc));
}

void MqttLink::on_publish(mosquitto*, void* self_ptr, int mid) {
  auto* self = static_cast<MqttLink*>(self_ptr);
  if (self->callbacks_.published)
    self->callbacks_.published(mid);
}

void MqttLink::on_message(mosquitto*, void* self_ptr, const mosquitto_message* message) {
  auto* self = static_cast<MqttLink*>(self_ptr);
  if (self->callbacks_.message && message->topic != nullptr) {
    std::string payload(static_cast<const char*>(message->payload),
                        static_cast<std::size_t>(std::max(0, message->payloadlen)));
    self->callbacks_.message(message->topic, payload);
  }
}

std::optional<int> MqttLink::publish(const OutMessage& message) {
  if (!connected_)
    return std::nullopt;
  int mid = 0;
  const int rc = mosquitto_publish(mosq_.get(), &mid, message.topic.c_str(),
                                   static_cast<int>(message.payload.size()), message.payload.data(),
                                   message.qos, message.retain);
  if (rc != MOSQ_ERR_SUCCESS) {
    if (rc == MOSQ_ERR_NO_CONN || rc == MOSQ_ERR_CONN_LOST)
      lost(error_text(rc));
    else
      spdlog::warn("{}: publish on '{}' refused: {}", endpoint(), message.topic, error_text(rc));
    return std::nullopt;
  }
  return mid;
}

void MqttLink::subscribe(const std::string& topic, int qos) {
  const int rc = mosquitto_subscribe(mosq_.get(), nullptr, topic.c_str(), qos);
  if (rc != MOSQ_ERR_SUCCESS)
    spdlog::warn("{}: cannot subscribe to '{}': {}", endpoint(), topic, error_text(rc));
}

}  // namespace accelcal::mqtt
