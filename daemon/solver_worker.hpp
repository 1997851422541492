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

#include "daemon/event_loop.hpp"
#include "daemon/loop_sources.hpp"
#include "daemon/session_solver.hpp"

namespace accelcal::daemon {

class SolverWorker final : public SessionSolver {
 public:
  explicit SolverWorker(EventLoop& loop);
  ~SolverWorker() override;  // stops after the running job; joins
  SolverWorker(const SolverWorker&) = delete;
  SolverWorker& operator=(const SolverWorker&) = delete;

  // SessionSolver
  void set_result_handler(ResultHandler handler) override { on_result_ = std::move(handler); }
  void submit(SolveJob job) override;
  void discard() override;
  bool busy() const override;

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
