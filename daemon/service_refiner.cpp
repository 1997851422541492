#include "daemon/service_refiner.hpp"

#include <spdlog/spdlog.h>

namespace accelcal::daemon {

ServiceRefiner::ServiceRefiner(calib::RefineOptions options, calib::SolverOptions solver_options,
                               SessionSolver& solver, RefinerHooks hooks)
    : options_(options),
      solver_options_(std::move(solver_options)),
      solver_(solver),
      hooks_(std::move(hooks)) {
  solver_.set_result_handler([this](SolveOutcome o) { on_solved(std::move(o)); });
}

ServiceRefiner::~ServiceRefiner() {
  solver_.set_result_handler({});
}

void ServiceRefiner::configure(calib::RefineOptions options, calib::SolverOptions solver_options) {
  options_ = options;
  solver_options_ = std::move(solver_options);
}

void ServiceRefiner::on_window(const calib::HealthReport& report) {
  if (hooks_.current() == nullptr)
    return;  // nothing to refine: a session calibrates first
  const std::vector<Orientation> kept = hooks_.kept();
  if (!calib::adds_coverage(report.hold, kept, options_))
    return;
  if (const std::string error = hooks_.keep(report.hold); !error.empty()) {
    spdlog::warn("refine: could not keep the still window: {}", error);
    return;
  }
  temp_c_ = report.temp_c;
  spdlog::info(
      "refine: kept a still window at {:.1f} C ({} samples): it adds a direction or a "
      "temperature; re-solving {} holds",
      report.temp_c, report.hold.samples, kept.size() + 1);
  if (solver_.busy())
    pending_ = true;
  else
    submit();
}

void ServiceRefiner::submit() {
  SolveJob job;
  job.id = next_id_++;
  job.final = true;
  job.orientations = hooks_.kept();
  job.options = solver_options_;
  wanted_ = job.id;
  pending_ = false;
  solver_.submit(std::move(job));
}

void ServiceRefiner::discard() {
  solver_.discard();
  wanted_ = 0;
  pending_ = false;
}

void ServiceRefiner::on_solved(SolveOutcome outcome) {
  if (outcome.id != wanted_)
    return;
  wanted_ = 0;
  const Calibration* current = hooks_.current();
  if (!outcome.result) {
    spdlog::warn("refine: the solve failed: {}", outcome.error);
  } else if (current != nullptr) {
    const calib::RefineVerdict v =
        calib::judge_refinement(*outcome.result, *current, temp_c_, options_);
    if (!v.replace) {
      spdlog::info("refine: the stored calibration is kept: {}", v.why);
    } else if (const std::string error = hooks_.store(outcome.result->calibration, v.why);
               !error.empty()) {
      spdlog::warn("refine: could not store the refined calibration: {}", error);
    }
  }
  if (pending_)
    submit();
}

}  // namespace accelcal::daemon
