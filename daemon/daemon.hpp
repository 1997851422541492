// accelcald as one object: the event loop and everything on it (signals, sensor, session,
// server, GPIO, systemd notifications), the stored calibration and the corrector. main() builds
// it from the configuration and calls run().
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/gyro_calibration.hpp"
#include "calib/corrector.hpp"
#include "calib/health_monitor.hpp"
#include "daemon/carrier_level.hpp"
#include "daemon/config.hpp"
#include "daemon/event_loop.hpp"
#include "daemon/gpio_link.hpp"
#include "daemon/loop_sources.hpp"
#include "daemon/sensor_input.hpp"
#include "daemon/server.hpp"
#include "daemon/service_refiner.hpp"
#include "daemon/session.hpp"
#include "daemon/session_clock.hpp"
#include "daemon/solver_worker.hpp"
#include "io/calibration_store.hpp"
#include "io/hold_store.hpp"
#include "protocol/messages.hpp"

namespace accelcal::daemon {

struct DaemonOptions {
  std::string config_path;             // re-read on SIGHUP
  std::vector<std::string> overrides;  // "section.key=value", re-applied on SIGHUP
};

class Daemon {
 public:
  // Sets everything up; throws accelcal::Error for what prevents running (socket in use, bus
  // missing, ...). A bad stored calibration is not an error: it is moved aside and the daemon
  // runs uncalibrated, saying so.
  Daemon(Config config, DaemonOptions options);
  ~Daemon();

  // Until SIGTERM or SIGINT. Returns the exit status.
  int run();

 private:
  void on_signal();
  void reload();
  void load_stored_calibration();
  void load_kept_holds();
  void keep_holds(const std::vector<Orientation>& fresh,
                  const std::vector<calib::KeptHoldVerdict>& verdicts);
  void on_sample(const sensor::RawSample& raw, std::int64_t t_mono_ns);
  void on_health(const calib::HealthReport& report, std::int64_t t_mono_ns);
  void on_sensor_health(SensorHealth health, const std::string& message);
  void on_command(ClientId client, const protocol::Command& command);
  // With the gyro's calibration when the session solved it; nullopt keeps the stored one.
  std::string store(const Calibration& cal, const std::optional<GyroCalibration>& gyro);
  // ?LEVEL; and the button's long press while streaming (`client` unset). Carried out at once
  // (clear) or when the carrier has held still for [calibration] level_still_s; refused with
  // the reason.
  void request_level(std::optional<ClientId> client, const protocol::LevelRequest& request,
                     const std::string& source);
  void step_level_capture(double t_s);  // per sample while a capture waits
  void end_level_capture(const std::string& refusal);
  void use_calibration(std::optional<Calibration> cal);
  void load_gyro_calibration();  // the stored file's gyro object (after use_calibration)
  // A new calibration of the same chip (a session's, a refinement's) keeps the carrier's frame.
  Calibration with_carrier_frame(Calibration cal) const;
  // In-service refinement (refiner_'s hooks): a still window joins the kept holds; a refined
  // calibration is stored and reported. Both return what went wrong (empty: done).
  std::string keep_service_hold(const Orientation& hold);
  std::string store_refined(const Calibration& refined, const std::string& why);
  protocol::Status status() const;
  protocol::History history() const;
  // ?RESTORE: history entry `number` back in use; STATUS, or ERROR with the reason.
  protocol::Message restore(std::uint64_t number, const std::string& source);
  void broadcast_status(std::optional<std::string> message);
  void report(const std::string& message);
  std::string state_summary() const;  // for systemd's STATUS=

  Config config_;
  DaemonOptions options_;
  EventLoop loop_;
  SignalFd signals_;
  TimerFd watchdog_timer_;
  std::optional<io::CalibrationStore> store_;
  std::optional<io::HoldStore> hold_store_;  // holds.json beside calibration.json
  std::vector<io::KeptHold> kept_holds_;     // oldest first
  std::optional<Calibration> calibration_;   // the stored one in use
  calib::Corrector corrector_;
  // The stored calibration's `gyro` object, when it has one in units the daemon reads.
  std::optional<GyroCalibration> gyro_calibration_;
  double gyro_rad_s_per_count_ = 0.0;  // nominal, at [sensor] gyro_range_dps
  std::uint64_t last_seq_ = 0;         // of the latest sample (lost ones: a jump)
  // Outside sessions: |a| against g over still windows (docs/detector.md#health).
  calib::HealthMonitor health_;
  std::optional<protocol::Health> health_report_;  // the latest check (STATUS, HEALTH)
  std::optional<std::string> last_message_;
  std::optional<std::string> calibration_note_;  // why the stored one is not in use
  // The latest sample, built in place by on_sample and published from here (?POLL answers it).
  protocol::Sample latest_sample_;
  bool have_sample_ = false;
  StillTracker still_;  // every sample: SAMPLE's tilt, the level pose
  struct LevelCapture {
    std::optional<ClientId> client;
    protocol::LevelRequest request;
    std::string source;
    std::optional<double> start_t_s;  // of the first sample after the request
  };
  std::optional<LevelCapture> level_capture_;
  std::uint64_t samples_ = 0;
  std::uint64_t refused_samples_ = 0;  // corrected values not finite: never sent
  std::unique_ptr<Server> server_;
  LoopClock session_clock_{loop_};
  std::unique_ptr<SolverWorker> solver_;  // outlives session_
  std::unique_ptr<Session> session_;
  std::unique_ptr<SolverWorker> refine_solver_;  // the refiner's own; outlives refiner_
  std::unique_ptr<ServiceRefiner> refiner_;
  std::unique_ptr<SensorInput> sensor_;
  std::unique_ptr<GpioLink> gpio_;
  int exit_status_ = 0;
};

}  // namespace accelcal::daemon
