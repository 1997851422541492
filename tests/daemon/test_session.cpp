// The calibration session's whole state machine, synchronously: a clock the test advances, a
// solver the test completes (with the real calib::solve, or a result it spoils on purpose), the
// samples of the simulated operator and sensor (lib/sim). No loop, no thread, no sleeping.
#include "daemon/session.hpp"

#include <gtest/gtest.h>
#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sim/gyro_model.hpp"
#include "sim/simulated_accelerometer.hpp"

namespace accelcal::daemon {
namespace {

using namespace std::chrono_literals;

class ManualClock final : public SessionClock {
 public:
  std::unique_ptr<SessionTimer> make_timer(std::string, std::function<void()> on_fire) override {
    auto timer = std::make_unique<Timer>(*this, std::move(on_fire));
    timers_.push_back(timer.get());
    return timer;
  }

  // Moves time on by `d`, firing every timer that falls due, in order.
  void advance(std::chrono::nanoseconds d) {
    const std::chrono::nanoseconds until = now_ + d;
    for (;;) {
      Timer* next = nullptr;
      for (Timer* t : timers_) {
        if (t->due && *t->due <= until && (!next || *t->due < *next->due))
          next = t;
      }
      if (!next)
        break;
      now_ = *next->due;
      next->due.reset();
      next->fire();
    }
    now_ = until;
  }

 private:
  struct Timer final : SessionTimer {
    Timer(ManualClock& c, std::function<void()> f) : clock(c), fire(std::move(f)) {}
    ~Timer() override { std::erase(clock.timers_, this); }
    void arm(std::chrono::nanoseconds after) override { due = clock.now_ + after; }
    void disarm() override { due.reset(); }
    ManualClock& clock;
    std::function<void()> fire;
    std::optional<std::chrono::nanoseconds> due;
  };
  std::chrono::nanoseconds now_{0};
  std::vector<Timer*> timers_;
};

// Holds the newest job until the test completes it (the real worker, too, replaces a queued job).
class ManualSolver final : public SessionSolver {
 public:
  void set_result_handler(ResultHandler handler) override { handler_ = std::move(handler); }
  void submit(SolveJob job) override {
    job_ = std::move(job);
    ++submitted;
  }
  void discard() override { job_.reset(); }
  bool busy() const override { return job_.has_value(); }

  const std::optional<SolveJob>& job() const { return job_; }
  // Solves the held job with calib::solve; `spoil` may change the outcome before it is handed
  // to the session. False if no job was held.
  bool complete(const std::function<void(SolveOutcome&)>& spoil = {}) {
    if (!job_)
      return false;
    SolveJob job = std::move(*job_);
    job_.reset();
    deliver(job, spoil);
    return true;
  }
  // Hands the session the outcome of `job` (e.g. one it discarded: the running job's result
  // still comes back from the real worker).
  void deliver(const SolveJob& job, const std::function<void(SolveOutcome&)>& spoil = {}) {
    SolveOutcome outcome = run_solve_job(job);  // what the daemon's worker thread runs
    if (spoil)
      spoil(outcome);
    handler_(std::move(outcome));
  }
  int submitted = 0;

 private:
  ResultHandler handler_;
  std::optional<SolveJob> job_;
};

// Sixteen random poses, 3 s still each, laid on a table.
sim::OperatorScript sixteen_poses() {
  sim::OperatorScript script;
  script.poses = sim::random_poses(16, 5, 3.0, 1.0);
  return script;
}

// A session with its clock, solver and hooks recorded, and the simulated sensor to hold.
struct SessionRig {
  SessionRig() {
    config_.min_orientations = 3;
    config_.target_error_mg = 0.0;  // ends on finish, cancel or timeout only
    config_.timeout_s = 600.0;
    SessionHooks hooks;
    hooks.progress = [this](const protocol::CalProgress& p) { progress_.push_back(p); };
    hooks.result = [this](const protocol::CalResult& r) { results_.push_back(r); };
    hooks.state_changed = [this](SessionState s) { states_.push_back(s); };
    hooks.store = [this](const Calibration& c, const std::optional<GyroCalibration>& g) {
      stored_.push_back(c);
      stored_gyro_.push_back(g);
      return store_error_;
    };
    session_.emplace(config_, 9.80665, std::move(hooks), clock_, solver_);
    session_->add_indicator_listener([this](Indicator i) { indicators_.push_back(i); });
  }

  // Feeds the simulated sensor until the session has `n` distinct orientations (at most 200 s
  // of samples).
  void hold_orientations(std::size_t n) {
    for (int i = 0; i < 20000 && session_->orientations() < n; ++i)
      push_one();
    ASSERT_EQ(session_->orientations(), n);
  }
  // One sample, with the simulated gyro's reading of the operator's true rate when gyro_ is set
  // (and `lose_next_` samples reported lost before it).
  void push_one() {
    const Sample s = acc_.next();
    if (!gyro_) {
      session_->push(s);
      return;
    }
    GyroReading reading;
    reading.rate_dps = gyro_->measure_dps(acc_.op().angular_rate_rad_s(s.t_s), 0.01, gyro_rng_);
    reading.lost_before = std::exchange(lose_next_, 0);
    session_->push(s, &reading);
  }
  // A session in `state`: calibrating with 4 orientations, or solving them (final job held).
  void enter(SessionState state) {
    if (state == SessionState::kStreaming)
      return;
    ASSERT_TRUE(session_->request(ControlAction::kStart, "test").accepted);
    hold_orientations(4);
    if (state == SessionState::kSolving) {
      ASSERT_TRUE(session_->request(ControlAction::kFinish, "test").accepted);
    }
    ASSERT_EQ(session_->state(), state);
  }
  std::vector<std::string> notices() const {
    std::vector<std::string> n;
    for (const auto& p : progress_)
      if (p.event == "notice")
        n.push_back(p.message.value_or(""));
    return n;
  }

  CalibrationConfig config_;  // before session_: it is built from it
  ManualClock clock_;
  ManualSolver solver_;
  sim::SimulatedAccelerometer acc_{sim::Operator(sixteen_poses()),
                                   sim::SensorModel(sim::random_mpu6050_error(5))};
  std::optional<Session> session_;
  std::optional<sim::GyroModel> gyro_;
  sim::Random gyro_rng_{17};
  std::uint64_t lose_next_ = 0;
  std::vector<protocol::CalProgress> progress_;
  std::vector<protocol::CalResult> results_;
  std::vector<SessionState> states_;
  std::vector<Calibration> stored_;
  std::vector<std::optional<GyroCalibration>> stored_gyro_;
  std::vector<Indicator> indicators_;
  std::string store_error_;
};

struct Expected {
  SessionState before;
  ControlAction action;
  bool accepted;
  SessionState after;
  int results;  // CAL_RESULTs it causes
};

// Every state x every command (socket ?CALIBRATE ?FINISH ?CANCEL; the button's short press is
// kToggle and its long press kCancel).
TEST(Session, EveryStateAndEveryCommand) {
  using S = SessionState;
  using A = ControlAction;
  const std::vector<Expected> table = {
      {S::kStreaming, A::kStart, true, S::kCalibrating, 0},
      {S::kStreaming, A::kFinish, false, S::kStreaming, 0},
      {S::kStreaming, A::kCancel, false, S::kStreaming, 0},
      {S::kStreaming, A::kToggle, true, S::kCalibrating, 0},
      {S::kCalibrating, A::kStart, false, S::kCalibrating, 0},
      {S::kCalibrating, A::kFinish, true, S::kSolving, 0},
      {S::kCalibrating, A::kCancel, true, S::kStreaming, 1},
      {S::kCalibrating, A::kToggle, true, S::kSolving, 0},
      {S::kSolving, A::kStart, false, S::kSolving, 0},
      {S::kSolving, A::kFinish, false, S::kSolving, 0},
      {S::kSolving, A::kCancel, true, S::kStreaming, 1},
      {S::kSolving, A::kToggle, false, S::kSolving, 0},
  };
  for (const Expected& e : table) {
    SCOPED_TRACE(std::string(to_string(e.before)) + " x " + to_string(e.action));
    SessionRig fresh;
    fresh.enter(e.before);
    const std::size_t results_before = fresh.results_.size();
    const std::size_t notices_before = fresh.notices().size();
    const ControlOutcome outcome = fresh.session_->request(e.action, "button");
    EXPECT_EQ(outcome.accepted, e.accepted) << outcome.message;
    EXPECT_FALSE(outcome.message.empty());
    EXPECT_EQ(fresh.session_->state(), e.after);
    EXPECT_EQ(fresh.results_.size() - results_before, static_cast<std::size_t>(e.results));
    // Every request is reported, refused or not, naming its source.
    ASSERT_EQ(fresh.notices().size(), notices_before + 1);
    EXPECT_EQ(fresh.notices().back(), "button: " + outcome.message);
    if (e.results == 1) {
      EXPECT_FALSE(fresh.results_.back().accepted);
      EXPECT_TRUE(fresh.stored_.empty()) << "a cancel stores nothing";
    }
    // A solve discarded by a cancel never comes back as a result.
    if (e.before == S::kSolving && e.action == A::kCancel) {
      EXPECT_FALSE(fresh.solver_.complete());
    }
  }
}

TEST(Session, AWholeSessionStoresAResultCloseToTheTruth) {
  SessionRig r;
  ASSERT_TRUE(r.session_->request(ControlAction::kStart, "test").accepted);
  for (std::size_t n = 1; n <= 12; ++n) {
    r.hold_orientations(n);
    r.solver_.complete();  // the running result after each new orientation, from 3 on
  }
  const auto solutions = std::count_if(r.progress_.begin(), r.progress_.end(),
                                       [](const auto& p) { return p.event == "solution"; });
  EXPECT_GE(solutions, 10);  // after orientations 3..12 (and any hold that revisits one)
  ASSERT_TRUE(r.session_->request(ControlAction::kFinish, "test").accepted);
  if (r.session_->state() == SessionState::kSolving) {
    ASSERT_TRUE(r.solver_.complete());
  }
  EXPECT_EQ(r.session_->state(), SessionState::kStreaming);
  ASSERT_EQ(r.results_.size(), 1u);
  ASSERT_TRUE(r.results_[0].accepted) << r.results_[0].reason;
  ASSERT_EQ(r.stored_.size(), 1u);
  // The stored correction brings the truth's own readings of gravity to 1 g within 8 mg (the
  // sensor's temperature drifts during the session).
  const Calibration& truth = r.acc_.truth();
  for (const Eigen::Vector3d& up :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.6, -0.8, 0)}) {
    const Eigen::Vector3d g = 9.80665 * up;
    const Eigen::Vector3d reading = truth.matrix.inverse() * g + truth.bias;
    EXPECT_NEAR((r.stored_[0].apply(reading) - g).norm() / 9.80665 * 1000.0, 0.0, 8.0);
  }
  EXPECT_EQ(r.indicators_.back(), Indicator::kSuccess);
  r.clock_.advance(3s);
  EXPECT_EQ(r.indicators_.back(), Indicator::kStreamingUncalibrated);  // no set_calibrated here
}

// A tilt-limited carrier ([calibration] reachable_tilt_deg): the running solution states both
// predicted figures, the session ends once the solver says more reachable poses would not help,
// and max_predicted_error_mg applies to the reachable figure (the one over all directions rests
// on the priors for what small tilts cannot see).
// On a tilt-limited carrier the session asks for longer holds ([calibration] reachable_hold_s):
// the started event says how long, and hold progress counts to it, not to still_s. A shorter
// hold still counts (the rig's operator holds 3 s; asked for 6, its progress stays near half).
TEST(Session, ATiltLimitedSessionAsksForLongerHoldsAndStillCountsShorterOnes) {
  const auto first_hold_peak = [](SessionRig& r) {
    double peak = 0.0;
    for (int i = 0; i < 20000 && r.session_->orientations() < 1; ++i)
      r.push_one();
    for (const auto& p : r.progress_)
      if (p.event == "hold")
        peak = std::max(peak, p.hold_progress);
    return peak;
  };
  SessionRig plain;
  ASSERT_TRUE(plain.session_->request(ControlAction::kStart, "test").accepted);
  EXPECT_FALSE(plain.progress_.front().message.has_value());
  EXPECT_EQ(first_hold_peak(plain), 1.0);  // still_s = 1 of a 3-second hold

  SessionRig tilted;
  CalibrationConfig config = tilted.config_;
  config.reachable_tilt_deg = 15.0;
  config.reachable_hold_s = 6.0;
  tilted.session_->configure(config, 9.80665);
  EXPECT_EQ(asked_hold_s(config), 6.0);
  ASSERT_TRUE(tilted.session_->request(ControlAction::kStart, "test").accepted);
  ASSERT_EQ(tilted.progress_.front().event, "started");
  EXPECT_EQ(tilted.progress_.front().message.value_or(""),
            "a carrier that tilts at most 15 deg: hold each pose still for 6 s (small tilts see "
            "the level offsets weakly)");
  const double peak = first_hold_peak(tilted);
  EXPECT_EQ(tilted.session_->orientations(), 1u);
  EXPECT_GT(peak, 0.3);
  EXPECT_LT(peak, 0.55);
  // Asked for less than still_s, a hold needs still_s.
  config.reachable_hold_s = 0.5;
  EXPECT_EQ(asked_hold_s(config), config.still_s);
}

TEST(Session, ATiltLimitedSessionEndsWhenMoreReachablePosesWouldNotHelp) {
  SessionRig r;
  CalibrationConfig config = r.config_;
  config.reachable_tilt_deg = 15.0;
  config.max_predicted_error_mg = 10.0;
  r.session_->configure(config, 9.80665);
  ASSERT_TRUE(r.session_->request(ControlAction::kStart, "test").accepted);
  r.hold_orientations(3);
  ASSERT_TRUE(r.solver_.job());
  EXPECT_EQ(r.solver_.job()->options.reachable_tilt_deg, 15.0);
  ASSERT_TRUE(r.solver_.complete([](SolveOutcome& o) {
    o.result->accepted = true;
    o.result->more_poses_help = true;
  }));
  ASSERT_EQ(r.session_->state(), SessionState::kCalibrating);
  const protocol::CalProgress& solution = r.progress_.back();
  ASSERT_EQ(solution.event, "solution");
  ASSERT_TRUE(solution.predicted_error_mg && solution.reachable_predicted_error_mg);
  EXPECT_EQ(solution.reachable_tilt_deg, 15.0);
  EXPECT_TRUE(solution.prior_dominated.has_value());
  // The next one: more poses would not help. Over all directions the prediction is far above
  // max_predicted_error_mg, over the reachable ones below it: stored.
  r.hold_orientations(4);
  ASSERT_TRUE(r.solver_.complete([](SolveOutcome& o) {
    o.result->accepted = true;
    o.result->more_poses_help = false;
    o.result->calibration.quality.predicted_rms_error_mg = 40.0;
    ASSERT_TRUE(o.result->calibration.reachable);
    o.result->calibration.reachable->predicted_rms_error_mg = 0.8;
    o.result->calibration.reachable->predicted_bound_mg = 1.3;
  }));
  if (r.session_->state() == SessionState::kSolving) {
    ASSERT_TRUE(r.solver_.complete([](SolveOutcome& o) {
      o.result->accepted = true;
      o.result->calibration.quality.predicted_rms_error_mg = 40.0;
      o.result->calibration.reachable->predicted_rms_error_mg = 0.8;
      o.result->calibration.reachable->predicted_bound_mg = 1.3;
    }));
  }
  ASSERT_EQ(r.session_->state(), SessionState::kStreaming);
  ASSERT_EQ(r.results_.size(), 1u);
  EXPECT_TRUE(r.results_[0].accepted) << r.results_[0].reason;
  EXPECT_EQ(r.results_[0].reason,
            "stored; predicted error 0.80 mg over the directions within 15 deg of rest (90 % below "
            "1.30 mg; 40.00 mg over all)");
  // The "solving" event says why the session ended.
  const auto solving = std::find_if(r.progress_.begin(), r.progress_.end(),
                                    [](const auto& p) { return p.event == "solving"; });
  ASSERT_NE(solving, r.progress_.end());
  EXPECT_NE(solving->message.value_or("").find(
                "more reachable poses would not help (predicted error 0.80 mg over the "
                "directions within 15 deg of rest"),
            std::string::npos)
      << solving->message.value_or("(none)");

  // Not tilt-limited: "would not help" does not end the session (the target and the operator
  // do), and the gate compares the prediction over all directions.
  SessionRig every;
  ASSERT_TRUE(every.session_->request(ControlAction::kStart, "test").accepted);
  every.hold_orientations(3);
  ASSERT_TRUE(every.solver_.complete([](SolveOutcome& o) {
    o.result->accepted = true;
    o.result->more_poses_help = false;
  }));
  EXPECT_EQ(every.session_->state(), SessionState::kCalibrating);
  EXPECT_FALSE(every.progress_.back().reachable_predicted_error_mg);
  EXPECT_FALSE(every.progress_.back().reachable_tilt_deg);
}

// Issue 11 item 2: a final result with a non-finite parameter threw out of conclude() (the JSON
// of the calibration refuses NaN) and so out of the event loop's callback.
TEST(Session, ANonFiniteResultIsRefusedWithAReasonNotThrown) {
  SessionRig r;
  r.enter(SessionState::kSolving);
  ASSERT_NO_THROW(r.solver_.complete([](SolveOutcome& o) {
    o.result->accepted = true;
    o.result->calibration.matrix(1, 1) = std::numeric_limits<double>::quiet_NaN();
  }));
  EXPECT_EQ(r.session_->state(), SessionState::kStreaming);
  ASSERT_EQ(r.results_.size(), 1u);
  EXPECT_FALSE(r.results_[0].accepted);
  EXPECT_NE(r.results_[0].reason.find("cannot be stored"), std::string::npos)
      << r.results_[0].reason;
  EXPECT_NE(r.results_[0].reason.find("not finite"), std::string::npos) << r.results_[0].reason;
  EXPECT_TRUE(r.stored_.empty());
  EXPECT_EQ(r.indicators_.back(), Indicator::kFailure);
}

TEST(Session, TheTimeoutFinishesTheSessionOnTheClock) {
  SessionRig r;
  r.config_.timeout_s = 60.0;
  r.session_->configure(r.config_, 9.80665);
  ASSERT_TRUE(r.session_->request(ControlAction::kStart, "test").accepted);
  r.clock_.advance(59s);
  EXPECT_EQ(r.session_->state(), SessionState::kCalibrating);
  r.clock_.advance(2s);
  EXPECT_EQ(r.session_->state(), SessionState::kStreaming);  // no orientation: nothing to solve
  ASSERT_EQ(r.results_.size(), 1u);
  EXPECT_FALSE(r.results_[0].accepted);
  EXPECT_NE(r.results_[0].reason.find("timeout after 60 s"), std::string::npos)
      << r.results_[0].reason;
  EXPECT_NE(r.results_[0].reason.find("only 0 distinct"), std::string::npos)
      << r.results_[0].reason;
  EXPECT_EQ(r.indicators_.back(), Indicator::kFailure);
  r.clock_.advance(3s);  // the failure is shown for a moment, then the streaming pattern
  EXPECT_EQ(r.indicators_.back(), Indicator::kStreamingUncalibrated);
}

TEST(Session, AStaleResultAfterACancelIsIgnored) {
  SessionRig r;
  r.enter(SessionState::kSolving);
  const SolveJob running = *r.solver_.job();
  ASSERT_TRUE(r.session_->request(ControlAction::kCancel, "test").accepted);
  ASSERT_EQ(r.results_.size(), 1u);
  r.solver_.deliver(running);  // the worker was already solving it
  EXPECT_EQ(r.results_.size(), 1u);
  EXPECT_TRUE(r.stored_.empty());
  EXPECT_EQ(r.session_->state(), SessionState::kStreaming);
  // A new session starts cleanly after it.
  ASSERT_TRUE(r.session_->request(ControlAction::kStart, "test").accepted);
  EXPECT_EQ(r.session_->orientations(), 0u);
}

TEST(Session, AStoreThatFailsKeepsTheStoredCalibrationAndSaysWhy) {
  SessionRig r;
  r.store_error_ = "disk full";
  r.enter(SessionState::kSolving);
  ASSERT_TRUE(r.solver_.complete([](SolveOutcome& o) {
    o.result->accepted = true;
    o.result->calibration.quality.predicted_rms_error_mg = 1.0;
  }));
  ASSERT_EQ(r.results_.size(), 1u);
  EXPECT_FALSE(r.results_[0].accepted);
  EXPECT_NE(r.results_[0].reason.find("disk full"), std::string::npos) << r.results_[0].reason;
}

// Issue 14 item 4: with the gyro on, the session keeps the rate stream and its holds, the final
// job solves the gyro in the accelerometer result's frame, and both are stored together.
struct GyroFigures {
  double matrix_error = 0.0;  // max |M_est - M_true| / (pi/180): relative to the nominal scale
  double bias_error_dps = 0.0;
};

GyroFigures compare(const GyroCalibration& solved, const GyroCalibration& truth) {
  const double nominal = std::numbers::pi / 180.0;
  return {(solved.matrix - truth.matrix).cwiseAbs().maxCoeff() / nominal,
          (solved.bias - truth.bias).cwiseAbs().maxCoeff()};
}

// A session of 12 orientations with the gyro; `lose_in_turn` samples are reported lost in the
// turn from the 4th orientation to the 5th.
void run_gyro_session(SessionRig& r, std::uint64_t lose_in_turn = 0) {
  r.gyro_.emplace(sim::random_mpu6050_gyro_error(3));
  r.session_->set_gyro(true);
  ASSERT_TRUE(r.session_->request(ControlAction::kStart, "test").accepted);
  for (std::size_t n = 1; n <= 12; ++n) {
    if (n == 5 && lose_in_turn > 0) {
      // Hold 4 was announced when the motion after it began: a moment into that turn.
      for (int i = 0; i < 10; ++i)
        r.push_one();
      r.lose_next_ = lose_in_turn;
    }
    r.hold_orientations(n);
    r.solver_.complete();
  }
  ASSERT_TRUE(r.session_->request(ControlAction::kFinish, "test").accepted);
  // With the gyro the final job always runs: it carries the rate stream.
  ASSERT_EQ(r.session_->state(), SessionState::kSolving);
  ASSERT_TRUE(r.solver_.job().has_value());
  const SolveJob& job = *r.solver_.job();
  ASSERT_TRUE(job.final);
  ASSERT_TRUE(job.gyro.has_value());
  EXPECT_EQ(job.gyro->t_s.size(), r.acc_.index());  // every sample since the start
  EXPECT_EQ(job.gyro->rates.size(), job.gyro->t_s.size());
  EXPECT_GE(job.gyro->holds.size(), 12u);  // every hold, revisits too
  EXPECT_EQ(job.gyro->lost_before.size(), job.gyro->holds.size());
  for (std::size_t k = 1; k < job.gyro->holds.size(); ++k)
    EXPECT_GT(job.gyro->holds[k].first_index, job.gyro->holds[k - 1].first_index);
  ASSERT_TRUE(r.solver_.complete());
}

TEST(Session, WithTheGyroItSolvesAndStoresTheGyroBesideTheAccelerometer) {
  SessionRig r;
  run_gyro_session(r);
  ASSERT_EQ(r.results_.size(), 1u);
  ASSERT_TRUE(r.results_[0].accepted) << r.results_[0].reason;
  EXPECT_NE(r.results_[0].reason.find("gyro"), std::string::npos) << r.results_[0].reason;
  ASSERT_EQ(r.stored_gyro_.size(), 1u);
  ASSERT_TRUE(r.stored_gyro_[0].has_value());
  const GyroCalibration& g = *r.stored_gyro_[0];
  EXPECT_EQ(g.input_units, GyroUnits::kDegPerS);
  // The simulated operator's own rates, 100 Hz, 12 poses on a table (the targets are
  // 1e-3 and 0.01 deg/s; the offline solve reaches them at 200 Hz and 1 kHz).
  const GyroFigures f = compare(g, r.gyro_->truth());
  EXPECT_LT(f.matrix_error, 2e-3);
  EXPECT_LT(f.bias_error_dps, 0.01);
  std::printf("session gyro: matrix error %.2e, bias error %.5f deg/s, %zu turns, %.4f deg rms\n",
              f.matrix_error, f.bias_error_dps, g.quality.pairs, g.quality.residual_rms_deg);
  // CAL_RESULT carries it too.
  ASSERT_TRUE(r.results_[0].calibration.contains("gyro"));
  EXPECT_EQ(r.results_[0].calibration["gyro"]["input_units"], "deg/s");
  EXPECT_TRUE(std::none_of(g.pairs.begin(), g.pairs.end(), [](const auto& p) {
    return p.reject_reason.find("FIFO") != std::string::npos;
  }));
}

TEST(Session, SamplesLostInATurnDropThatTurnFromTheGyroSolveWithANotice) {
  SessionRig r;
  run_gyro_session(r, 3);
  ASSERT_EQ(r.results_.size(), 1u);
  ASSERT_TRUE(r.results_[0].accepted) << r.results_[0].reason;
  const auto notices = r.notices();
  const auto lost = std::count_if(notices.begin(), notices.end(), [](const std::string& n) {
    return n.find("samples were lost during the turn") != std::string::npos &&
           n.find("(3, a FIFO overflow)") != std::string::npos;
  });
  EXPECT_EQ(lost, 1) << ::testing::PrintToString(notices);
  ASSERT_TRUE(r.stored_gyro_.at(0).has_value());
  const GyroCalibration& g = *r.stored_gyro_[0];
  const auto dropped = std::count_if(g.pairs.begin(), g.pairs.end(), [](const auto& p) {
    return p.rejected && p.reject_reason.find("a gap of 3 lost sample(s)") != std::string::npos;
  });
  EXPECT_EQ(dropped, 1);
  // The session and the other turns are unharmed.
  EXPECT_LT(compare(g, r.gyro_->truth()).matrix_error, 3e-3);
}

TEST(Session, WithoutTheGyroNothingIsRecordedAndTheStoredGyroIsKept) {
  SessionRig r;
  r.enter(SessionState::kSolving);
  EXPECT_FALSE(r.solver_.job()->gyro.has_value());
  ASSERT_TRUE(r.solver_.complete([](SolveOutcome& o) {
    o.result->accepted = true;
    o.result->calibration.quality.predicted_rms_error_mg = 1.0;
  }));
  ASSERT_EQ(r.stored_gyro_.size(), 1u);
  EXPECT_FALSE(r.stored_gyro_[0].has_value());  // the daemon keeps the stored gyro object
}

TEST(Session, ASampleWithoutTheGyroStopsItsRecordingNotTheSession) {
  SessionRig r;
  r.session_->set_gyro(true);
  ASSERT_TRUE(r.session_->request(ControlAction::kStart, "test").accepted);
  r.hold_orientations(4);  // no gyro readings come with these
  const auto notices = r.notices();
  ASSERT_FALSE(notices.empty());
  EXPECT_NE(notices.back().find("without the gyro"), std::string::npos) << notices.back();
  ASSERT_TRUE(r.session_->request(ControlAction::kFinish, "test").accepted);
  if (r.solver_.job()) {
    EXPECT_FALSE(r.solver_.job()->gyro.has_value());
    r.solver_.complete([](SolveOutcome& o) {
      o.result->accepted = true;
      o.result->calibration.quality.predicted_rms_error_mg = 1.0;
    });
  }
  ASSERT_EQ(r.results_.size(), 1u);
  EXPECT_TRUE(r.results_[0].accepted) << r.results_[0].reason;
  EXPECT_NE(r.results_[0].reason.find("gyro not calibrated"), std::string::npos)
      << r.results_[0].reason;
  EXPECT_FALSE(r.stored_gyro_.at(0).has_value());
}

}  // namespace
}  // namespace accelcal::daemon
