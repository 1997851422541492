// A session's solve with the holds kept from earlier sessions (issue 12 item 3): the session's
// own holds are solved first; each kept hold is then checked against that solution, and only
// those still consistent with it join the final solve. A kept hold disagrees when its residual
// |a| - g under the new solution exceeds `consistency_sigmas` x its expected spread (its mean's
// noise and the new solution's predicted error at the hold's temperature, which grows away from
// the temperatures the new holds saw): the sensor may have been knocked or re-trimmed since.
// So a second session at another temperature yields the temperature model, and a knocked
// sensor's old holds do not pull the new calibration. docs/solver.md, "Kept holds".
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "accelcal/orientation.hpp"
#include "calib/solver.hpp"

namespace accelcal::calib {

struct KeptHoldVerdict {
  std::size_t index = 0;     // into the kept holds
  bool used = false;         // joined the final solve
  double residual_mg = 0.0;  // under the session's own solution
  double spread_mg = 0.0;    // what noise and the predicted error explain (1 sigma)
  std::string reason;        // why dropped; empty when used
};

struct PooledSolve {
  SolveResult result;  // from the session's holds plus the consistent kept ones
  std::vector<KeptHoldVerdict> kept;
  std::size_t kept_used = 0;
};

inline constexpr double kKeptHoldConsistencySigmas = 4.0;

// `fresh` are the session's holds, `kept` the earlier ones (readings in options.units, which
// must be g or m/s^2). With no kept holds this is solve(fresh, options).
PooledSolve solve_pooled(const std::vector<Orientation>& fresh,
                         const std::vector<Orientation>& kept, const SolverOptions& options,
                         double consistency_sigmas = kKeptHoldConsistencySigmas);

// The residual |a| - g (mg of local gravity) of a hold under `cal`, and its expected spread.
KeptHoldVerdict check_hold(const Calibration& cal, const Orientation& hold, double sigmas);

}  // namespace accelcal::calib
