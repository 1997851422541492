#include "daemon_link.hpp"

#include <spdlog/spdlog.h>

#include <variant>

#include "accelcal/error.hpp"
#include "protocol/codec.hpp"
#include "protocol/sample_time.hpp"

namespace accelcal::mqtt {

namespace {
// Lines handled per readable event before the loop looks at its other sockets.
constexpr int kMaxLinesPerRead = 4096;
}  // namespace

DaemonLink::DaemonLink(DaemonConfig config, DaemonCallbacks callbacks)
    : config_(std::move(config)),
      callbacks_(std::move(callbacks)),
      backoff_(std::chrono::milliseconds(50), seconds(config_.reconnect_max_s)) {}

void DaemonLink::tick(Clock::time_point now) {
  if (!connection_ && now >= next_attempt_)
    connect(now);
}

void DaemonLink::connect(Clock::time_point now) {
  try {
    connection_ = protocol::Connection::connect(config_.socket);
  } catch (const Error& e) {
    if (e.what() != last_failure_)
      spdlog::warn("{}; retrying with back-off", e.what());
    last_failure_ = e.what();
    next_attempt_ = now + backoff_.next();
    return;
  }
  greeted_ = false;  // ?WATCH follows VERSION: its record version depends on the daemon's
}

void DaemonLink::lost(const std::string& why) {
  const bool was_greeted = greeted_;
  connection_.reset();
  greeted_ = false;
  next_attempt_ = Clock::now() + backoff_.next();
  last_failure_.clear();
  spdlog::warn("accelcald {}: {}; reconnecting", config_.socket, why);
  if (was_greeted && callbacks_.lost)
    callbacks_.lost(why);
}

bool DaemonLink::send(const protocol::Command& command) {
  if (!connection_)
    return false;
  try {
    connection_->send(command);
    return true;
  } catch (const Error& e) {
    lost(e.what());
    return false;
  }
}

void DaemonLink::handle_readable() {
  for (int i = 0; i < kMaxLinesPerRead && connection_; ++i) {
    std::optional<protocol::Connection::RawItem> item;
    try {
      item = connection_->read_raw(std::chrono::milliseconds(0));
    } catch (const Error& e) {
      lost(e.what());
      return;
    }
    if (!item)
      return;
    if (auto* sample = std::get_if<protocol::Sample>(&*item)) {
      // A record has no wall clock: computed as the daemon does, on the same host.
      sample->time_unix_s = protocol::wall_time_s(sample->t_mono_ns);
      if (callbacks_.sample)
        callbacks_.sample(*sample);
    } else {
      dispatch(std::get<std::string>(*item));
    }
  }
}

void DaemonLink::dispatch(const std::string& line) {
  // HEALTH is forwarded as the daemon wrote it, whether or not this build's codec knows it.
  if (line.find("\"class\":\"HEALTH\"") != std::string::npos) {
    auto health = nlohmann::json::parse(line, nullptr, false);
    if (!health.is_discarded() && health.is_object() && callbacks_.health)
      callbacks_.health(health);
    return;
  }
  protocol::Message message;
  try {
    message = protocol::decode(line);
  } catch (const Error& e) {
    if (++undecodable_ <= 10)  // a newer daemon's classes: say so, but not for every line
      spdlog::info("accelcald sent an object this bridge does not know ({}); ignored", e.what());
    return;
  }
  if (auto* s = std::get_if<protocol::Sample>(&message)) {
    if (callbacks_.sample)
      callbacks_.sample(*s);
  } else if (auto* v = std::get_if<protocol::Version>(&message)) {
    protocol::Command watch = protocol::command_of(protocol::CommandKind::kWatch);
    watch.watch.enable = true;
    // Samples as binary records: at 1 kHz, parsing a JSON SAMPLE line each millisecond was most
    // of the bridge's CPU (docs/performance.md, mqtt). Every other object stays a JSON line.
    // ACS2 (with the gyro) from a 1.6 daemon on.
    watch.watch.binary = protocol::record_version_for(*v);
    if (!send(watch) || !send(protocol::command_of(protocol::CommandKind::kStatus)) ||
        !send(protocol::command_of(protocol::CommandKind::kCalibration)))
      return;  // lost() said so; not yet greeted, so nobody hears of a connection
    greeted_ = true;
    backoff_.reset();
    ++connects_;
    spdlog::info("accelcald {}: connected (release {}, protocol {}.{})", config_.socket, v->release,
                 v->proto_major, v->proto_minor);
    if (callbacks_.connected)
      callbacks_.connected(*v);
  } else if (auto* st = std::get_if<protocol::Status>(&message)) {
    if (callbacks_.status)
      callbacks_.status(*st, line);
  } else if (auto* c = std::get_if<protocol::CalibrationInfo>(&message)) {
    if (callbacks_.calibration)
      callbacks_.calibration(*c, line);
  } else if (auto* p = std::get_if<protocol::CalProgress>(&message)) {
    if (callbacks_.progress)
      callbacks_.progress(*p);
  } else if (auto* r = std::get_if<protocol::CalResult>(&message)) {
    if (callbacks_.result)
      callbacks_.result(*r);
  } else if (auto* err = std::get_if<protocol::ErrorMessage>(&message)) {
    if (callbacks_.error)
      callbacks_.error(err->message);
  } else if (auto* o = std::get_if<protocol::Overflow>(&message)) {
    spdlog::warn("accelcald dropped {} samples for this bridge ({} in all): it read too slowly",
                 o->dropped, o->total_dropped);
  }
}

}  // namespace accelcal::mqtt
