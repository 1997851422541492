// In-service refinement, the daemon's side (issue 12 item 4; the rules are
// calib/service_refinement.hpp): each still window of the health check that adds a direction or
// a temperature bucket to the kept holds is kept, and the kept holds are re-solved in a worker
// of the refiner's own (sampling and sessions never wait for it). A result that passes the
// quality gate and predicts clearly less where the sensor now is replaces the stored
// calibration; every replacement is logged and goes through the store (the old one to the
// history). A new hold that arrives during a solve is solved with the next one.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/orientation.hpp"
#include "calib/health_monitor.hpp"
#include "calib/service_refinement.hpp"
#include "calib/solver_options.hpp"
#include "daemon/session_solver.hpp"

namespace accelcal::daemon {

struct RefinerHooks {
  std::function<std::vector<Orientation>()> kept;  // the kept holds now, oldest first
  // Adds a hold to the kept holds on disk; returns what went wrong (empty: kept).
  std::function<std::string(const Orientation&)> keep;
  std::function<const Calibration*()> current;  // the stored calibration in use, or nullptr
  // Makes a refined calibration the stored one; returns what went wrong (empty: stored).
  std::function<std::string(const Calibration&, const std::string& why)> store;
};

class ServiceRefiner {
 public:
  // `solver` outlives the refiner and is its own (its result handler is set here).
  ServiceRefiner(calib::RefineOptions options, calib::SolverOptions solver_options,
                 SessionSolver& solver, RefinerHooks hooks);
  ~ServiceRefiner();
  ServiceRefiner(const ServiceRefiner&) = delete;
  ServiceRefiner& operator=(const ServiceRefiner&) = delete;

  void configure(calib::RefineOptions options, calib::SolverOptions solver_options);
  // A still window of the health check (outside sessions, a calibration in use).
  void on_window(const calib::HealthReport& report);
  // A session started: the running solve's result is dropped (the session decides now).
  void discard();

 private:
  void submit();
  void on_solved(SolveOutcome outcome);

  calib::RefineOptions options_;
  calib::SolverOptions solver_options_;
  SessionSolver& solver_;
  RefinerHooks hooks_;
  std::uint64_t next_id_ = 1;
  std::uint64_t wanted_ = 0;  // the id whose result counts
  bool pending_ = false;      // a hold was kept while solving
  double temp_c_ = 0.0;       // of the latest kept window: where the candidate is judged
};

}  // namespace accelcal::daemon
