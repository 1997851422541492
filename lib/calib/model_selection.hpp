// Model selection for Model::kAuto (docs/solver.md#model-selection): whether the data support the
// cross-axis terms. Both forms of `auto` (6 static terms: per-axis scale and offset; 9: the full
// upper-triangular N and the offset; the temperature terms as the spec has them) are fitted to
// the same accepted holds, and each group of neighbouring holds is left out in turn and the rest
// refitted exactly; the 9-term form is kept only when its RMS of |a| - g on the left-out holds
// is clearly lower.
#pragma once

#include <cstddef>
#include <vector>

#include "accelcal/calibration.hpp"
#include "calib/solve_stages.hpp"

namespace accelcal::calib {

// Distinct accepted orientations needed before the folds decide (fewer: the priors decide, all
// 9 terms are estimated as before). 9 is what the 9-term least-squares fit needs on its own.
inline constexpr std::size_t kMinDistinctForSelection = 9;
// The 9-term form must lower the leave-one-out RMS below this fraction of the 6-term form's.
inline constexpr double kClearlyBetterRatio = 0.95;

// `spec` without the cross-axis terms n01 n02 n12 (they stay at 0, their prior mean).
FitSpec without_cross_axis(const FitSpec& spec);

// The 6-term fit of the same active holds: stage 1 from `nine` with its cross-axis terms set to
// 0, then the robust stage (the holds' rejections are the 9-term fit's, so both forms are judged
// on the same holds).
RobustFit fit_six_terms(const std::vector<Hold>& holds, const Estimate& nine,
                        const FitSpec& six_spec, const SolverOptions& options);

// Holds are left out by direction: the active holds grouped greedily by corrected direction
// within kSelectionGroupDeg (at theta), so a fold also removes the neighbours of the hold it
// predicts and the comparison asks how each form extrapolates to directions it has not seen
// (docs/solver.md#model-selection). Group index per hold, -1 for an inactive one.
inline constexpr double kSelectionGroupDeg = 30.0;
std::vector<int> direction_groups(const ParamVector& theta, const std::vector<Hold>& holds,
                                  double angle_deg);

// Leave-one-group-out RMS (mg) of the norm residual of each active hold, predicted by the fit
// of the holds outside its group: per fold an exact refit of the robust stage's objective
// (Huber loss, its final weights, the prior) from `estimate`, by Gauss-Newton
// (model_selection.cpp). `failed` counts folds whose refit did not converge (left out of the
// RMS).
struct LeaveOneOut {
  double rms_mg = 0.0;
  std::size_t folds = 0;
  std::size_t failed = 0;
};
LeaveOneOut leave_one_out(const std::vector<Hold>& holds, const std::vector<int>& groups,
                          const Estimate& estimate, const FitSpec& spec,
                          const SolverOptions& options);

// The choice between the two forms and why, from their leave-one-out figures (or the distinct
// count when too few).
ModelSelection choose_model(std::size_t distinct, const LeaveOneOut* six, const LeaveOneOut* nine);

}  // namespace accelcal::calib
