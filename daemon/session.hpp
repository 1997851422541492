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
#include <utility>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/gyro_calibration.hpp"
#include "accelcal/sample.hpp"
#include "calib/orientation_set.hpp"
#include "calib/static_detector.hpp"
#include "daemon/config.hpp"
#include "daemon/session_clock.hpp"
#include "daemon/session_control.hpp"
#include "daemon/session_solver.hpp"
#include "protocol/messages.hpp"

namespace accelcal::daemon {

// The gyro's reading beside an accelerometer sample, for the session's gyro solve.
struct GyroReading {
  // deg/s at the nominal sensitivity of the chip's range: the calibration made from it then
  // stays valid at another range (the chip's trim differs by far less than a range's factor).
  Eigen::Vector3d rate_dps = Eigen::Vector3d::Zero();
  std::uint64_t lost_before = 0;  // samples the sensor reported lost just before this one
};

struct SessionHooks {
  std::function<void(const protocol::CalProgress&)> progress;  // to watchers
  std::function<void(const protocol::CalResult&)> result;      // to watchers
  std::function<void(SessionState)> state_changed;
  std::function<void()> started;  // e.g. the simulated operator begins its script
  std::function<void()> ended;
  // The next-best direction after `orientations` distinct ones (guided simulated operator).
  std::function<void(const Eigen::Vector3d& up, std::size_t orientations)> guidance;
  // Makes an accepted calibration the stored one, with the gyro's when the session solved it
  // (nullopt: the stored gyro calibration, if any, is kept); returns what went wrong (empty:
  // stored).
  std::function<std::string(const Calibration&, const std::optional<GyroCalibration>&)> store;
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
  // Sessions record the gyro and solve it with the accelerometer at their end (true), or not.
  // Takes effect at the next session.
  void set_gyro(bool record) { record_gyro_ = record; }

  // The sample path: one reading in nominal g, and the gyro's beside it when the sensor reads
  // it. O(1) (amortised) unless it ends a hold.
  void push(const Sample& sample, const GyroReading* gyro = nullptr);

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
  void conclude(const calib::SolveResult& result, const std::vector<calib::KeptHoldVerdict>& kept,
                const SolveOutcome* gyro_outcome);
  void end(protocol::CalResult result, bool success);
  void publish(protocol::CalProgress progress);
  protocol::CalProgress progress_base(const char* event) const;
  void set_state(SessionState s);
  void update_indicator();
  void notice(std::string_view source, const std::string& message);
  calib::SolverOptions solver_options() const;
  void record_gyro(const Sample& sample, const GyroReading* gyro);
  void stop_gyro(const std::string& why);
  void add_gyro_hold(const Segment& segment);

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
  // The gyro: the rate stream since the session began and its holds (sent with the final job).
  // Bounded by kMaxGyroSamples (38 MB: 20 minutes at 1 kHz); a longer session solves the
  // accelerometer only and says so.
  static constexpr std::size_t kMaxGyroSamples = 1'200'000;
  bool record_gyro_ = false;
  std::optional<GyroJob> gyro_;  // recording in this session (reset: not, or stopped)
  std::string gyro_off_;         // why this session stopped recording it
  // Stream indices preceded by lost samples, and how many were lost there.
  std::vector<std::pair<std::size_t, std::uint64_t>> gyro_losses_;
  std::size_t gyro_last_hold_end_ = 0;  // stream index after the latest hold
  std::uint64_t gyro_next_number_ = 0;  // the next sample's number on the chip's clock
  double last_hold_report_t_s_ = -1e9;
  double last_hold_fraction_ = -1.0;
  bool was_still_ = false;

  std::optional<Indicator> transient_;  // success / failure, shown for a moment
  std::optional<Indicator> indicator_;
  std::vector<std::function<void(Indicator)>> indicator_listeners_;
};

// The solver's options for the daemon's solves (sessions and in-service refinement): readings in
// nominal g, the configured model, gate and merge angle.
calib::SolverOptions session_solver_options(const CalibrationConfig& config, double gravity_mps2);

// "+X up" / "+X+Y up (x +0.71 y +0.71 z +0.00)": how to hold the sensor so `up` points up.
std::string describe_direction(const Eigen::Vector3d& up);

}  // namespace accelcal::daemon
