// The bridge's connection to accelcald's socket (lib/protocol's Connection and codec): watches
// the stream, asks for STATUS and CALIBRATION on connect, hands each object to a callback,
// and reconnects with back-off when the daemon goes away (restart, upgrade).
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "backoff.hpp"
#include "bridge_config.hpp"
#include "protocol/connection.hpp"

namespace accelcal::mqtt {

struct DaemonCallbacks {
  std::function<void(const protocol::Version&)> connected;
  std::function<void(const std::string& why)> lost;
  std::function<void(const protocol::Sample&)> sample;
  // The decoded object and the daemon's own line (forwarded as the payload).
  std::function<void(const protocol::Status&, const std::string& line)> status;
  std::function<void(const protocol::CalibrationInfo&, const std::string& line)> calibration;
  std::function<void(const protocol::CalProgress&)> progress;
  std::function<void(const protocol::CalResult&)> result;
  std::function<void(const nlohmann::json&)> health;  // the daemon's HEALTH object, if it sends one
  std::function<void(const std::string& message)> error;  // ERROR replies
};

class DaemonLink {
 public:
  using Clock = std::chrono::steady_clock;

  DaemonLink(DaemonConfig config, DaemonCallbacks callbacks);

  int fd() const { return connection_ ? connection_->fd() : -1; }
  bool connected() const { return connection_.has_value(); }
  void handle_readable();
  void tick(Clock::time_point now);  // connects when due
  Clock::time_point next_deadline() const {
    return connection_ ? Clock::time_point::max() : next_attempt_;
  }
  // Sends a command; false when not connected (or the write failed: then it is lost()).
  bool send(const protocol::Command& command);

  std::uint64_t connects() const { return connects_; }
  std::uint64_t undecodable_lines() const { return undecodable_; }

 private:
  void connect(Clock::time_point now);
  void lost(const std::string& why);
  void dispatch(const std::string& line);

  DaemonConfig config_;
  DaemonCallbacks callbacks_;
  std::optional<protocol::Connection> connection_;
  Backoff backoff_;
  Clock::time_point next_attempt_{};
  bool greeted_ = false;
  std::uint64_t connects_ = 0;
  std::uint64_t undecodable_ = 0;
  std::string last_failure_;
};

}  // namespace accelcal::mqtt
