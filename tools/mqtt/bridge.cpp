#include "bridge.hpp"

#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/signalfd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <thread>
#include <vector>

#include "accelcal/error.hpp"
#include "gpsd_server.hpp"

namespace accelcal::mqtt {

namespace {

constexpr int kControlQos = 1;  // state and events are never sent at QoS 0
constexpr auto kMaxPollWait = std::chrono::milliseconds(1000);
constexpr auto kShutdownFlush = std::chrono::milliseconds(1500);
// The loop runs at most this often: at 1 kHz the daemon writes a sample a millisecond, and
// waking for each costs more than the rest of the bridge. The socket holds what comes
// meanwhile (5 samples at 1 kHz; the daemon queues 512 per client).
constexpr auto kMinLoopPeriod = std::chrono::milliseconds(5);

double wall_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string lowercase_trimmed(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (!std::isspace(static_cast<unsigned char>(c)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

}  // namespace

Bridge::Bridge(BridgeConfig config, std::optional<Credentials> credentials)
    : config_(std::move(config)),
      topics_(config_.topics.prefix, config_.topics.board_id),
      queue_(static_cast<std::size_t>(config_.samples.queue_messages)) {
  sigset_t mask;
  sigemptyset(&mask);
  sigaddset(&mask, SIGTERM);
  sigaddset(&mask, SIGINT);
  sigprocmask(SIG_BLOCK, &mask, nullptr);
  signals_.reset(::signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC));
  if (!signals_)
    throw SystemError("signalfd", "cannot watch SIGTERM/SIGINT", errno);
  ::signal(SIGPIPE, SIG_IGN);

  if (config_.samples.mode != "off")
    batcher_.emplace(config_.samples.mode == "mean" ? BatchMode::kMean : BatchMode::kBatch,
                     static_cast<std::size_t>(config_.samples.max_batch));
  if (config_.gpsd.enable)
    gpsd_ = std::make_unique<GpsdServer>(config_.gpsd, config_.topics.board_id);

  LinkCallbacks lc;
  lc.connected = [this] { on_broker_connected(); };
  lc.disconnected = [this] { on_broker_disconnected(); };
  lc.published = [this](int mid) { on_published(mid); };
  lc.message = [this](const std::string& t, const std::string& p) { on_command(t, p); };
  link_ = std::make_unique<MqttLink>(config_.broker, std::move(credentials),
                                     LastWill{topics_.online(), "false"}, std::move(lc));

  DaemonCallbacks dc;
  dc.connected = [this](const protocol::Version& v) { on_daemon_connected(v); };
  dc.lost = [this](const std::string& why) { on_daemon_lost(why); };
  dc.sample = [this](const protocol::Sample& s) { on_sample(s); };
  dc.status = [this](const protocol::Status& s, const std::string& l) { on_status(s, l); };
  dc.calibration = [this](const protocol::CalibrationInfo&, const std::string& l) {
    on_calibration(l);
  };
  dc.progress = [this](const protocol::CalProgress& p) { on_progress(p); };
  dc.result = [this](const protocol::CalResult& r) { on_result(r); };
  dc.health = [this](const nlohmann::json& h) {
    daemon_health_ = h;
    push_health();
  };
  dc.error = [this](const std::string& m) { on_daemon_error(m); };
  daemon_ = std::make_unique<DaemonLink>(config_.daemon, std::move(dc));
}

Bridge::~Bridge() = default;

// ---- daemon side ----

void Bridge::on_daemon_connected(const protocol::Version& version) {
  push_event("daemon_connected", {{"release", version.release}});
}

void Bridge::on_daemon_lost(const std::string& why) {
  if (batcher_)
    if (auto batch = batcher_->flush())
      queue_batch(std::move(*batch));
  last_seq_.reset();
  push_event("daemon_lost", {{"reason", why}});
  push_health();
}

void Bridge::on_sample(const protocol::Sample& sample) {
  ++counters_.samples_in;
  if (last_seq_ && sample.seq > *last_seq_ + 1)
    counters_.sensor_gap_samples += sample.seq - *last_seq_ - 1;
  last_seq_ = sample.seq;
  if (gpsd_)
    gpsd_->publish(sample);
  if (batcher_)
    if (auto batch = batcher_->add(sample))
      queue_batch(std::move(*batch));
}

void Bridge::on_status(const protocol::Status& status, const std::string& line) {
  if (command_pending_) {
    command_pending_ = false;
    ++counters_.commands_accepted;
  }
  if (last_status_) {
    if (status.sensor == "lost" && last_status_->sensor != "lost")
      push_event("sensor_lost", status.message ? nlohmann::json{{"message", *status.message}}
                                               : nlohmann::json::object());
    else if (status.sensor == "ok" && last_status_->sensor == "lost")
      push_event("sensor_back");
    // A stored calibration appeared or changed: the retained calibration follows it.
    if (status.calibration_created_utc != last_status_->calibration_created_utc)
      daemon_->send(protocol::command_of(protocol::CommandKind::kCalibration));
  }
  last_status_ = status;
  queue_.push_retained({topics_.status(), line, kControlQos, true, 0});
}

void Bridge::on_calibration(const std::string& line) {
  queue_.push_retained({topics_.calibration(), line, kControlQos, true, 0});
}

void Bridge::on_progress(const protocol::CalProgress& progress) {
  if (progress.event == "started")
    push_event("calibration_started", {{"min_orientations", progress.min_orientations}});
}

void Bridge::on_result(const protocol::CalResult& result) {
  const bool cancelled = result.reason.rfind("cancelled", 0) == 0;
  nlohmann::json detail{{"reason", result.reason}};
  if (result.calibration.is_object() && result.calibration.contains("predicted_error_mg"))
    detail["predicted_error_mg"] = result.calibration["predicted_error_mg"];
  push_event(result.accepted ? "calibration_finished"
                             : (cancelled ? "calibration_cancelled" : "calibration_rejected"),
             std::move(detail));
  daemon_->send(protocol::command_of(protocol::CommandKind::kCalibration));
}

void Bridge::on_daemon_error(const std::string& message) {
  spdlog::warn("accelcald: {}", message);
  if (command_pending_) {
    command_pending_ = false;
    push_event("command_refused", {{"message", message}});
  }
}

// ---- broker side ----

void Bridge::on_broker_connected() {
  // The retained state is published again on every connection: a broker restarted without
  // persistence has lost it.
  queue_.push_retained({topics_.online(), "true", kControlQos, true, 0});
  daemon_->send(protocol::command_of(protocol::CommandKind::kStatus));
  daemon_->send(protocol::command_of(protocol::CommandKind::kCalibration));
  push_health();
  if (config_.homeassistant.enable)
    push_discovery();
  if (config_.command.enable)
    link_->subscribe(topics_.command(), kControlQos);
}

void Bridge::on_broker_disconnected() {
  // Nothing sent on the broken connection will be acknowledged: back to the front of the
  // queue, in the order sent (the broker may have some of them: a subscriber can see a batch
  // twice, never miss one).
  std::vector<InFlight> unacknowledged;
  for (auto& [mid, entry] : inflight_)
    unacknowledged.push_back(std::move(entry));
  inflight_.clear();
  early_acks_.clear();
  std::sort(unacknowledged.begin(), unacknowledged.end(),
            [](const InFlight& a, const InFlight& b) { return a.order > b.order; });
  for (auto& entry : unacknowledged)
    queue_.requeue(std::move(entry.message));
  counters_.messages_resent += unacknowledged.size();
}

void Bridge::on_published(int mid) {
  auto it = inflight_.find(mid);
  if (it == inflight_.end()) {
    early_acks_.insert(mid);
    return;
  }
  if (it->second.message.samples > 0) {
    counters_.samples_published += it->second.message.samples;
    ++counters_.sample_messages_published;
  }
  inflight_.erase(it);
}

void Bridge::on_command(const std::string& topic, const std::string& payload) {
  if (topic != topics_.command())
    return;
  std::string word = lowercase_trimmed(payload);
  if (auto j = nlohmann::json::parse(payload, nullptr, false);
      !j.is_discarded() && j.is_object() && j.contains("command") && j["command"].is_string())
    word = lowercase_trimmed(j["command"].get<std::string>());
  std::optional<protocol::CommandKind> kind;
  if (word == "start" || word == "calibrate")
    kind = protocol::CommandKind::kCalibrate;
  else if (word == "finish")
    kind = protocol::CommandKind::kFinish;
  else if (word == "cancel")
    kind = protocol::CommandKind::kCancel;
  if (!kind) {
    ++counters_.commands_ignored;
    std::string shown = payload.substr(0, 40);
    for (char& c : shown)
      if (!std::isprint(static_cast<unsigned char>(c)))
        c = '?';
    spdlog::warn("{}: ignored a command message '{}' ({} bytes): expected start, finish or cancel",
                 topic, shown, payload.size());
    return;
  }
  spdlog::info("{}: {} -> ?{};", topic, word, protocol::command_name(*kind));
  if (daemon_->send(protocol::command_of(*kind)))
    command_pending_ = true;
  else
    push_event("command_refused", {{"message", "accelcald is not connected"}});
}

// ---- messages ----

void Bridge::push_event(const std::string& name, nlohmann::json detail) {
  detail["event"] = name;
  detail["time"] = wall_now();
  queue_.push_event({topics_.event(), detail.dump(), kControlQos, false, 0});
}

void Bridge::push_health() {
  const auto& q = queue_.counters();
  nlohmann::json h{
      {"time", wall_now()},
      {"daemon", daemon_->connected() ? "connected" : "lost"},
      {"daemon_connects", daemon_->connects()},
      {"broker_connects", link_->connects()},
      {"broker_losses", link_->connection_losses()},
      {"samples_in", counters_.samples_in},
      {"sensor_gap_samples", counters_.sensor_gap_samples},
      {"samples_published", counters_.samples_published},
      {"samples_dropped", q.samples_dropped},
      {"messages_resent", counters_.messages_resent},
      {"sample_messages_dropped", q.sample_messages_dropped},
      {"events_dropped", q.events_dropped},
      {"queued_sample_messages", queue_.sample_messages()},
      {"inflight", inflight_.size()},
      {"commands_accepted", counters_.commands_accepted},
      {"commands_ignored", counters_.commands_ignored},
  };
  if (gpsd_) {
    h["gpsd_clients"] = gpsd_->clients();
    h["gpsd_lines_dropped"] = gpsd_->lines_dropped();
  }
  if (!daemon_health_.is_null())
    h["daemon_health"] = daemon_health_;
  queue_.push_retained({topics_.health(), h.dump(), kControlQos, true, 0});
}

void Bridge::push_discovery() {
  const std::string node = "accelcal_" + topics_.board_id();
  const nlohmann::json device{{"identifiers", {node}},
                              {"name", "accelcal " + topics_.board_id()},
                              {"manufacturer", "accelcal"},
                              {"model", "MPU6050 accelerometer"}};
  auto publish = [&](const std::string& component, const std::string& object, nlohmann::json c) {
    c["unique_id"] = node + "_" + object;
    c["object_id"] = node + "_" + object;
    c["device"] = device;
    c["availability_topic"] = topics_.online();
    c["payload_available"] = "true";
    c["payload_not_available"] = "false";
    queue_.push_retained({config_.homeassistant.discovery_prefix + "/" + component + "/" + node +
                              "/" + object + "/config",
                          c.dump(), kControlQos, true, 0});
  };
  if (batcher_) {
    const std::string state = config_.samples.mode == "mean" ? topics_.mean() : topics_.samples();
    const char* axes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      publish("sensor", std::string("acc_") + axes[i],
              {{"name", std::string("Acceleration ") + axes[i]},
               {"state_topic", state},
               {"value_template", "{{ value_json.mean[" + std::to_string(i) + "] }}"},
               {"unit_of_measurement", "m/s²"},
               {"state_class", "measurement"}});
    }
    publish("sensor", "tilt",
            {{"name", "Tilt"},
             {"state_topic", state},
             {"value_template", "{{ value_json.tilt_deg }}"},
             {"unit_of_measurement", "°"},
             {"state_class", "measurement"}});
  }
  publish("sensor", "state",
          {{"name", "State"},
           {"state_topic", topics_.status()},
           {"value_template", "{{ value_json.state }}"}});
  publish("binary_sensor", "calibrated",
          {{"name", "Calibrated"},
           {"state_topic", topics_.status()},
           {"value_template", "{{ 'ON' if value_json.calibrated else 'OFF' }}"}});
  publish("sensor", "predicted_error",
          {{"name", "Predicted error"},
           {"state_topic", topics_.status()},
           {"value_template", "{{ value_json.predicted_error_mg | default(none) }}"},
           {"unit_of_measurement", "mg"}});
}

void Bridge::queue_batch(BatchMessage batch) {
  const std::string& topic = config_.samples.mode == "mean" ? topics_.mean() : topics_.samples();
  queue_.push_samples({topic, std::move(batch.payload), config_.samples.qos, false, batch.samples});
}

void Bridge::drain() {
  while (link_->connected() &&
         inflight_.size() < static_cast<std::size_t>(config_.broker.max_inflight)) {
    const OutMessage* message = queue_.front();
    if (message == nullptr)
      return;
    auto mid = link_->publish(*message);
    if (!mid)
      return;  // not connected any more, or refused: kept for the next connection
    inflight_[*mid] = {*message, ++sent_};
    queue_.pop_front();
    if (early_acks_.erase(*mid) > 0)
      on_published(*mid);
  }
}

Bridge::Clock::time_point Bridge::next_deadline() const {
  auto t = std::min({link_->next_deadline(), daemon_->next_deadline(), next_health_});
  if (batcher_)
    t = std::min(t, next_flush_);
  return t;
}

void Bridge::shutdown() {
  if (!link_->connected())
    return;
  // A clean DISCONNECT makes the broker discard the will: say offline first.
  queue_.push_retained({topics_.online(), "false", kControlQos, true, 0});
  const auto deadline = Clock::now() + kShutdownFlush;
  while (link_->connected() && Clock::now() < deadline) {
    drain();
    const bool offline_sent = queue_.state_messages() == 0 && inflight_.empty();
    if (offline_sent)
      return;
    pollfd p{link_->fd(), static_cast<short>(POLLIN | (link_->wants_write() ? POLLOUT : 0)), 0};
    if (p.fd < 0 || ::poll(&p, 1, 50) < 0)
      return;
    if (p.revents & POLLIN)
      link_->handle_readable();
    if (p.revents & POLLOUT)
      link_->handle_writable();
  }
}

int Bridge::run() {
  const auto period = seconds(1.0 / config_.samples.rate_hz);
  const auto health_period = seconds(config_.health.interval_s);
  auto now = Clock::now();
  next_flush_ = now + period;
  next_health_ = now + health_period;
  std::vector<pollfd> fds;
  auto last_wake = Clock::now();
  for (;;) {
    std::this_thread::sleep_until(last_wake + kMinLoopPeriod);
    now = last_wake = Clock::now();
    daemon_->tick(now);
    link_->tick(now);
    if (link_->fatal_error()) {
      spdlog::critical("{}", *link_->fatal_error());
      return 1;
    }
    if (batcher_ && now >= next_flush_) {
      if (auto batch = batcher_->flush())
        queue_batch(std::move(*batch));
      next_flush_ += period;
      if (next_flush_ <= now)
        next_flush_ = now + period;  // the loop stalled: do not burst to catch up
    }
    if (now >= next_health_) {
      push_health();
      daemon_->send(
          protocol::command_of(protocol::CommandKind::kStatus));  // refreshes the retained status
      next_health_ = now + health_period;
    }
    drain();

    fds.clear();
    fds.push_back({signals_.get(), POLLIN, 0});
    fds.push_back({daemon_->fd(), POLLIN, 0});
    fds.push_back(
        {link_->fd(), static_cast<short>(POLLIN | (link_->wants_write() ? POLLOUT : 0)), 0});
    if (gpsd_)
      gpsd_->collect(fds);
    const auto wait = std::clamp(
        std::chrono::duration_cast<std::chrono::milliseconds>(next_deadline() - Clock::now()) +
            std::chrono::milliseconds(1),
        std::chrono::milliseconds(0), kMaxPollWait);
    if (::poll(fds.data(), fds.size(), static_cast<int>(wait.count())) < 0) {
      if (errno == EINTR)
        continue;
      throw SystemError("poll", "the bridge's event loop failed", errno);
    }
    if (fds[0].revents & POLLIN) {
      signalfd_siginfo info{};
      [[maybe_unused]] auto n = ::read(signals_.get(), &info, sizeof info);
      spdlog::info("signal {}: stopping", info.ssi_signo);
      if (batcher_)
        if (auto batch = batcher_->flush())
          queue_batch(std::move(*batch));
      shutdown();
      return 0;
    }
    if (fds[1].fd >= 0 && fds[1].revents != 0)
      daemon_->handle_readable();
    if (fds[2].fd >= 0 && fds[2].fd == link_->fd()) {
      if (fds[2].revents & (POLLIN | POLLHUP | POLLERR))
        link_->handle_readable();
      if ((fds[2].revents & POLLOUT) && link_->fd() >= 0)
        link_->handle_writable();
    }
    if (gpsd_)
      gpsd_->handle(fds.data() + 3, fds.size() - 3);
  }
}

}  // namespace accelcal::mqtt
