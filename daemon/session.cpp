#include "daemon/session.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "accelcal/error.hpp"
#include "io/calibration_json.hpp"
#include "io/gyro_calibration_json.hpp"
#include "io/utc_time.hpp"

namespace accelcal::daemon {

namespace {

constexpr double kHoldReportInterval_s = 0.25;
constexpr auto kTransientIndication = std::chrono::seconds(3);

protocol::Vector3 to_array(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// The figure the target and max_predicted_error_mg compare, at the reference temperature: over
// the directions a tilt-limited carrier can reach (it never points the others up, and there
// the error of what it cannot see stays large), else over all directions.
double gated_predicted_mg(const Calibration& cal) {
  return cal.predicted_rms_error_reachable_mg(std::numeric_limits<double>::quiet_NaN());
}

// "0.42 mg" or, tilt-limited, "0.42 mg over the directions within 15 deg of rest (90 % below
// 0.70 mg; 9.1 mg over all)".
std::string describe_predicted(const Calibration& cal) {
  if (!cal.reachable)
    return fmt::format("{:.2f} mg", cal.quality.predicted_rms_error_mg);
  const double bound = cal.reachable->predicted_bound_mg;
  return fmt::format(
      "{:.2f} mg over the directions within {:g} deg of rest ({}{:.2f} mg over all)",
      cal.reachable->predicted_rms_error_mg, cal.reachable->tilt_deg,
      std::isfinite(bound) ? fmt::format("90 % below {:.2f} mg; ", bound) : std::string(),
      cal.quality.predicted_rms_error_mg);
}

}  // namespace

std::string describe_direction(const Eigen::Vector3d& up) {
  if (!(up.norm() > 0.0))
    return "unknown";
  const Eigen::Vector3d u = up.normalized();
  static constexpr std::array<char, 3> kAxis{'X', 'Y', 'Z'};
  std::string axes;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(u[axis]) >= 0.3)
      axes += fmt::format("{}{}", u[axis] > 0 ? '+' : '-', kAxis[static_cast<std::size_t>(axis)]);
  }
  return fmt::format("{} up (x {:+.2f} y {:+.2f} z {:+.2f})", axes, u.x(), u.y(), u.z());
}

Session::Session(const CalibrationConfig& config, double gravity_mps2, SessionHooks hooks,
                 SessionClock& clock, SessionSolver& solver)
    : config_(config), gravity_mps2_(gravity_mps2), hooks_(std::move(hooks)), worker_(solver) {
  worker_.set_result_handler([this](SolveOutcome outcome) { on_solved(std::move(outcome)); });
  timeout_timer_ = clock.make_timer("session timeout", [this] {
    if (state_ == SessionState::kCalibrating)
      finish("timer", fmt::format("timeout after {:.0f} s", config_.timeout_s));
  });
  indicator_timer_ = clock.make_timer("indicator timer", [this] {
    transient_.reset();
    update_indicator();
  });
}

Session::~Session() {
  worker_.set_result_handler({});
}

void Session::configure(const CalibrationConfig& config, double gravity_mps2) {
  config_ = config;
  gravity_mps2_ = gravity_mps2;
}

void Session::set_calibrated(bool calibrated) {
  calibrated_ = calibrated;
  update_indicator();
}

calib::SolverOptions session_solver_options(const CalibrationConfig& config, double gravity_mps2) {
  calib::SolverOptions options;
  options.model = model_from_string(config.model).value_or(Model::kAuto);
  options.gravity_mps2 = gravity_mps2;
  options.units = InputUnits::kG;
  options.max_residual_rms_mg = config.max_residual_rms_mg;
  options.distinct_angle_deg = config.distinct_angle_deg;  // the gate counts at this angle
  // The carrier's resting up is the first hold's (reachable_up zero): a session starts at rest.
  options.reachable_tilt_deg = config.reachable_tilt_deg;
  return options;
}

calib::SolverOptions Session::solver_options() const {
  return session_solver_options(config_, gravity_mps2_);
}

ControlOutcome Session::request(ControlAction action, std::string_view source) {
  const ControlRule rule = control_rule(state_, action);
  ControlOutcome outcome;
  switch (rule.effect) {
    case ControlEffect::kStart:
      outcome = start(source);
      break;
    case ControlEffect::kFinish:
      outcome = finish(source, "finished by " + std::string(source));
      break;
    case ControlEffect::kCancel:
      outcome = cancel(source, "cancelled by " + std::string(source));
      break;
    case ControlEffect::kRefuse:
      outcome = {false, std::string("refused: ") + rule.refusal};
      break;
  }
  notice(source, outcome.message);
  return outcome;
}

void Session::notice(std::string_view source, const std::string& message) {
  spdlog::info("{}: {}", source, message);
  protocol::CalProgress p = progress_base("notice");
  p.message = fmt::format("{}: {}", source, message);
  if (hooks_.progress)
    hooks_.progress(p);
}

ControlOutcome Session::start(std::string_view /*source*/) {
  calib::DetectorOptions detector_options;
  detector_options.min_hold_s = config_.still_s;
  detector_.emplace(detector_options);
  set_.emplace(calib::OrientationSetOptions{.max_angle_deg = config_.distinct_angle_deg});
  solve_set_.emplace(calib::OrientationSetOptions{.max_angle_deg = kSolveMergeAngleDeg});
  have_start_t_ = false;
  latest_.reset();
  latest_kept_.clear();
  solved_orientations_ = 0;
  resolve_pending_ = false;
  wanted_job_ = 0;
  last_hold_fraction_ = -1.0;
  was_still_ = false;
  transient_.reset();
  gyro_.reset();
  gyro_off_.clear();
  gyro_losses_.clear();
  gyro_last_hold_end_ = 0;
  gyro_next_number_ = 0;
  if (record_gyro_) {
    gyro_.emplace();
    gyro_->options.units = GyroUnits::kDegPerS;
  }
  timeout_timer_->arm(std::chrono::nanoseconds(static_cast<std::int64_t>(config_.timeout_s * 1e9)));
  set_state(SessionState::kCalibrating);
  if (hooks_.started)
    hooks_.started();
  protocol::CalProgress started = progress_base("started");
  if (config_.reachable_tilt_deg > 0.0 && asked_hold_s(config_) > config_.still_s)
    started.message = fmt::format(
        "a carrier that tilts at most {:g} deg: hold each pose still for {:g} s (small tilts see "
        "the level offsets weakly)",
        config_.reachable_tilt_deg, asked_hold_s(config_));
  publish(started);
  return {true, "calibration started: hold the sensor still in one orientation after another"};
}

void Session::push(const Sample& sample, const GyroReading* gyro) {
  if (state_ != SessionState::kCalibrating)
    return;
  if (!have_start_t_) {
    start_t_s_ = sample.t_s;
    have_start_t_ = true;
  }
  last_t_s_ = sample.t_s;
  if (gyro_)
    record_gyro(sample, gyro);  // before the detector: the same index in both streams
  if (auto segment = detector_->push(sample))
    on_segment(*segment);
  if (state_ != SessionState::kCalibrating)
    return;
  if (sample.t_s - start_t_s_ > config_.timeout_s) {
    finish("timer", fmt::format("timeout after {:.0f} s", config_.timeout_s));
    return;
  }
  // Hold progress, at most every kHoldReportInterval_s, and once when the sensor moves again.
  const calib::HoldProgress hold = detector_->progress();
  if (hold.still != was_still_) {
    was_still_ = hold.still;
    update_indicator();
  }
  const bool due = sample.t_s - last_hold_report_t_s_ >= kHoldReportInterval_s;
  // Against the hold asked for (longer on a tilt-limited carrier), not the detector's minimum:
  // a hold counts from still_s, but the operator is asked to hold on.
  const double fraction = hold.still ? std::min(1.0, hold.kept_s / asked_hold_s(config_)) : 0.0;
  if (due && (hold.still || last_hold_fraction_ > 0.0) && fraction != last_hold_fraction_) {
    last_hold_report_t_s_ = sample.t_s;
    last_hold_fraction_ = fraction;
    protocol::CalProgress p = progress_base("hold");
    p.hold_progress = last_hold_fraction_;
    publish(p);
  }
}

void Session::record_gyro(const Sample& sample, const GyroReading* gyro) {
  if (gyro == nullptr) {
    stop_gyro("a sample came without the gyro's reading");
    return;
  }
  // The detector skips these without counting them; so does the stream, keeping its indices.
  if (!std::isfinite(sample.t_s) || !sample.v.allFinite() ||
      (!gyro_->t_s.empty() && !(sample.t_s > gyro_->t_s.back())))
    return;
  if (gyro_->t_s.size() >= kMaxGyroSamples) {
    stop_gyro(fmt::format("the session passed {} samples, the most kept for it", kMaxGyroSamples));
    return;
  }
  if (gyro->lost_before > 0)
    gyro_losses_.emplace_back(gyro_->t_s.size(), gyro->lost_before);
  gyro_next_number_ += gyro->lost_before;
  gyro_->sample_number.push_back(gyro_next_number_++);
  gyro_->t_s.push_back(sample.t_s);
  gyro_->rates.push_back(gyro->rate_dps);
}

void Session::stop_gyro(const std::string& why) {
  gyro_.reset();
  gyro_losses_.clear();
  gyro_off_ = why;
  notice("gyro", why + ": this session calibrates the accelerometer only");
}

void Session::add_gyro_hold(const Segment& segment) {
  if (!gyro_)
    return;
  // Samples lost between the previous hold's end and this hold's start fell in the turn.
  const std::size_t first = static_cast<std::size_t>(segment.first_index);
  std::size_t lost = 0;
  for (const auto& [at, samples] : gyro_losses_)
    lost += at > gyro_last_hold_end_ && at <= first ? static_cast<std::size_t>(samples) : 0;
  gyro_->holds.push_back(segment);
  gyro_->lost_before.push_back(lost);
  gyro_last_hold_end_ = first + segment.count;
  if (lost > 0 && gyro_->holds.size() > 1) {
    notice("gyro", fmt::format("samples were lost during the turn to hold {} ({}, a FIFO "
                               "overflow): the gyro solve leaves that turn out",
                               gyro_->holds.size(), lost));
  }
}

void Session::on_segment(const Segment& segment) {
  add_gyro_hold(segment);
  const std::size_t before = set_->size();
  const bool is_new = set_->add(segment);
  solve_set_->add(segment);
  protocol::CalProgress p = progress_base(is_new ? "orientation" : "revisit");
  p.hold_progress = 1.0;
  p.gravity = to_array(set_->direction(set_->last_index()));
  p.message = is_new ? fmt::format("new orientation #{}: {}", set_->size(),
                                   describe_direction(set_->direction(set_->last_index())))
                     : fmt::format("orientation #{} held again (merged)", set_->last_index() + 1);
  publish(p);
  if (set_->size() < before)
    return;  // re-clustered into fewer: nothing new to solve
  if (set_->accepted_count() >= static_cast<std::size_t>(config_.min_orientations)) {
    if (worker_.busy())
      resolve_pending_ = true;
    else
      submit(false);
  }
  if (is_new && set_->size() >= static_cast<std::size_t>(config_.max_orientations))
    finish("session", fmt::format("{} orientations collected (max_orientations)", set_->size()));
}

void Session::submit(bool final) {
  SolveJob job;
  job.id = next_job_id_++;
  job.final = final;
  job.orientations = solve_set_->accepted();
  job.kept = kept_;
  job.options = solver_options();
  if (final && gyro_) {
    job.gyro = std::move(*gyro_);  // the session records nothing more
    gyro_.reset();
  }
  wanted_job_ = job.id;
  resolve_pending_ = false;
  worker_.submit(std::move(job));
}

void Session::on_solved(SolveOutcome outcome) {
  if (outcome.id != wanted_job_ || state_ == SessionState::kStreaming) {
    // A result nobody waits for any more (superseded or cancelled); a pending re-solve may now go.
    if (state_ == SessionState::kCalibrating && resolve_pending_ && !worker_.busy())
      submit(false);
    return;
  }
  if (!outcome.result) {
    spdlog::error("solver: {}", outcome.error);
    if (outcome.final)
      end(protocol::CalResult{false, "solver failed: " + outcome.error, nullptr}, false);
    return;
  }
  spdlog::debug("solved {} orientations in {:.3f} s", outcome.orientations, outcome.seconds);
  if (outcome.final) {
    conclude(*outcome.result, outcome.kept, &outcome);
    return;
  }
  latest_ = *outcome.result;
  latest_kept_ = outcome.kept;
  solved_orientations_ = outcome.orientations;
  const double predicted = gated_predicted_mg(latest_->calibration);
  protocol::CalProgress p = progress_base("solution");
  p.hold_progress = 0.0;
  if (latest_->next_best_direction.norm() > 0.0) {
    p.next_orientation = to_array(latest_->next_best_direction.normalized());
    p.next_hint = describe_direction(latest_->next_best_direction);
  }
  p.message = latest_->accepted ? std::string("running result passes the quality gate")
                                : "running result: " + latest_->reason;
  publish(p);
  if (hooks_.guidance && latest_->next_best_direction.norm() > 0.0)
    hooks_.guidance(latest_->next_best_direction.normalized(), outcome.orientations);
  if (resolve_pending_) {
    submit(false);
    return;
  }
  if (config_.target_error_mg > 0.0 && std::isfinite(predicted) &&
      predicted <= config_.target_error_mg && latest_->accepted) {
    finish("session",
           fmt::format("predicted error {} reached the target {:.2f} mg",
                       describe_predicted(latest_->calibration), config_.target_error_mg));
  } else if (latest_->calibration.reachable && latest_->accepted && !latest_->more_poses_help) {
    // A tilt-limited carrier cannot reach the poses that would determine the rest: once the
    // best reachable one would not lower the prediction by min_useful_gain, more only take time.
    finish("session",
           fmt::format("more reachable poses would not help (predicted error {}; the best next "
                       "pose {:.2f} mg)",
                       describe_predicted(latest_->calibration), latest_->next_best_predicted_mg));
  }
}

ControlOutcome Session::finish(std::string_view source, const std::string& why) {
  if (state_ != SessionState::kCalibrating)  // the timer or the session itself, a moment late
    return {false, fmt::format("refused: no calibration is running ({})", to_string(state_))};
  if (auto segment = detector_->flush()) {
    add_gyro_hold(*segment);
    set_->add(*segment);
    solve_set_->add(*segment);
  }
  timeout_timer_->disarm();
  const std::size_t have = set_->accepted_count();
  spdlog::info("{}: {}", source, why);
  if (have < static_cast<std::size_t>(config_.min_orientations)) {
    end(protocol::CalResult{false,
                            fmt::format("{}; only {} distinct orientation(s), at least {} needed",
                                        why, have, config_.min_orientations),
                            nullptr},
        false);
    return {true, "finished without a result: too few orientations"};
  }
  set_state(SessionState::kSolving);
  protocol::CalProgress solving = progress_base("solving");
  solving.message = why;  // why it ends: watchers (and the demo) show it
  publish(solving);
  if (latest_ && solved_orientations_ == have && !resolve_pending_ && !worker_.busy() && !gyro_) {
    // The running result already covers every orientation (with the gyro, the final job has
    // the rate stream to solve).
    conclude(*latest_, latest_kept_, nullptr);
  } else {
    submit(true);
  }
  return {true, "solving " + std::to_string(have) + " orientations"};
}

ControlOutcome Session::cancel(std::string_view /*source*/, const std::string& why) {
  const bool was_solving = state_ == SessionState::kSolving;
  worker_.discard();
  wanted_job_ = 0;
  timeout_timer_->disarm();
  end(protocol::CalResult{false, why + "; the stored calibration is kept", nullptr}, false);
  return {true, was_solving ? "calibration cancelled while solving (its result is discarded); the "
                              "stored calibration is kept"
                            : "calibration cancelled; the stored calibration is kept"};
}

void Session::conclude(const calib::SolveResult& result,
                       const std::vector<calib::KeptHoldVerdict>& kept,
                       const SolveOutcome* gyro_outcome) {
  Calibration cal = result.calibration;
  cal.created_utc = io::utc_timestamp();
  cal.sensor = identity_;
  const double predicted = gated_predicted_mg(cal);
  // A result with a non-finite parameter (a degenerate fit) cannot be written: it is refused
  // with that reason, never thrown out of the session (the file writer refuses it too).
  nlohmann::json json;
  std::string reason;
  try {
    json = cal;
  } catch (const Error& e) {
    reason = fmt::format("the result cannot be stored: {}", e.what());
  }
  if (reason.empty() && !result.accepted)
    reason = result.reason;
  else if (reason.empty() && !(predicted <= config_.max_predicted_error_mg))
    reason = fmt::format("predicted error {} exceeds max_predicted_error_mg {:.2f}",
                         describe_predicted(cal), config_.max_predicted_error_mg);
  // The gyro, when the session recorded it: stored with the accelerometer only if accepted;
  // otherwise the stored gyro calibration (if any) is kept, and the result says why.
  std::optional<GyroCalibration> gyro;
  std::string gyro_text;
  if (gyro_outcome && gyro_outcome->gyro && gyro_outcome->gyro->accepted) {
    gyro = gyro_outcome->gyro->calibration;
    try {
      json["gyro"] = io::gyro_calibration_to_json(*gyro);
      const GyroQuality& q = gyro->quality;
      gyro_text = fmt::format("; gyro {:.3f} deg rms over {} turns (uncalibrated {:.2f} deg)",
                              q.residual_rms_deg, q.pairs, q.uncalibrated_rms_deg);
    } catch (const Error& e) {
      gyro.reset();
      gyro_text = fmt::format("; gyro not calibrated ({})", e.what());
    }
  } else if (gyro_outcome && gyro_outcome->gyro) {
    gyro_text = "; gyro not calibrated (" + gyro_outcome->gyro->reason + ")";
  } else if (gyro_outcome && !gyro_outcome->gyro_error.empty()) {
    gyro_text = "; gyro not calibrated (" + gyro_outcome->gyro_error + ")";
  } else if (!gyro_off_.empty()) {
    gyro_text = "; gyro not calibrated (" + gyro_off_ + ")";
  }
  if (!gyro_text.empty() && !gyro)
    gyro_text += ": the stored gyro calibration, if any, is kept";
  if (reason.empty()) {
    const std::string store_error = hooks_.store ? hooks_.store(cal, gyro) : std::string();
    if (!store_error.empty())
      reason = "could not store the calibration: " + store_error;
  }
  const bool accepted = reason.empty();
  // The solver keeps its input order in cal.orientations: the session's holds first, then the
  // kept ones used. A kept hold the final solve rejected as an outlier is dropped too.
  const std::vector<Orientation> fresh = solve_set_->accepted();
  std::vector<calib::KeptHoldVerdict> verdicts = kept;
  std::size_t kept_used = 0;
  const auto& records = cal.orientations;
  for (auto& v : verdicts) {
    if (!v.used)
      continue;
    const std::size_t at = fresh.size() + kept_used++;
    if (at < records.size() && records[at].rejected) {
      v.used = false;
      v.reason = "rejected by the pooled solve: " + records[at].reject_reason;
    }
  }
  kept_used = 0;
  for (const auto& v : verdicts) {
    if (v.used)
      ++kept_used;
    else
      spdlog::info("kept hold {} dropped: {}", v.index + 1, v.reason);
  }
  if (!kept.empty())
    spdlog::info("solved with {} of {} kept hold(s) from earlier sessions", kept_used, kept.size());
  if (accepted && hooks_.holds) {
    std::vector<Orientation> good;
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      if (i < records.size() && records[i].rejected)
        continue;
      good.push_back(fresh[i]);
    }
    hooks_.holds(good, verdicts);
  }
  end(protocol::CalResult{accepted,
                          accepted ? fmt::format("stored; predicted error {}{}",
                                                 describe_predicted(cal), gyro_text)
                                   : "rejected: " + reason + "; the stored calibration is kept",
                          json},
      accepted);
}

void Session::end(protocol::CalResult result, bool success) {
  spdlog::info("calibration {}: {}", result.accepted ? "accepted" : "not accepted", result.reason);
  detector_.reset();
  gyro_.reset();  // its memory too
  gyro_losses_.clear();
  set_state(SessionState::kStreaming);
  transient_ = success ? Indicator::kSuccess : Indicator::kFailure;
  indicator_timer_->arm(kTransientIndication);
  update_indicator();
  last_progress_.reset();
  if (hooks_.ended)
    hooks_.ended();
  if (hooks_.result)
    hooks_.result(result);
}

protocol::CalProgress Session::progress_base(const char* event) const {
  protocol::CalProgress p;
  p.event = event;
  p.orientations = set_ ? set_->size() : 0;
  p.min_orientations = static_cast<std::size_t>(config_.min_orientations);
  if (config_.target_error_mg > 0.0)
    p.target_error_mg = config_.target_error_mg;
  if (latest_ && std::isfinite(latest_->calibration.quality.predicted_rms_error_mg))
    p.predicted_error_mg = latest_->calibration.quality.predicted_rms_error_mg;
  if (latest_ && latest_->calibration.reachable) {
    const ReachableDirections& r = *latest_->calibration.reachable;
    if (std::isfinite(r.predicted_rms_error_mg))
      p.reachable_predicted_error_mg = r.predicted_rms_error_mg;
    p.reachable_tilt_deg = r.tilt_deg;
  }
  if (latest_)
    p.prior_dominated = latest_->calibration.prior_dominated;
  if (latest_ && latest_->next_best_direction.norm() > 0.0) {
    p.next_orientation = to_array(latest_->next_best_direction.normalized());
    p.next_hint = describe_direction(latest_->next_best_direction);
  }
  if (have_start_t_)
    p.elapsed_s = last_t_s_ - start_t_s_;
  return p;
}

void Session::publish(protocol::CalProgress progress) {
  if (state_ != SessionState::kStreaming)
    last_progress_ = progress;
  if (hooks_.progress)
    hooks_.progress(progress);
}

void Session::set_state(SessionState s) {
  if (s == state_)
    return;
  state_ = s;
  update_indicator();
  if (hooks_.state_changed)
    hooks_.state_changed(s);
}

void Session::add_indicator_listener(std::function<void(Indicator)> listener) {
  indicator_listeners_.push_back(std::move(listener));
  if (indicator_)
    indicator_listeners_.back()(*indicator_);
}

void Session::update_indicator() {
  Indicator now = calibrated_ ? Indicator::kStreamingCalibrated : Indicator::kStreamingUncalibrated;
  if (state_ == SessionState::kCalibrating)
    now = was_still_ ? Indicator::kCalibratingHolding : Indicator::kCalibratingWaiting;
  else if (state_ == SessionState::kSolving)
    now = Indicator::kSolving;
  else if (transient_)
    now = *transient_;
  if (indicator_ == now)
    return;
  indicator_ = now;
  for (const auto& listener : indicator_listeners_)
    listener(now);
}

}  // namespace accelcal::daemon
