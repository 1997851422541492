#include "calib/solver.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include "accelcal/error.hpp"
#include "calib/cost_functors.hpp"
#include "calib/ellipsoid_fit.hpp"
#include "calib/hold_statistics.hpp"
#include "calib/model_params.hpp"
#include "calib/next_best.hpp"
#include "calib/priors.hpp"
#include "calib/quality_gate.hpp"

namespace accelcal::calib {

namespace {

constexpr double kMpu6050CountsPerG = 16384.0;  // +-2 g full scale, datasheet

std::string format_mg(const char* fmt, double a, double b = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

void validate(const SolverOptions& o) {
  if (!(o.gravity_mps2 > 0.0) || !std::isfinite(o.gravity_mps2))
    throw Error("SolverOptions.gravity_mps2",
                "must be positive, got " + std::to_string(o.gravity_mps2));
  if (!(o.counts_per_g >= 0.0) || !std::isfinite(o.counts_per_g))
    throw Error("SolverOptions.counts_per_g",
                "must be >= 0 (0 = infer), got " + std::to_string(o.counts_per_g));
  if (!(o.huber_sigmas > 0.0) || !(o.reject_sigmas > 0.0))
    throw Error("SolverOptions.huber_sigmas/reject_sigmas", "must be positive");
  if (!(o.min_scale < o.max_scale))
    throw Error("SolverOptions.min_scale/max_scale", "min_scale must be below max_scale");
  validate(o.priors);
}

std::size_t min_orientations(Model model, bool offset_prior) {
  switch (model) {
    case Model::kPaper:
      return 3;
    case Model::kBiasScale:
      return 6;
    case Model::kFull:
      return 9;
    case Model::kAuto:
      return offset_prior ? 3 : 4;  // without a known zero, 4 holds fix the centre
  }
  return 9;
}

// Keeps only what the model estimates: the rest at identity / zero.
ParamVector project(const ParamVector& theta, Model model) {
  const auto free = free_parameters(model);
  ParamVector nominal = make_theta(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  for (int j = 0; j < kNumParams; ++j) {
    if (free[static_cast<std::size_t>(j)])
      nominal(j) = theta(j);
  }
  return nominal;
}

struct Pass {
  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
};

enum class Loss { kNone, kHuber };

Pass run_pass(ParamVector& theta, const std::vector<Hold>& holds, const std::vector<double>& sigma,
              const PriorTerms& prior, bool use_prior, Model model, const SolverOptions& o,
              Loss loss) {
  Pass pass;
  pass.problem = std::make_unique<ceres::Problem>();
  double* x = theta.data();
  for (std::size_t i = 0; i < holds.size(); ++i) {
    if (!holds[i].active)
      continue;
    ceres::LossFunction* rho =
        loss == Loss::kHuber ? new ceres::HuberLoss(o.huber_sigmas) : nullptr;
    pass.problem->AddResidualBlock(NormResidual::create(holds[i].q, sigma[i]), rho, x);
  }
  if (use_prior)
    pass.problem->AddResidualBlock(PriorResidual::create(prior.mean, prior.inv_std), nullptr, x);
  std::vector<int> fixed;
  const auto free = free_parameters(model);
  for (int j = 0; j < kNumParams; ++j) {
    if (!free[static_cast<std::size_t>(j)])
      fixed.push_back(j);
  }
  if (!fixed.empty())
    pass.problem->SetManifold(x, new ceres::SubsetManifold(kNumParams, fixed));

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solve(so, pass.problem.get(), &pass.summary);
  return pass;
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

SolveResult solve(const std::vector<Orientation>& orientations, const SolverOptions& o) {
  validate(o);
  SolveResult result;
  Calibration& cal = result.calibration;
  cal.model = o.model;
  cal.input_units = o.units;
  cal.gravity_mps2 = o.gravity_mps2;
  cal.created_utc = utc_now_iso8601();

  // Screen the input: every orientation gets a record, bad ones a reason.
  std::vector<Hold> holds;
  for (std::size_t i = 0; i < orientations.size(); ++i) {
    const Orientation& in = orientations[i];
    OrientationRecord rec;
    rec.mean = in.mean;
    rec.variance = in.variance;
    rec.samples = in.samples;
    rec.segments = in.segments;
    rec.temp_c = in.temp_c;
    if (!in.mean.allFinite())
      rec.reject_reason = "mean is not finite";
    else if (in.samples == 0)
      rec.reject_reason = "no samples";
    else if (!in.variance.allFinite() || (in.variance.array() < 0.0).any())
      rec.reject_reason = "variance is negative or not finite";
    rec.rejected = !rec.reject_reason.empty();
    cal.orientations.push_back(rec);
    if (!rec.rejected) {
      Hold h;
      h.input_index = i;
      h.q = in.mean;                    // normalised below, once the frame is known
      h.mean_var = in.mean_variance();  // idem
      holds.push_back(h);
    }
  }

  // The frame: nominal scale and fixed centre of the readings.
  std::vector<Eigen::Vector3d> means;
  for (const auto& h : holds)
    means.push_back(h.q);
  const std::optional<EllipsoidFit> fit = fit_ellipsoid(means);
  const bool raw = o.units == InputUnits::kRaw;
  const bool offset_prior = !raw;
  const std::size_t needed = min_orientations(o.model, offset_prior);
  InputFrame frame;
  frame.gravity_mps2 = o.gravity_mps2;
  switch (o.units) {
    case InputUnits::kG:
      frame.kappa = 1.0;
      break;
    case InputUnits::kMps2:
      frame.kappa = 1.0 / o.gravity_mps2;
      break;
    case InputUnits::kCounts:
      frame.kappa = 1.0 / (o.counts_per_g > 0.0 ? o.counts_per_g : kMpu6050CountsPerG);
      break;
    case InputUnits::kRaw:
      if (o.counts_per_g > 0.0)
        frame.kappa = 1.0 / o.counts_per_g;
      else if (fit)
        frame.kappa = fit->matrix.diagonal().mean();
      break;
  }
  if (raw && fit && o.model != Model::kPaper)
    frame.center = fit->center;

  GateInputs gate;
  gate.min_orientations = needed;
  gate.orientations = holds.size();
  if (holds.size() < needed || (raw && !fit)) {
    result.reason = holds.size() < needed
                        ? too_few_reason(holds.size(), needed, o.model)
                        : "raw units: the orientations do not fit an ellipsoid (need >= 4 "
                          "distinct, non-coplanar orientations)";
    cal.matrix = frame.matrix(make_theta(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()));
    cal.bias = frame.center;
    return result;
  }
  for (auto& h : holds) {
    h.q = frame.normalise(h.q);
    h.mean_var *= frame.kappa * frame.kappa;
  }

  const PriorTerms prior = datasheet_prior(o.priors, offset_prior);
  const bool use_prior = o.model == Model::kAuto && prior.any();
  const std::vector<int> free = free_indices(o.model);

  // Initial values: the nominal (the prior mean) and the closed-form fit, whichever fits better.
  std::vector<ParamVector> starts{make_theta(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero())};
  if (o.model == Model::kPaper) {
    std::vector<double> norms;
    for (const auto& h : holds)
      norms.push_back(h.q.norm());
    std::nth_element(norms.begin(), norms.begin() + static_cast<std::ptrdiff_t>(norms.size() / 2),
                     norms.end());
    starts.push_back(
        make_theta(Eigen::Matrix3d::Identity() / norms[norms.size() / 2], Eigen::Vector3d::Zero()));
  } else if (fit) {
    const Eigen::Matrix3d n0 = fit->matrix / frame.kappa;
    const Eigen::Vector3d b0 = frame.kappa * (fit->center - frame.center);
    starts.push_back(project(make_theta(n0, b0), o.model));
  }
  // Stage 1: plain least squares from every start, keeping the lowest cost. Least squares
  // spreads a bad hold's error over the others, where the studentised residuals below expose it
  // (a robust loss here would let a high-leverage bad hold bend the fit onto itself).
  ParamVector theta = starts.front();
  std::vector<double> sigma(holds.size());
  int iterations = 0;
  {
    double best_cost = std::numeric_limits<double>::infinity();
    for (const auto& s : starts) {
      ParamVector x = s;
      for (std::size_t i = 0; i < holds.size(); ++i)
        sigma[i] = residual_sigma(x, holds[i]);
      const Pass p = run_pass(x, holds, sigma, prior, use_prior, o.model, o, Loss::kNone);
      iterations += static_cast<int>(p.summary.iterations.size());
      if (p.summary.final_cost < best_cost) {
        best_cost = p.summary.final_cost;
        theta = x;
      }
    }
  }
  std::vector<double> residual(holds.size());
  std::vector<double> studentised(holds.size());
  std::size_t active = holds.size();
  // Residuals, noise, studentised residuals and excess scatter at theta.
  auto measure = [&]() {
    HoldStatistics st = measure_holds(theta, holds, free, use_prior ? &prior : nullptr);
    residual = st.residual;
    studentised = st.studentised;
    return st.scatter;
  };
  auto solve_with = [&](double scale, Loss loss) {
    for (std::size_t i = 0; i < holds.size(); ++i)
      sigma[i] = residual_sigma(theta, holds[i]) * scale;
    Pass p = run_pass(theta, holds, sigma, prior, use_prior, o.model, o, loss);
    iterations += static_cast<int>(p.summary.iterations.size());
    return p;
  };

  // Stage 2: reject the worst hold while its studentised residual exceeds reject_sigmas (and
  // reject_floor_mg), re-solving after each; enough holds for the model always remain.
  const std::size_t max_rejections = std::max<std::size_t>(1, holds.size() / 4);
  double scale = measure();
  for (std::size_t rejections = 0; rejections < max_rejections && active > needed; ++rejections) {
    std::optional<std::size_t> worst;
    double worst_t = o.reject_sigmas;
    for (std::size_t i = 0; i < holds.size(); ++i) {
      const double t = std::abs(studentised[i]);
      if (holds[i].active && t > worst_t && 1000.0 * std::abs(residual[i]) > o.reject_floor_mg) {
        worst_t = t;
        worst = i;
      }
    }
    if (!worst)
      break;
    holds[*worst].active = false;
    holds[*worst].reject_reason = format_mg("residual %.2f mg is %.1f sigma of its noise",
                                            1000.0 * residual[*worst], worst_t) +
                                  format_mg(" (limit %.1f)", o.reject_sigmas);
    --active;
    solve_with(scale, Loss::kNone);
    scale = measure();
  }
  // Stage 3: the robust (Huber) fit of what remains, re-weighted at its own estimate. The final
  // pass gives the covariance (its problem holds &theta).
  solve_with(scale, Loss::kHuber);
  scale = measure();
  Pass pass = solve_with(scale, Loss::kHuber);
  const double sigma_scale = scale;
  const bool converged = pass.summary.termination_type == ceres::CONVERGENCE;

  // Covariance of the free parameters (tangent space of the subset manifold).
  const auto k = static_cast<Eigen::Index>(free.size());
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(k, k);
  bool cov_ok = false;
  {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = 0;
    co.min_reciprocal_condition_number = 1e-12;
    co.apply_loss_function = true;
    co.num_threads = 1;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks{{theta.data(), theta.data()}};
    if (covariance.Compute(blocks, pass.problem.get())) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(k, k);
      cov_ok = covariance.GetCovarianceBlockInTangentSpace(theta.data(), theta.data(), c.data());
      cov = c;
    }
  }
  // Information matrix (for conditioning, and a regularised covariance when ceres finds the
  // problem rank-deficient: the next-best search still needs a finite one).
  const Eigen::MatrixXd info =
      information_matrix(theta, holds, sigma, free, use_prior ? &prior : nullptr);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(info);
  const double lmin = std::max(eig.eigenvalues().minCoeff(), 0.0);
  const double lmax = eig.eigenvalues().maxCoeff();
  cal.quality.condition_number =
      lmin > 0.0 ? std::sqrt(lmax / lmin) : std::numeric_limits<double>::infinity();
  if (!cov_ok || !cov.allFinite()) {
    cov_ok = false;
    // A weak pseudo-prior of one unit (100 % scale, 1 g offset) per parameter.
    cov = (info + Eigen::MatrixXd::Identity(k, k)).inverse();
  }

  // Output in input units.
  cal.matrix = frame.matrix(theta);
  cal.bias = o.model == Model::kPaper ? Eigen::Vector3d::Zero() : frame.bias(theta);
  const ParamVector out_scale = frame.output_scale();
  cal.parameter_names.clear();
  cal.parameter_std.resize(k);
  cal.covariance.resize(k, k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const int pi = free[static_cast<std::size_t>(i)];
    cal.parameter_names.emplace_back(kParamNames[static_cast<std::size_t>(pi)]);
    for (Eigen::Index j = 0; j < k; ++j)
      cal.covariance(i, j) =
          cov(i, j) * out_scale(pi) * out_scale(free[static_cast<std::size_t>(j)]);
    cal.parameter_std(i) = std::sqrt(cal.covariance(i, i));
    if (use_prior && prior.has(pi) && std::sqrt(cov(i, i)) / prior.std(pi) > 0.5)
      cal.prior_dominated.emplace_back(kParamNames[static_cast<std::size_t>(pi)]);
  }

  // Quality and per-orientation records.
  double ss = 0.0;
  double worst_mg = 0.0;
  for (std::size_t i = 0; i < holds.size(); ++i) {
    const double mg = 1000.0 * norm_residual(theta, holds[i].q);
    OrientationRecord& rec = cal.orientations[holds[i].input_index];
    rec.residual_mg = mg;
    rec.rejected = !holds[i].active;
    rec.reject_reason = holds[i].reject_reason;
    if (holds[i].active) {
      ss += mg * mg;
      worst_mg = std::max(worst_mg, std::abs(mg));
    }
  }
  cal.quality.converged = converged;
  cal.quality.iterations = iterations;
  cal.quality.orientations = count_distinct(theta, holds, o.distinct_angle_deg);
  cal.quality.residual_rms_mg = std::sqrt(ss / static_cast<double>(active));
  cal.quality.residual_max_mg = worst_mg;
  cal.quality.predicted_rms_error_mg = predicted_rms_error_mg(theta, free, cov);

  gate.converged = converged;
  gate.covariance_ok = cov_ok;
  gate.orientations = cal.quality.orientations;
  gate.residual_rms_mg = cal.quality.residual_rms_mg;
  gate.relative_scale = n_matrix(theta).diagonal();
  result.reason = gate_reason(gate, o);
  result.accepted = result.reason.empty();

  // Next-best pose: the median hold's noise, scaled like the data.
  if (o.next_best_candidates > 0) {
    std::vector<double> var[3];
    std::vector<double> samples;
    for (const auto& h : holds) {
      const auto& rec = orientations[h.input_index];
      for (int a = 0; a < 3; ++a)
        var[a].push_back(rec.variance(a) * frame.kappa * frame.kappa);
      samples.push_back(static_cast<double>(rec.samples));
    }
    auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    const double n_next = o.next_best_samples > 0.0 ? o.next_best_samples : median(samples);
    Eigen::Matrix3d noise = Eigen::Matrix3d::Zero();
    for (int a = 0; a < 3; ++a)
      noise(a, a) = std::max(median(var[a]) / n_next, kMinResidualSigma * kMinResidualSigma) *
                    sigma_scale * sigma_scale;
    const NextBestPose nb = next_best_orientation(theta, free, cov, noise, o.next_best_candidates);
    result.next_best_direction = nb.direction;
    result.next_best_predicted_mg = nb.predicted_rms_mg;
  }
  return result;
}

}  // namespace accelcal::calib
