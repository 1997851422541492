#include "daemon/session_solver.hpp"

#include <exception>

namespace accelcal::daemon {

namespace {

// The gyro in the frame of the accelerometer result just solved: each hold's gravity direction
// is its mean corrected with that result (calib/gyro_calibration.hpp).
calib::GyroSolveResult solve_session_gyro(const GyroJob& g, const Calibration& acc) {
  std::vector<calib::GyroHold> holds;
  holds.reserve(g.holds.size());
  for (std::size_t i = 0; i < g.holds.size(); ++i) {
    holds.push_back(calib::make_gyro_hold(g.holds[i], acc));
    holds.back().lost_before = i < g.lost_before.size() ? g.lost_before[i] : 0;
  }
  return calib::solve_gyro(g.t_s, g.rates, holds, g.options);
}

// The chip samples on its own oscillator at a steady rate, but a sample's stamp is the time of
// the FIFO read minus its age, so it carries the read's jitter (at 20x simulated speed, or on a
// loaded board, several sample periods); integrated over a turn, a dt off by jitter scales the
// angle. A least-squares line through (sample number, stamp) over the whole session gives each
// sample its time on the chip's clock: the jitter averages out, and the period is the chip's
// true one (its oscillator is trimmed to +-1 %, which a nominal period would put into the gyro's
// scale).
void time_by_the_chips_clock(GyroJob& g) {
  const std::size_t n = g.t_s.size();
  if (n < 2 || g.sample_number.size() != n)
    return;
  const double x0 = static_cast<double>(g.sample_number.front());
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  const double t0 = g.t_s.front();
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(g.sample_number[i]) - x0;
    const double y = g.t_s[i] - t0;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double dn = static_cast<double>(n);
  const double den = dn * sxx - sx * sx;
  if (!(den > 0.0))
    return;
  const double period = (dn * sxy - sx * sy) / den;
  const double offset = (sy - period * sx) / dn;
  if (!(period > 0.0))
    return;
  for (std::size_t i = 0; i < n; ++i)
    g.t_s[i] = t0 + offset + period * (static_cast<double>(g.sample_number[i]) - x0);
}

}  // namespace

SolveOutcome run_solve_job(SolveJob job) {
  SolveOutcome outcome;
  outcome.id = job.id;
  outcome.final = job.final;
  outcome.orientations = job.orientations.size();
  try {
    calib::PooledSolve pooled = calib::solve_pooled(job.orientations, job.kept, job.options);
    outcome.result = std::move(pooled.result);
    outcome.kept = std::move(pooled.kept);
  } catch (const std::exception& e) {
    outcome.error = e.what();
  }
  if (job.gyro && outcome.result) {
    try {
      time_by_the_chips_clock(*job.gyro);
      outcome.gyro = solve_session_gyro(*job.gyro, outcome.result->calibration);
    } catch (const std::exception& e) {
      outcome.gyro_error = e.what();
    }
  } else if (job.gyro) {
    outcome.gyro_error = "no accelerometer result to solve it in";
  }
  return outcome;
}

}  // namespace accelcal::daemon
