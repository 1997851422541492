// The calibration session: the state machine streaming -> calibrating -> solving -> streaming.
// While calibrating it segments the live stream (StaticDetector), keeps the distinct
// orientations (OrientationSet) and, from min_orientations on, solves after each new one in the
// worker thread, publishing the running result, its predicted error and the next-best pose. It
// ends on finish, when the predicted error reaches the target, at max_orientations, or on
// timeout; cancel keeps the stored calibration. The final result is stored only if it passes
// the solver's quality gate and the configured limits.
//
// It knows time only through a SessionClock and solves only through a SessionSolver, so the
// daemon runs it on the event loop (LoopClock, SolverWorker) and tests/daemon/test_session.cpp
// runs every state and command synchronously (a hand-advanced clock, a hand-completed solver).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/sample.hpp"
#include "calib/orientation_set.hpp"
#include "calib/static_detector.hpp"
#include "daemon/config.hpp"
#include "daemon/session_clock.hpp"
#include "daemon/session_control.hpp"
#include "daemon/session_solver.hpp"
#include "protocol/messages.hpp"

namespace accelcal::daemon {

struct SessionHooks {
  std::function<void(const protocol::CalProgress&)> progress;  // to watchers
  std::function<void(const protocol::CalResult&)> result;      // to watchers
  std::function<void(SessionState)> state_changed;
  std::function<void()> started;  // e.g. the simulated operator begins its script
  std::function<void()> ended;
  // The next-best direction after `orientations` distinct ones (guided simulated operator).
  std::function<void(const Eigen::Vector3d& up, std::size_t orientations)> guidance;
  // Makes an accepted calibration the stored one; returns what went wrong (empty: stored).
  std::function<std::string(const Calibration&)> store;
  // After a stored calibration: the session's accepted holds (`fresh`) and the verdict on each
  // kept hold it was given (set_kept_holds), so the daemon keeps the fresh ones and the used.
  std::function<void(const std::vector<Orientation>& fresh,
                     const std::vector<calib::KeptHoldVerdict>& kept)>
      holds;
};

class Session final : public SessionControl {
 public:
  // `clock` and `solver` outlive the session.
  Session(const CalibrationConfig& config, double gravity_mps2, SessionHooks hooks,
          SessionClock& clock, SessionSolver& solver);
  ~Session() override;

  // SIGHUP: takes effect at the next session.
  void configure(const CalibrationConfig& config, double gravity_mps2);
  void set_calibrated(bool calibrated);  // for the indicator
  void set_sensor_identity(SensorIdentity identity) { identity_ = std::move(identity); }
  // Holds kept from earlier sessions (oldest first): the next session solves with those still
  // consistent with its own (calib::solve_pooled).
  void set_kept_holds(std::vector<Orientation> kept) { kept_ = std::move(kept); }

  // The sample path: one reading in nominal g. O(1) unless it ends a hold.
  void push(const Sample& sample);

  // SessionControl
  ControlOutcome request(ControlAction action, std::string_view source) override;
  SessionState state() const override { return state_; }
  void add_indicator_listener(std::function<void(Indicator)> listener) override;

  std::size_t orientations() const { return set_ ? set_->size() : 0; }
  // The latest progress message of the running session (for ?STATUS and new clients).
  const std::optional<protocol::CalProgress>& last_progress() const { return last_progress_; }

 private:
  ControlOutcome start(std::string_view source);
  ControlOutcome finish(std::string_view source, const std::string& why);
  ControlOutcome cancel(std::string_view source, const std::string& why);
  void on_segment(const Segment& segment);
  void submit(bool final);
  void on_solved(SolveOutcome outcome);
  void conclude(const calib::SolveResult& result, const std::vector<calib::KeptHoldVerdict>& kept);
  void end(protocol::CalResult result, bool success);
  void publish(protocol::CalProgress progress);
  protocol::CalProgress progress_base(const char* event) const;
  void set_state(SessionState s);
  void update_indicator();
  void notice(std::string_view source, const std::string& message);
  calib::SolverOptions solver_options() const;

  CalibrationConfig config_;
  double gravity_mps2_;
  SessionHooks hooks_;
  SessionSolver& worker_;
  std::unique_ptr<SessionTimer> timeout_timer_;
  std::unique_ptr<SessionTimer> indicator_timer_;  // ends the brief success / failure indication

  SessionState state_ = SessionState::kStreaming;
  bool calibrated_ = false;
  SensorIdentity identity_;
  std::optional<calib::StaticDetector> detector_;
  std::optional<calib::OrientationSet> set_;  // distinct orientations (counted, announced)
  // The holds the solver sees: merged only when within kSolveMergeAngleDeg, because the mean of
  // two directions a few degrees apart lies inside the sphere and biases the fit (on the xsens
  // recording a 10 deg merge is 4x worse than a 1 deg one; see docs/solver.md).
  std::optional<calib::OrientationSet> solve_set_;
  static constexpr double kSolveMergeAngleDeg = 1.0;
  double start_t_s_ = 0.0;
  double last_t_s_ = 0.0;
  bool have_start_t_ = false;
  std::uint64_t next_job_id_ = 1;
  std::uint64_t wanted_job_ = 0;         // results of other ids are stale
  std::size_t solved_orientations_ = 0;  // orientations of the latest running result
  bool resolve_pending_ = false;         // a new orientation arrived while solving
  std::optional<calib::SolveResult> latest_;
  std::vector<calib::KeptHoldVerdict> latest_kept_;  // latest_'s verdicts on kept_
  std::vector<Orientation> kept_;
  std::optional<protocol::CalProgress> last_progress_;
  double last_hold_report_t_s_ = -1e9;
  double last_hold_fraction_ = -1.0;
  bool was_still_ = false;

  std::optional<Indicator> transient_;  // success / failure, shown for a moment
  std::optional<Indicator> indicator_;
  std::vector<std::function<void(Indicator)>> indicator_listeners_;
};

// "+X up" / "+X+Y up (x +0.71 y +0.71 z +0.00)": how to hold the sensor so `up` points up.
std::string describe_direction(const Eigen::Vector3d& up);

}  // namespace accelcal::daemon
