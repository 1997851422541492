// Runs calib::solve in one worker thread so the loop (and with it sampling) never waits for
// Ceres. Jobs go in under a mutex (off the sample path); results come back through an eventfd
// the loop watches, and the callback runs on the loop thread.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "accelcal/orientation.hpp"
#include "calib/solver.hpp"
#include "daemon/event_loop.hpp"
#include "daemon/loop_sources.hpp"

namespace accelcal::daemon {

struct SolveJob {
  std::uint64_t id = 0;
  bool final = false;  // the session's last solve (its result may be stored)
  std::vector<Orientation> orientations;
  calib::SolverOptions options;
};

struct SolveOutcome {
  std::uint64_t id = 0;
  bool final = false;
  std::size_t orientations = 0;
  std::optional<calib::SolveResult> result;  // nullopt when solve threw
  std::string error;                         // why it threw
  double seconds = 0.0;                      // wall time of the solve
};

class SolverWorker {
 public:
  using ResultHandler = std::function<void(SolveOutcome)>;
  SolverWorker(EventLoop& loop, ResultHandler on_result);
  ~SolverWorker();  // stops after the running job; joins
  SolverWorker(const SolverWorker&) = delete;
  SolverWorker& operator=(const SolverWorker&) = delete;

  // Queues a job. A queued job not yet started is replaced (only the newest data matters).
  void submit(SolveJob job);
  // Forgets the queued job and ignores the result of the running one (session cancelled).
  void discard();
  bool busy() const;  // a job is queued or running

 private:
  void run();
  void collect();

  EventLoop& loop_;
  ResultHandler on_result_;
  EventFd wake_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<SolveJob> queued_;
  bool running_job_ = false;
  std::uint64_t discard_below_ = 0;  // results of jobs with a smaller id are dropped
  std::deque<SolveOutcome> done_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace accelcal::daemon
