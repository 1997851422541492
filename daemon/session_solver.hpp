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

#include <Eigen/Core>

#include "accelcal/orientation.hpp"
#include "accelcal/segment.hpp"
#include "calib/gyro_calibration.hpp"
#include "calib/pooled_solve.hpp"
#include "calib/solver.hpp"

namespace accelcal::daemon {

// The gyro's part of a session's final solve: the rate stream kept since the session began and
// every still hold in it, in time order (revisits too: each turn between two holds is a pair).
struct GyroJob {
  std::vector<double> t_s;
  // Each sample's number on the chip's clock (lost samples counted): the solve times the
  // samples by a line through (number, t_s), not by their stamps (below).
  std::vector<std::uint64_t> sample_number;
  std::vector<Eigen::Vector3d> rates;    // options.units (deg/s in the daemon)
  std::vector<Segment> holds;            // indices into t_s / rates
  std::vector<std::size_t> lost_before;  // per hold: samples lost in the turn ending at it
  calib::GyroSolverOptions options;
};

struct SolveJob {
  std::uint64_t id = 0;
  bool final = false;  // the session's last solve (its result may be stored)
  std::vector<Orientation> orientations;
  // Holds kept from earlier sessions: those consistent with `orientations`' own solution join
  // it (calib::solve_pooled).
  std::vector<Orientation> kept;
  calib::SolverOptions options;
  // Final jobs only, when the session recorded the gyro: solved after the accelerometer, in the
  // frame of its result.
  std::optional<GyroJob> gyro;
};

struct SolveOutcome {
  std::uint64_t id = 0;
  bool final = false;
  std::size_t orientations = 0;
  std::optional<calib::SolveResult> result;  // nullopt when solve threw
  std::vector<calib::KeptHoldVerdict> kept;  // one per SolveJob::kept entry
  std::string error;                         // why it threw
  double seconds = 0.0;                      // wall time of the solve
  // With SolveJob::gyro: its result (nullopt when the accelerometer failed or it threw: then
  // gyro_error says why).
  std::optional<calib::GyroSolveResult> gyro;
  std::string gyro_error;
};

// What a worker does with a job: the accelerometer (calib::solve_pooled), then the gyro in its
// frame. Never throws: errors go into the outcome. The daemon's worker runs it in its thread,
// the session tests call it directly. By value: the gyro's stream is re-timed in place.
SolveOutcome run_solve_job(SolveJob job);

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
