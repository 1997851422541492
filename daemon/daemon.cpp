#include "daemon/daemon.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numbers>

#include "accelcal/error.hpp"
#include "accelcal/gravity.hpp"
#include "calib/gyro_calibration.hpp"
#include "daemon/systemd_notify.hpp"
#include "io/calibration_json.hpp"
#include "io/gyro_calibration_json.hpp"
#include "io/utc_time.hpp"
#include "protocol/sample_time.hpp"
#include "sensor/clock.hpp"

namespace accelcal::daemon {

namespace {

// Nominal g -> m/s^2 when there is no calibration: the reading scaled, "calibrated": false.
constexpr double kNominalScale = kStandardGravity;

calib::RefineOptions refine_options(const Config& c) {
  calib::RefineOptions o;
  o.distinct_angle_deg = c.calibration.distinct_angle_deg;
  o.temp_bucket_c = c.health.refine_temp_bucket_c;
  o.min_improvement = c.health.refine_min_improvement;
  o.max_predicted_error_mg = c.calibration.max_predicted_error_mg;
  return o;
}

}  // namespace

Daemon::Daemon(Config config, DaemonOptions options)
    : config_(std::move(config)),
      options_(std::move(options)),
      signals_({SIGTERM, SIGINT, SIGHUP}),
      health_(config_.health.check) {
  ::signal(SIGPIPE, SIG_IGN);
  loop_.add_fd(
      signals_.fd(), EPOLLIN, [this](std::uint32_t) { on_signal(); }, "signals");

  store_.emplace(config_.calibration.state_directory,
                 static_cast<std::size_t>(config_.calibration.history));
  hold_store_.emplace(store_->directory());
  gyro_rad_s_per_count_ =
      calib::nominal_gyro_scale(GyroUnits::kCounts, config_.sensor.gyro_range_dps);

  SessionHooks hooks;
  hooks.progress = [this](const protocol::CalProgress& p) {
    if (server_)
      server_->broadcast(p);
  };
  hooks.result = [this](const protocol::CalResult& r) {
    if (server_)
      server_->broadcast(r);
    broadcast_status(r.reason);
  };
  hooks.state_changed = [this](SessionState) {
    broadcast_status(std::nullopt);
    systemd::notify_status(state_summary());
  };
  hooks.started = [this] {
    if (refiner_)
      refiner_->discard();  // the session decides the next calibration now
    if (level_capture_)
      end_level_capture("a calibration started");
    if (sensor_ && sensor_->simulated())
      sensor_->simulated()->session_started(asked_hold_s(config_.calibration));
  };
  hooks.ended = [this] {
    health_.restart_window();  // the session's stream is no in-service evidence
    if (sensor_ && sensor_->simulated())
      sensor_->simulated()->session_ended();
  };
  hooks.guidance = [this](const Eigen::Vector3d& up, std::size_t n) {
    if (sensor_ && sensor_->simulated())
      sensor_->simulated()->guidance(up, n);
  };
  hooks.store = [this](const Calibration& solved, const std::optional<GyroCalibration>& gyro) {
    return store(with_carrier_frame(solved), gyro);
  };
  hooks.holds = [this](const std::vector<Orientation>& fresh,
                       const std::vector<calib::KeptHoldVerdict>& verdicts) {
    keep_holds(fresh, verdicts);
  };
  solver_ = std::make_unique<SolverWorker>(loop_);
  session_ = std::make_unique<Session>(config_.calibration, config_.gravity(), std::move(hooks),
                                       session_clock_, *solver_);
  session_->set_gyro(config_.sensor.gyro);  // the sensor's settings hold until a restart
  refine_solver_ = std::make_unique<SolverWorker>(loop_);
  RefinerHooks refine_hooks;
  refine_hooks.kept = [this] {
    std::vector<Orientation> kept;
    for (const auto& k : kept_holds_)
      kept.push_back(k.hold);
    return kept;
  };
  refine_hooks.keep = [this](const Orientation& hold) { return keep_service_hold(hold); };
  refine_hooks.current = [this]() -> const Calibration* {
    return calibration_ ? &*calibration_ : nullptr;
  };
  refine_hooks.store = [this](const Calibration& refined, const std::string& why) {
    return store_refined(refined, why);
  };
  refiner_ = std::make_unique<ServiceRefiner>(
      refine_options(config_), session_solver_options(config_.calibration, config_.gravity()),
      *refine_solver_, std::move(refine_hooks));

  load_stored_calibration();
  load_kept_holds();

  std::optional<int> inherited = systemd::take_listening_socket();
  server_ = std::make_unique<Server>(
      loop_, config_.socket, ACCELCAL_VERSION,
      [this](ClientId id, const protocol::Command& c) { on_command(id, c); }, inherited);
  spdlog::info("listening on {}{}", inherited ? "the socket from systemd" : config_.socket.path,
               config_.socket.group.empty() ? "" : " (group " + config_.socket.group + ")");

  sensor_ = std::make_unique<SensorInput>(
      loop_, config_, [this](const sensor::RawSample& raw, std::int64_t t) { on_sample(raw, t); },
      [this](SensorHealth h, const std::string& m) { on_sensor_health(h, m); });
  session_->set_sensor_identity(sensor_->identity());
  spdlog::info("sensor: {}", sensor_->describe());

  gpio_ = make_gpio_link(
      loop_, config_, *session_, *sensor_, [this](const std::string& m) { report(m); },
      [this](const std::string& source) {
        request_level(std::nullopt, protocol::LevelRequest{}, source);
      });

  if (const auto interval = systemd::watchdog_ping_interval()) {
    loop_.add_fd(
        watchdog_timer_.fd(), EPOLLIN,
        [this](std::uint32_t) {
          watchdog_timer_.consume();
          systemd::notify_watchdog();  // from the loop itself: proves the loop turns
        },
        "watchdog timer");
    watchdog_timer_.arm(*interval, *interval);
  }

  if (!calibration_ && config_.calibration.start_when_uncalibrated)
    session_->request(ControlAction::kStart, "start-up (no stored calibration)");
}

Daemon::~Daemon() {
  gpio_.reset();
  sensor_.reset();
  server_.reset();
  session_.reset();
  solver_.reset();
  loop_.remove_fd(signals_.fd());
  if (loop_.watches(watchdog_timer_.fd()))
    loop_.remove_fd(watchdog_timer_.fd());
}

int Daemon::run() {
  systemd::notify_ready(state_summary());
  loop_.run();
  systemd::notify_stopping();
  spdlog::info("stopping");
  return exit_status_;
}

void Daemon::on_signal() {
  while (const int signo = signals_.consume()) {
    if (signo == SIGHUP) {
      reload();
    } else {
      spdlog::info("signal {}: shutting down", signo == SIGTERM ? "SIGTERM" : "SIGINT");
      loop_.stop();
    }
  }
}

void Daemon::reload() {
  systemd::notify_reloading();
  try {
    Config next = load_config(options_.config_path, options_.overrides);
    if (next.sensor.kind != config_.sensor.kind || next.sensor.bus != config_.sensor.bus ||
        next.socket.path != config_.socket.path)
      report("configuration reloaded; [sensor] and [socket] path changes need a restart");
    server_->update_limits(next.socket);  // first: an unknown group changes nothing
    spdlog::set_level(spdlog::level::from_str(next.logging.level));
    session_->configure(next.calibration, next.gravity());
    refiner_->configure(refine_options(next),
                        session_solver_options(next.calibration, next.gravity()));
    const bool moved = next.calibration.state_directory != config_.calibration.state_directory;
    if (moved) {
      store_.emplace(next.calibration.state_directory,
                     static_cast<std::size_t>(next.calibration.history));
      hold_store_.emplace(store_->directory());
    }
    const auto sensor = config_.sensor;
    const auto sim = config_.sim;
    config_ = std::move(next);
    config_.sensor = sensor;  // the running sensor stays as it was started
    config_.sim = sim;
    health_ = calib::HealthMonitor(config_.health.check);  // set_calibration follows
    health_report_.reset();
    load_stored_calibration();
    if (moved)
      load_kept_holds();
    report("configuration reloaded from " + options_.config_path);
  } catch (const Error& e) {
    report(std::string("reload failed, keeping the running configuration: ") + e.what());
  }
  systemd::notify_ready(state_summary());
}

void Daemon::load_stored_calibration() {
  io::StoreLoadResult loaded = store_->load();
  calibration_note_.reset();
  if (!loaded.error.empty()) {
    calibration_note_ = fmt::format("stored calibration unusable: {}", loaded.error);
  } else if (loaded.calibration && loaded.calibration->input_units != InputUnits::kG) {
    calibration_note_ =
        fmt::format("stored calibration {} is in units \"{}\"; the daemon needs \"g\"",
                    store_->current_path().string(), to_string(loaded.calibration->input_units));
    loaded.calibration.reset();
  } else if (loaded.calibration && loaded.calibration->sensor.range_g > 0 &&
             loaded.calibration->sensor.range_g != config_.sensor.range_g) {
    // The chip's offsets and sensitivities are trimmed per range: another range's calibration
    // does not correct this one (kept on disk for when the range is set back).
    calibration_note_ = fmt::format(
        "stored calibration {} was made at +-{} g; the sensor runs at +-{} g ([sensor] "
        "range_g): calibrate again at this range",
        store_->current_path().string(), loaded.calibration->sensor.range_g,
        config_.sensor.range_g);
    loaded.calibration.reset();
  }
  if (calibration_note_)
    report(*calibration_note_ + "; running uncalibrated");
  if (loaded.calibration)
    spdlog::info("calibration: {} (created {}, predicted error {:.2f} mg)",
                 store_->current_path().string(), loaded.calibration->created_utc,
                 loaded.calibration->quality.predicted_rms_error_mg);
  else if (loaded.error.empty())
    spdlog::info("calibration: none stored in {}; streaming uncalibrated",
                 store_->directory().string());
  use_calibration(std::move(loaded.calibration));
}

void Daemon::load_kept_holds() {
  io::HoldLoadResult loaded = hold_store_->load();
  if (!loaded.error.empty())
    report(
        fmt::format("kept holds unusable: {}; the next session starts without them", loaded.error));
  kept_holds_ = std::move(loaded.holds);
  std::vector<Orientation> kept;
  for (const auto& k : kept_holds_)
    kept.push_back(k.hold);
  if (!kept.empty())
    spdlog::info("kept holds: {} from earlier sessions in {}", kept.size(),
                 hold_store_->path().string());
  session_->set_kept_holds(std::move(kept));
}

void Daemon::keep_holds(const std::vector<Orientation>& fresh,
                        const std::vector<calib::KeptHoldVerdict>& verdicts) {
  std::vector<io::KeptHold> next;
  for (const auto& v : verdicts) {
    if (v.used && v.index < kept_holds_.size())
      next.push_back(kept_holds_[v.index]);
  }
  const std::string now = io::utc_timestamp();
  for (const auto& o : fresh) {
    if (std::isfinite(o.temp_c))  // a hold without a temperature cannot be pooled later
      next.push_back(io::KeptHold{o, now});
  }
  const auto dropped = std::count_if(verdicts.begin(), verdicts.end(),
                                     [](const calib::KeptHoldVerdict& v) { return !v.used; });
  try {
    hold_store_->save(next);
    spdlog::info("kept holds: {} in {} ({} new, {} dropped, at most {})",
                 std::min(next.size(), io::HoldStore::kMaxKeptHolds), hold_store_->path().string(),
                 fresh.size(), dropped, io::HoldStore::kMaxKeptHolds);
  } catch (const Error& e) {
    report(std::string("could not keep the session's holds: ") + e.what());
    return;
  }
  load_kept_holds();
}

std::string Daemon::keep_service_hold(const Orientation& hold) {
  if (!std::isfinite(hold.temp_c))
    return "the window has no temperature";
  std::vector<io::KeptHold> next = kept_holds_;
  next.push_back(io::KeptHold{hold, io::utc_timestamp()});
  try {
    hold_store_->save(next);
  } catch (const Error& e) {
    return e.what();
  }
  load_kept_holds();
  return {};
}

Calibration Daemon::with_carrier_frame(Calibration cal) const {
  // The mounting did not change, and the solver's frame is the chip's own (its x axis and xy
  // plane) every time.
  if (!cal.alignment && calibration_ && calibration_->alignment)
    cal.alignment = calibration_->alignment;
  return cal;
}

std::string Daemon::store_refined(const Calibration& refined, const std::string& why) {
  Calibration cal = with_carrier_frame(refined);
  cal.created_utc = io::utc_timestamp();
  cal.sensor = sensor_->identity();
  if (std::string error = store(cal, std::nullopt); !error.empty())
    return error;
  report("calibration refined in service: " + why +
         "; the one it replaced is history entry 1 (?RESTORE to undo)");
  return {};
}

void Daemon::load_gyro_calibration() {
  gyro_calibration_.reset();
  if (!calibration_ || !config_.sensor.gyro)
    return;
  try {
    gyro_calibration_ = io::load_gyro_calibration(store_->current_path());
  } catch (const Error& e) {
    spdlog::warn("calibration: the gyro object is unusable ({}); gyro at the nominal scale",
                 e.what());
    return;
  }
  if (gyro_calibration_ && gyro_calibration_->input_units == GyroUnits::kRaw) {
    spdlog::warn("calibration: the gyro object is in raw units; gyro at the nominal scale");
    gyro_calibration_.reset();
  }
  if (gyro_calibration_)
    spdlog::info("calibration: gyro correction in {} (residual {:.3f} deg rms)",
                 to_string(gyro_calibration_->input_units),
                 gyro_calibration_->quality.residual_rms_deg);
}

void Daemon::use_calibration(std::optional<Calibration> cal) {
  calibration_ = std::move(cal);
  load_gyro_calibration();
  still_.restart();  // the published frame changed
  corrector_ = calibration_ ? calib::Corrector(*calibration_) : calib::Corrector();
  health_.set_calibration(calibration_);
  health_report_.reset();  // a verdict on the previous calibration says nothing of this one
  session_->set_calibrated(calibration_.has_value());
}

std::string Daemon::store(const Calibration& cal, const std::optional<GyroCalibration>& gyro) {
  try {
    if (gyro) {
      store_->replace(cal, *gyro, io::QualityGate::kPassed);
    } else {
      const io::ReplaceOutcome outcome = store_->replace(cal, io::QualityGate::kPassed);
      if (outcome.gyro_kept)
        spdlog::info("calibration: the stored gyro calibration is kept (not solved this session)");
      if (!outcome.gyro_dropped.empty())
        report(
            fmt::format("the stored gyro calibration could not be kept ({}); it stays in the "
                        "history",
                        outcome.gyro_dropped));
    }
  } catch (const Error& e) {
    return e.what();
  }
  use_calibration(cal);
  calibration_note_.reset();
  spdlog::info("calibration stored in {}", store_->current_path().string());
  return {};
}

protocol::History Daemon::history() const {
  protocol::History h;
  for (const io::HistoryEntry& e : store_->history()) {
    protocol::HistoryItem item;
    item.number = e.number;
    item.path = e.path.string();
    if (!e.error.empty()) {
      item.error = e.error;
    } else {
      if (!e.summary.created_utc.empty())
        item.created_utc = e.summary.created_utc;
      item.predicted_error_mg = e.summary.predicted_rms_error_mg;  // +inf is left out
      item.residual_rms_mg = e.summary.residual_rms_mg;
      item.orientations = e.summary.orientations;
      item.temp_c = e.summary.temp_c;
    }
    h.entries.push_back(std::move(item));
  }
  return h;
}

protocol::Message Daemon::restore(std::uint64_t number, const std::string& source) {
  // A session's result would replace the restored calibration a moment later, unasked.
  if (session_->state() != SessionState::kStreaming)
    return protocol::ErrorMessage{fmt::format(
        "refused: a calibration session is {}; ?CANCEL; it or wait for its end, then restore",
        to_string(session_->state()))};
  Calibration restored;
  try {
    restored = store_->restore(static_cast<std::size_t>(number));
  } catch (const Error& e) {
    return protocol::ErrorMessage{std::string("restore failed, nothing changed: ") + e.what()};
  }
  use_calibration(restored);
  calibration_note_.reset();
  const std::string text =
      fmt::format("{}: history entry {} restored (created {}); the one it replaced is entry 1",
                  source, number, restored.created_utc.empty() ? "?" : restored.created_utc);
  spdlog::info("calibration: {}", text);
  broadcast_status(text);
  return status();
}

void Daemon::on_sample(const sensor::RawSample& raw, std::int64_t t_mono_ns) {
  const Sample s = sensor::to_sample(raw);  // nominal g
  // Samples the driver lost just before this one (its sequence jumped).
  const std::uint64_t lost = have_sample_ && raw.seq > last_seq_ + 1 ? raw.seq - last_seq_ - 1 : 0;
  last_seq_ = raw.seq;
  std::optional<Eigen::Vector3d> gyro_counts;
  Eigen::Vector3d gyro_nominal = Eigen::Vector3d::Zero();  // rad/s at the nominal scale
  Eigen::Vector3d gyro_w = Eigen::Vector3d::Zero();        // rad/s, corrected when calibrated
  if (raw.has_gyro && config_.sensor.gyro) {
    gyro_counts = Eigen::Vector3d(raw.gyro_counts[0], raw.gyro_counts[1], raw.gyro_counts[2]);
    gyro_nominal = *gyro_counts * gyro_rad_s_per_count_;
    gyro_w = gyro_nominal;
    if (gyro_calibration_) {
      switch (gyro_calibration_->input_units) {
        case GyroUnits::kCounts:
          gyro_w = gyro_calibration_->apply(*gyro_counts);
          break;
        case GyroUnits::kDegPerS:
          gyro_w = gyro_calibration_->apply(gyro_nominal * (180.0 / std::numbers::pi));
          break;
        default:  // rad/s (raw is refused when loaded)
          gyro_w = gyro_calibration_->apply(gyro_nominal);
      }
    }
  }
  if (gyro_counts) {
    const GyroReading reading{gyro_nominal * (180.0 / std::numbers::pi), lost};
    session_->push(s, &reading);
  } else {
    session_->push(s);
  }
  if (config_.health.enabled && session_->state() == SessionState::kStreaming) {
    if (const auto report = health_.push(s, gyro_counts ? &gyro_w : nullptr))
      on_health(*report, t_mono_ns);
  }
  protocol::Sample& out = latest_sample_;
  out.seq = raw.seq;
  out.t_mono_ns = t_mono_ns;
  out.time_unix_s = protocol::wall_time_s(t_mono_ns);
  const Eigen::Vector3d acc =
      calibration_ ? corrector_.apply(s.v, s.temp_c) : Eigen::Vector3d(s.v * kNominalScale);
  if (!acc.allFinite()) {
    // Not JSON, and no value a client can use (the loader bounds M and b, so this is a bug).
    if (refused_samples_++ % 10000 == 0)
      spdlog::error("sample {} refused: its corrected value is not finite ({} refused)", raw.seq,
                    refused_samples_);
    return;
  }
  for (int axis = 0; axis < 3; ++axis) {
    out.acc_mps2[static_cast<std::size_t>(axis)] = acc[axis];
  }
  out.raw_g = protocol::Vector3{s.v.x(), s.v.y(), s.v.z()};
  out.temp_c = s.temp_c;
  if (gyro_counts) {
    out.gyro_rad_s = protocol::Vector3{gyro_w.x(), gyro_w.y(), gyro_w.z()};
    out.gyro_raw_rad_s = protocol::Vector3{gyro_nominal.x(), gyro_nominal.y(), gyro_nominal.z()};
  }
  out.calibrated = calibration_.has_value();
  still_.push(s, acc);
  if (const auto tilt = still_.tilt()) {
    out.roll_deg = tilt->roll_deg;
    out.pitch_deg = tilt->pitch_deg;
  } else {
    out.roll_deg.reset();
    out.pitch_deg.reset();
  }
  if (level_capture_)
    step_level_capture(s.t_s);
  ++samples_;
  have_sample_ = true;
  server_->publish_sample(out);
}

void Daemon::on_health(const calib::HealthReport& r, std::int64_t t_mono_ns) {
  protocol::Health h;
  h.verdict = calib::to_string(r.verdict);
  h.why = r.why;
  h.residual_mg = r.residual_mg;
  h.spread_mg = r.spread_mg;
  if (std::isfinite(r.temp_c))
    h.temp_c = r.temp_c;
  if (calibration_ && std::isfinite(r.predicted_error_mg))
    h.predicted_error_mg = r.predicted_error_mg;
  h.samples = r.samples;
  if (r.rate_mean.allFinite()) {
    const Eigen::Vector3d dps = r.rate_mean * (180.0 / std::numbers::pi);
    h.gyro_bias_dps = protocol::Vector3{dps.x(), dps.y(), dps.z()};
  }
  h.time_unix_s = protocol::wall_time_s(t_mono_ns);
  const bool changed = !health_report_ || health_report_->verdict != h.verdict;
  health_report_ = h;
  if (changed) {
    if (r.verdict == calib::HealthVerdict::kOk)
      spdlog::info("health: ok: {}", h.why);
    else
      spdlog::warn("health: {}: {}", h.verdict, h.why);
  }
  server_->broadcast(h);
  if (config_.health.refine)
    refiner_->on_window(r);
}

void Daemon::on_sensor_health(SensorHealth health, const std::string& message) {
  const std::string text = fmt::format("sensor {}: {}", to_string(health), message);
  if (health == SensorHealth::kLost && level_capture_)
    end_level_capture("the sensor was lost: " + message);
  if (health == SensorHealth::kLost)
    spdlog::warn("{}", text);
  else
    spdlog::info("{}", text);
  broadcast_status(text);
  systemd::notify_status(state_summary());
}

void Daemon::report(const std::string& message) {
  spdlog::warn("{}", message);
  broadcast_status(message);
}

void Daemon::on_command(ClientId client, const protocol::Command& command) {
  using protocol::CommandKind;
  const std::string source = fmt::format("socket client {}", client);
  switch (command.kind) {
    case CommandKind::kPoll:
      if (have_sample_)
        server_->send(client, latest_sample_);
      else
        server_->send(client, protocol::ErrorMessage{"no sample yet: the sensor is " +
                                                     std::string(to_string(sensor_->health()))});
      return;
    case CommandKind::kStatus:
      server_->send(client, status());
      return;
    case CommandKind::kCalibration: {
      protocol::CalibrationInfo info;
      if (calibration_) {
        info.calibration = *calibration_;
        info.path = store_->current_path().string();
      }
      server_->send(client, info);
      return;
    }
    case CommandKind::kHistory:
      server_->send(client, history());
      return;
    case CommandKind::kRestore:
      server_->send(client, restore(command.restore_number, source));
      return;
    case CommandKind::kCalibrate:
    case CommandKind::kFinish:
    case CommandKind::kCancel: {
      const ControlAction action = command.kind == CommandKind::kCalibrate ? ControlAction::kStart
                                   : command.kind == CommandKind::kFinish  ? ControlAction::kFinish
                                                                           : ControlAction::kCancel;
      const ControlOutcome outcome = session_->request(action, source);
      if (outcome.accepted)
        server_->send(client, status());
      else
        server_->send(client, protocol::ErrorMessage{outcome.message});
      return;
    }
    case CommandKind::kLevel:
      request_level(client, command.level, source);
      return;
    case CommandKind::kWatch:
      return;  // handled by the server
  }
}

void Daemon::request_level(std::optional<ClientId> client, const protocol::LevelRequest& request,
                           const std::string& source) {
  using Step = protocol::LevelRequest::Step;
  const auto refuse = [&](const std::string& why) {
    const std::string text = "level refused: " + why;
    spdlog::info("{}: {}", source, text);
    if (client)
      server_->send(*client, protocol::ErrorMessage{text});
    else
      report(fmt::format("{}: {}", source, text));
  };
  if (session_->state() != SessionState::kStreaming)
    return refuse(fmt::format("a calibration is {} (finish or cancel it first)",
                              to_string(session_->state())));
  if (level_capture_)
    return refuse("a level is already being recorded (" + level_capture_->source + ")");
  if (!calibration_)
    return refuse(
        "no calibration stored: calibrate first (the carrier's frame is stored with the "
        "calibration)");
  if (request.step == Step::kClear) {
    if (!calibration_->alignment)
      return refuse("no alignment stored, nothing to clear");
    const LevelOutcome outcome = apply_level(*calibration_, request, {}, "");
    if (const std::string error = store(*outcome.calibration, std::nullopt); !error.empty())
      return refuse("cannot store: " + error);
    const std::string text = "level cleared: acceleration is published in the chip's frame";
    if (client)
      server_->send(*client, protocol::Level{"cleared", text, {}, {}, {}});
    spdlog::info("{}: {}", source, text);
    broadcast_status(fmt::format("{}: {}", source, text));
    return;
  }
  if (request.step == Step::kHeading && !calibration_->alignment)
    return refuse("no level stored: rest the carrier level and run level first, then the heading");
  level_capture_ = LevelCapture{client, request, source, std::nullopt};
  still_.restart_longest();
  const std::string text = fmt::format(
      "waiting for the carrier to hold still for {:g} s ({}, within {:g} s)",
      config_.calibration.level_still_s,
      request.step == Step::kLevel ? "resting level"
                                   : fmt::format("its {} end raised", to_string(request.raised)),
      config_.calibration.level_timeout_s);
  spdlog::info("{}: {}", source, text);
  if (client)
    server_->send(*client, protocol::Level{"waiting", text, {}, {}, {}});
}

void Daemon::step_level_capture(double t_s) {
  LevelCapture& capture = *level_capture_;
  if (!capture.start_t_s)
    capture.start_t_s = t_s;
  const double need_s = config_.calibration.level_still_s;
  if (const auto mean = still_.mean(); mean && still_.still_s() >= need_s) {
    const LevelOutcome outcome =
        apply_level(*calibration_, capture.request, *mean, io::utc_timestamp());
    if (!outcome.calibration)
      return end_level_capture(outcome.refusal);
    if (const std::string error = store(*outcome.calibration, std::nullopt); !error.empty())
      return end_level_capture("cannot store: " + error);
    const MountAngles m = mount_angles(calibration_->alignment->rotation);
    const std::string text = "level stored: " + describe_alignment(*calibration_->alignment) +
                             "; " + "acceleration is published in the carrier's frame";
    spdlog::info("{}: {}", capture.source, text);
    if (capture.client)
      server_->send(*capture.client,
                    protocol::Level{"stored", text, m.roll_deg, m.pitch_deg, m.yaw_deg});
    const std::string source = capture.source;
    level_capture_.reset();
    broadcast_status(fmt::format("{}: {}", source, text));
    return;
  }
  if (t_s - *capture.start_t_s > config_.calibration.level_timeout_s)
    end_level_capture(fmt::format(
        "the carrier is moving: it did not hold still for {:g} s within {:g} s (longest still "
        "stretch {:.1f} s); rest it and try again",
        need_s, config_.calibration.level_timeout_s, still_.longest_still_s()));
}

void Daemon::end_level_capture(const std::string& refusal) {
  LevelCapture capture = std::move(*level_capture_);
  level_capture_.reset();
  const std::string text = "level refused: " + refusal;
  spdlog::info("{}: {}", capture.source, text);
  if (capture.client)
    server_->send(*capture.client, protocol::ErrorMessage{text});
  report(fmt::format("{}: {}", capture.source, text));
}

protocol::Status Daemon::status() const {
  protocol::Status s;
  s.state = to_string(session_->state());
  s.sensor = sensor_ ? to_string(sensor_->health()) : "starting";
  s.sensor_kind = config_.sensor.kind;
  s.calibrated = calibration_.has_value();
  s.rate_hz = sensor_ ? sensor_->rate_hz() : config_.sensor.rate_hz;
  s.samples = samples_;
  if (sensor_) {
    s.sensor_errors = sensor_->counters().bad_transfers;
    s.sensor_resets = sensor_->counters().resets;
    for (const auto& [name, value] : sensor::named_counters(sensor_->counters()))
      s.driver.emplace_back(name, value);
  }
  s.clients = server_ ? server_->client_count() : 0;
  if (server_)
    s.server = server_->named_counters();
  s.server.emplace_back("internal_errors", loop_.callback_failures());
  if (calibration_) {
    s.predicted_error_mg = calibration_->quality.predicted_rms_error_mg;
    s.calibration_created_utc = calibration_->created_utc;
  }
  s.calibration_note = calibration_note_;
  s.message = last_message_;
  s.health = health_report_;
  return s;
}

void Daemon::broadcast_status(std::optional<std::string> message) {
  if (message)
    last_message_ = message;
  if (server_) {
    protocol::Status s = status();
    s.message = message;
    server_->broadcast(s);
  }
}

std::string Daemon::state_summary() const {
  return fmt::format("{}, sensor {}, {}", to_string(session_->state()),
                     sensor_ ? to_string(sensor_->health()) : "starting",
                     calibration_ ? "calibrated" : "uncalibrated");
}

}  // namespace accelcal::daemon
