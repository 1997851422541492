// The stages of calib::solve (docs/solver.md), each a function from explicit inputs to explicit
// outputs, so a caller (the solver, model selection, a test) can run, repeat or compare them:
//
//   screen_orientations -> input_frame -> start_candidates -> fit_from_starts (stage 1)
//   -> reject_outliers (stage 2) -> robust_fit (stage 3) -> estimate_covariance
//   -> write_estimate / write_records -> gate -> next_best_guidance
//
// What is estimated lives in `Estimate` and is put into a ceres problem in one place
// (`FitPass`, solve_stages.cpp): a further parameter block (e.g. per-axis temperature
// coefficients) is a new member of Estimate, new residual terms there, and one more entry of
// FitPass::blocks; the covariance stage works over whatever blocks the pass holds.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/orientation.hpp"
#include "calib/ellipsoid_fit.hpp"
#include "calib/hold_statistics.hpp"
#include "calib/model_params.hpp"
#include "calib/next_best.hpp"
#include "calib/priors.hpp"
#include "calib/solver_options.hpp"

namespace accelcal::calib {

// Throws accelcal::Error naming the field of an invalid option.
void validate(const SolverOptions& options);

// Least number of holds (and of distinct orientations) the model needs.
std::size_t min_orientations(Model model, bool offset_prior, bool temperature = false);

// Every input orientation gets a record; the usable ones a Hold (still in input units: the
// frame is known only once they are screened). Bad ones are rejected with a reason.
struct ScreenedInput {
  std::vector<OrientationRecord> records;  // one per input orientation
  std::vector<Hold> holds;                 // the usable ones, input units
};
ScreenedInput screen_orientations(const std::vector<Orientation>& orientations);

// The nominal scale and fixed centre of the readings (model_params.hpp), from the units, the
// options and, for raw units, the ellipsoid fit of the hold means.
InputFrame input_frame(const SolverOptions& options, const std::optional<EllipsoidFit>& fit);

// What one fit estimates and how: which parameters are free and the prior (none for plain
// least squares). Fixed through the stages.
struct FitSpec {
  Model model = Model::kAuto;
  bool temperature = false;         // the drift terms are estimated
  std::vector<int> free;            // indices into theta
  std::optional<PriorTerms> prior;  // MAP prior, absent for plain least squares

  const PriorTerms* prior_or_null() const { return prior ? &*prior : nullptr; }
};
FitSpec fit_spec(Model model, const Priors& priors, bool offset_prior, bool temperature = false);

// Whether the solve estimates the temperature terms (TemperatureTerms), and the reference
// temperature T0: the sample-weighted mean temperature of the holds. Sets every hold's dt.
struct TemperatureChoice {
  bool estimate = false;
  double reference_c = 25.0;
  std::string note;  // why not, when the holds have temperatures but the terms are not estimated
};
TemperatureChoice choose_temperature(std::vector<Hold>& holds,
                                     const std::vector<Orientation>& orientations,
                                     const SolverOptions& options, bool offset_prior);

// The current estimate and what the next pass needs from the previous one.
struct Estimate {
  ParamVector theta = make_theta(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  std::vector<double> sigma;  // per hold: the noise (g) the last pass weighted its residual by
  double scatter = 1.0;       // excess-scatter factor at theta (hold_statistics.hpp)
  int iterations = 0;         // LM iterations so far
  bool converged = false;     // the last pass converged
};

// One Levenberg-Marquardt pass and the ceres problem it solved (kept for the covariance). The
// pass owns the parameter storage the problem points at.
struct FitPass {
  std::unique_ptr<ParamVector> theta;
  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
  std::vector<double*> blocks;  // parameter blocks in covariance order (theta first)
};

enum class Loss { kNone, kHuber };

// Solves from `start` with the residuals of the active holds weighted by `sigma`.
FitPass run_pass(const ParamVector& start, const std::vector<Hold>& holds,
                 const std::vector<double>& sigma, const FitSpec& spec,
                 const SolverOptions& options, Loss loss);

// Stage 1 starts: the nominal (prior mean) and the closed-form fit projected onto the model
// (for `paper`, the median norm as a common scale). Holds normalised.
std::vector<ParamVector> start_candidates(const std::vector<Hold>& holds, const InputFrame& frame,
                                          const std::optional<EllipsoidFit>& fit, Model model);

// Stage 1: plain least squares from every start (weights at the start), the lowest cost wins.
Estimate fit_from_starts(const std::vector<Hold>& holds, const std::vector<ParamVector>& starts,
                         const FitSpec& spec, const SolverOptions& options);

// Stage 2: rejects the worst hold while its externally studentised residual exceeds
// reject_sigmas (and reject_floor_mg), re-solving after each, up to a quarter of the holds and
// never below `needed` active holds. Returns the holds with `active`/`reject_reason` set and the
// estimate after the last re-solve (its scatter measured there).
struct Rejection {
  std::vector<Hold> holds;
  Estimate estimate;
};
Rejection reject_outliers(std::vector<Hold> holds, Estimate estimate, const FitSpec& spec,
                          std::size_t needed, const SolverOptions& options);

// Stage 3: the Huber fit of the active holds, re-weighted once at its own estimate. The final
// pass is returned for the covariance; `estimate.sigma` are the weights it used.
struct RobustFit {
  Estimate estimate;
  FitPass pass;
};
RobustFit robust_fit(const std::vector<Hold>& holds, Estimate estimate, const FitSpec& spec,
                     const SolverOptions& options);

// Covariance of the free parameters (tangent space) from the final pass, the condition number
// of the information matrix, and, when ceres finds the problem rank-deficient, a covariance
// regularised by a weak pseudo-prior (the next-best search still needs a finite one).
struct CovarianceEstimate {
  Eigen::MatrixXd covariance;  // |free| x |free|, internal units
  bool determined = false;     // ceres computed it: every free parameter is determined
  double condition_number = 0.0;
};
CovarianceEstimate estimate_covariance(FitPass& pass, const std::vector<Hold>& holds,
                                       const Estimate& estimate, const FitSpec& spec);

// M, b, parameter names, std, covariance (output units) and prior_dominated into `cal`.
void write_estimate(Calibration& cal, const ParamVector& theta, const Eigen::MatrixXd& covariance,
                    const InputFrame& frame, const FitSpec& spec);

// The temperature terms (c, k, T0, the span of the accepted holds' temperatures and the
// predicted error's quadratic in T - T0) into `cal.temperature`, when the spec has them.
void write_temperature(Calibration& cal, const ParamVector& theta,
                       const Eigen::MatrixXd& covariance, const InputFrame& frame,
                       const FitSpec& spec, const std::vector<Hold>& holds,
                       const std::vector<Orientation>& orientations, double reference_c);

// Per-orientation residuals and rejections, and the residual quality figures, into `cal`.
void write_records(Calibration& cal, const std::vector<Hold>& holds, const ParamVector& theta);

// Next-best pose for the covariance at theta, the next hold's noise taken as the median hold's
// per-sample variance over the median sample count (or options.next_best_samples), scaled to
// normalised units and by the excess scatter. With `reachable` (a tilt-limited carrier's cap,
// reachable_cap) the candidates are its outer band and the error lowered is the one over the
// cap.
NextBestPose next_best_guidance(const std::vector<Orientation>& orientations,
                                const std::vector<Hold>& holds, const Estimate& estimate,
                                const Eigen::MatrixXd& covariance, const InputFrame& frame,
                                const FitSpec& spec, const SolverOptions& options,
                                const ReachableCap* reachable = nullptr);

}  // namespace accelcal::calib
