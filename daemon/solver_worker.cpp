#include "daemon/solver_worker.hpp"

#include <chrono>

namespace accelcal::daemon {

SolverWorker::SolverWorker(EventLoop& loop) : loop_(loop) {
  loop_.add_fd(
      wake_.fd(), EPOLLIN,
      [this](std::uint32_t) {
        wake_.consume();
        collect();
      },
      "solver results");
  thread_ = std::thread([this] { run(); });
}

SolverWorker::~SolverWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    queued_.reset();
  }
  cv_.notify_all();
  thread_.join();
  loop_.remove_fd(wake_.fd());
}

void SolverWorker::submit(SolveJob job) {
  {
    std::lock_guard lock(mutex_);
    queued_ = std::move(job);
  }
  cv_.notify_one();
}

void SolverWorker::discard() {
  std::lock_guard lock(mutex_);
  std::uint64_t highest = discard_below_;
  if (queued_)
    highest = std::max(highest, queued_->id + 1);
  queued_.reset();
  for (const auto& d : done_)
    highest = std::max(highest, d.id + 1);
  done_.clear();
  discard_below_ = std::max(highest, discard_below_);
  // The running job's id is below the next id the session will use; the session bumps its ids
  // past everything it submitted, so results it no longer wants are recognised by id there too.
}

bool SolverWorker::busy() const {
  std::lock_guard lock(mutex_);
  return queued_.has_value() || running_job_;
}

void SolverWorker::run() {
  for (;;) {
    SolveJob job;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return stop_ || queued_.has_value(); });
      if (stop_)
        return;
      job = std::move(*queued_);
      queued_.reset();
      running_job_ = true;
    }
    const auto t0 = std::chrono::steady_clock::now();
    SolveOutcome outcome = run_solve_job(std::move(job));
    outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    {
      std::lock_guard lock(mutex_);
      running_job_ = false;
      if (outcome.id >= discard_below_)
        done_.push_back(std::move(outcome));
    }
    wake_.notify();
  }
}

void SolverWorker::collect() {
  std::deque<SolveOutcome> ready;
  {
    std::lock_guard lock(mutex_);
    ready.swap(done_);
  }
  for (auto& outcome : ready) {
    if (on_result_)
      on_result_(std::move(outcome));
  }
}

}  // namespace accelcal::daemon
