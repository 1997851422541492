// How the calibration session has its orientations solved, as an interface: in the daemon a
// SolverWorker (calib::solve in a thread, results back on the loop), in unit tests a solver the
// test completes by hand (synchronously, with the real calib::solve or a result it made up).
//
//   solver.set_result_handler([&](SolveOutcome o) { ... });  // once, by the session
//   solver.submit(job);    // replaces a queued job that has not started
//   solver.discard();      // the session was cancelled: drop what is queued or running
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/orientation.hpp"
#include "calib/pooled_solve.hpp"
#include "calib/solver.hpp"

namespace accelcal::daemon {

struct SolveJob {
  std::uint64_t id = 0;
  bool final = false;  // the session's last solve (its result may be stored)
  std::vector<Orientation> orientations;
  // Holds kept from earlier sessions: those consistent with `orientations`' own solution join
  // it (calib::solve_pooled).
  std::vector<Orientation> kept;
  calib::SolverOptions options;
};

struct SolveOutcome {
  std::uint64_t id = 0;
  bool final = false;
  std::size_t orientations = 0;
  std::optional<calib::SolveResult> result;  // nullopt when solve threw
  std::vector<calib::KeptHoldVerdict> kept;  // one per SolveJob::kept entry
  std::string error;                         // why it threw
  double seconds = 0.0;                      // wall time of the solve
};

class SessionSolver {
 public:
  using ResultHandler = std::function<void(SolveOutcome)>;
  virtual ~SessionSolver() = default;
  // Where results go (never from inside submit(): later, as an event of their own).
  virtual void set_result_handler(ResultHandler handler) = 0;
  // Queues a job. A queued job not yet started is replaced (only the newest data matters).
  virtual void submit(SolveJob job) = 0;
  // Forgets the queued job and the result of the running one.
  virtual void discard() = 0;
  virtual bool busy() const = 0;  // a job is queued or running
};

}  // namespace accelcal::daemon
