#include "calib/solve_stages.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "accelcal/error.hpp"
#include "calib/cost_functors.hpp"
#include "calib/lm_options.hpp"

namespace accelcal::calib {

namespace {

constexpr double kMpu6050CountsPerG = 16384.0;  // +-2 g full scale, datasheet

std::string format_mg(const char* fmt, double a, double b = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

ParamVector nominal_theta() {
  return make_theta(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
}

// Keeps only what the model estimates (without drift): the rest at identity / zero.
ParamVector project(const ParamVector& theta, Model model) {
  const auto free = free_parameters(model, false);
  ParamVector nominal = nominal_theta();
  for (int j = 0; j < kNumParams; ++j) {
    if (free[static_cast<std::size_t>(j)])
      nominal(j) = theta(j);
  }
  return nominal;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Each hold's own noise at theta, scaled by `scale` (the excess scatter).
std::vector<double> hold_sigmas(const ParamVector& theta, const std::vector<Hold>& holds,
                                double scale) {
  std::vector<double> sigma(holds.size());
  for (std::size_t i = 0; i < holds.size(); ++i)
    sigma[i] = residual_sigma(theta, holds[i]) * scale;
  return sigma;
}

// One weighted pass from the estimate, re-weighted at it by its scatter.
void resolve(Estimate& e, const std::vector<Hold>& holds, const FitSpec& spec,
             const SolverOptions& o, Loss loss, FitPass* keep = nullptr) {
  e.sigma = hold_sigmas(e.theta, holds, e.scatter);
  FitPass p = run_pass(e.theta, holds, e.sigma, spec, o, loss);
  e.iterations += static_cast<int>(p.summary.iterations.size());
  e.converged = p.summary.termination_type == ceres::CONVERGENCE;
  e.theta = *p.theta;
  if (keep)
    *keep = std::move(p);
}

}  // namespace

void validate(const SolverOptions& o) {
  if (!(o.gravity_mps2 > 0.0) || !std::isfinite(o.gravity_mps2))
    throw Error("SolverOptions.gravity_mps2",
                "must be positive, got " + std::to_string(o.gravity_mps2));
  if (!(o.counts_per_g >= 0.0) || !std::isfinite(o.counts_per_g))
    throw Error("SolverOptions.counts_per_g",
                "must be >= 0 (0 = infer), got " + std::to_string(o.counts_per_g));
  if (!(o.huber_sigmas > 0.0) || !(o.reject_sigmas > 0.0))
    throw Error("SolverOptions.huber_sigmas/reject_sigmas", "must be positive");
  if (!(o.min_temperature_span_c >= 0.0) || !std::isfinite(o.min_temperature_span_c))
    throw Error("SolverOptions.min_temperature_span_c",
                "must be >= 0, got " + std::to_string(o.min_temperature_span_c));
  if (!(o.reachable_tilt_deg >= 0.0 && o.reachable_tilt_deg <= 180.0))
    throw Error("SolverOptions.reachable_tilt_deg",
                "must be in [0, 180] degrees (0: every direction), got " +
                    std::to_string(o.reachable_tilt_deg));
  if (!o.reachable_up.allFinite())
    throw Error("SolverOptions.reachable_up", "must be finite");
  if (!(o.min_useful_gain >= 0.0 && o.min_useful_gain < 1.0))
    throw Error("SolverOptions.min_useful_gain",
                "must be in [0, 1), got " + std::to_string(o.min_useful_gain));
  if (!(o.min_scale < o.max_scale))
    throw Error("SolverOptions.min_scale/max_scale", "min_scale must be below max_scale");
  validate(o.priors);
}

std::size_t min_orientations(Model model, bool offset_prior, bool temperature) {
  switch (model) {
    case Model::kPaper:
      return 3;
    case Model::kBiasScale:
      return temperature ? 12 : 6;
    case Model::kFull:
      return temperature ? 15 : 9;
    case Model::kAuto:
      return offset_prior ? 3 : 4;  // without a known zero, 4 holds fix the centre
  }
  return 9;
}

ScreenedInput screen_orientations(const std::vector<Orientation>& orientations) {
  ScreenedInput out;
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
    out.records.push_back(rec);
    if (!rec.rejected) {
      Hold h;
      h.input_index = i;
      h.q = in.mean;
      h.mean_var = in.mean_variance();
      out.holds.push_back(h);
    }
  }
  return out;
}

InputFrame input_frame(const SolverOptions& o, const std::optional<EllipsoidFit>& fit) {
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
  if (o.units == InputUnits::kRaw && fit && o.model != Model::kPaper)
    frame.center = fit->center;
  return frame;
}

FitSpec fit_spec(Model model, const Priors& priors, bool offset_prior, bool temperature) {
  FitSpec spec;
  spec.model = model;
  spec.temperature = temperature && model != Model::kPaper;
  spec.free = free_indices(model, spec.temperature);
  const PriorTerms prior = datasheet_prior(priors, offset_prior);
  if (model == Model::kAuto && prior.any())
    spec.prior = prior;
  return spec;
}

TemperatureChoice choose_temperature(std::vector<Hold>& holds,
                                     const std::vector<Orientation>& orientations,
                                     const SolverOptions& o, bool offset_prior) {
  TemperatureChoice c;
  double weighted = 0.0, weight = 0.0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  bool all = !holds.empty();
  for (const Hold& h : holds) {
    const Orientation& in = orientations[h.input_index];
    if (!std::isfinite(in.temp_c)) {
      all = false;
      continue;
    }
    weighted += in.temp_c * static_cast<double>(in.samples);
    weight += static_cast<double>(in.samples);
    lo = std::min(lo, in.temp_c);
    hi = std::max(hi, in.temp_c);
  }
  if (!all || o.temperature == TemperatureTerms::kOff || o.model == Model::kPaper) {
    if (weight > 0.0 && o.temperature != TemperatureTerms::kOff)
      c.note = all ? "the paper model has no temperature terms"
                   : "some orientations have no temperature: temperature terms not estimated";
    return c;
  }
  c.reference_c = weighted / weight;
  if (o.model == Model::kFull || o.model == Model::kBiasScale) {
    // Plain least squares: the drift must be seen, and the extra terms need more holds.
    if (hi - lo < o.min_temperature_span_c) {
      c.note = format_mg(
          "the temperatures span %.1f C, below %.1f C: temperature terms not "
          "estimated without priors (model auto estimates them)",
          hi - lo, o.min_temperature_span_c);
      return c;
    }
    if (holds.size() < min_orientations(o.model, offset_prior, true)) {
      c.note = "too few orientations for the temperature terms without priors";
      return c;
    }
  }
  c.estimate = true;
  for (Hold& h : holds)
    h.dt = orientations[h.input_index].temp_c - c.reference_c;
  return c;
}

FitPass run_pass(const ParamVector& start, const std::vector<Hold>& holds,
                 const std::vector<double>& sigma, const FitSpec& spec, const SolverOptions& o,
                 Loss loss) {
  FitPass pass;
  pass.theta = std::make_unique<ParamVector>(start);
  pass.problem = std::make_unique<ceres::Problem>();
  double* x = pass.theta->data();
  pass.blocks = {x};
  for (std::size_t i = 0; i < holds.size(); ++i) {
    if (!holds[i].active)
      continue;
    ceres::LossFunction* rho =
        loss == Loss::kHuber ? new ceres::HuberLoss(o.huber_sigmas) : nullptr;
    pass.problem->AddResidualBlock(NormResidual::create(holds[i].q, holds[i].dt, sigma[i]), rho, x);
  }
  if (spec.prior)
    pass.problem->AddResidualBlock(PriorResidual::create(spec.prior->mean, spec.prior->inv_std),
                                   nullptr, x);
  std::vector<int> fixed;
  for (int j = 0; j < kNumParams; ++j) {
    if (std::find(spec.free.begin(), spec.free.end(), j) == spec.free.end())
      fixed.push_back(j);
  }
  if (!fixed.empty())
    pass.problem->SetManifold(x, new ceres::SubsetManifold(kNumParams, fixed));

  const ceres::Solver::Options so = levenberg_marquardt_options(o.max_iterations);
  ceres::Solve(so, pass.problem.get(), &pass.summary);
  return pass;
}

std::vector<ParamVector> start_candidates(const std::vector<Hold>& holds, const InputFrame& frame,
                                          const std::optional<EllipsoidFit>& fit, Model model) {
  std::vector<ParamVector> starts{nominal_theta()};
  if (model == Model::kPaper) {
    std::vector<double> norms;
    for (const auto& h : holds)
      norms.push_back(h.q.norm());
    starts.push_back(
        make_theta(Eigen::Matrix3d::Identity() / median(norms), Eigen::Vector3d::Zero()));
  } else if (fit) {
    const Eigen::Matrix3d n0 = fit->matrix / frame.kappa;
    const Eigen::Vector3d b0 = frame.kappa * (fit->center - frame.center);
    starts.push_back(project(make_theta(n0, b0), model));
  }
  return starts;
}

Estimate fit_from_starts(const std::vector<Hold>& holds, const std::vector<ParamVector>& starts,
                         const FitSpec& spec, const SolverOptions& o) {
  // Least squares spreads a bad hold's error over the others, where the studentised residuals
  // of stage 2 expose it (a robust loss here would let a high-leverage bad hold bend the fit
  // onto itself).
  Estimate best;
  best.theta = starts.front();
  double best_cost = std::numeric_limits<double>::infinity();
  int iterations = 0;
  for (const auto& s : starts) {
    const std::vector<double> sigma = hold_sigmas(s, holds, 1.0);
    const FitPass p = run_pass(s, holds, sigma, spec, o, Loss::kNone);
    iterations += static_cast<int>(p.summary.iterations.size());
    if (p.summary.final_cost < best_cost) {
      best_cost = p.summary.final_cost;
      best.theta = *p.theta;
      best.sigma = sigma;
      best.converged = p.summary.termination_type == ceres::CONVERGENCE;
    }
  }
  best.iterations = iterations;
  best.scatter = measure_holds(best.theta, holds, spec.free, spec.prior_or_null()).scatter;
  return best;
}

Rejection reject_outliers(std::vector<Hold> holds, Estimate estimate, const FitSpec& spec,
                          std::size_t needed, const SolverOptions& o) {
  std::size_t active = static_cast<std::size_t>(
      std::count_if(holds.begin(), holds.end(), [](const Hold& h) { return h.active; }));
  const std::size_t max_rejections = std::max<std::size_t>(1, holds.size() / 4);
  HoldStatistics st = measure_holds(estimate.theta, holds, spec.free, spec.prior_or_null());
  for (std::size_t rejections = 0; rejections < max_rejections && active > needed; ++rejections) {
    std::optional<std::size_t> worst;
    double worst_t = o.reject_sigmas;
    for (std::size_t i = 0; i < holds.size(); ++i) {
      const double t = std::abs(st.studentised[i]);
      if (holds[i].active && t > worst_t && 1000.0 * std::abs(st.residual[i]) > o.reject_floor_mg) {
        worst_t = t;
        worst = i;
      }
    }
    if (!worst)
      break;
    holds[*worst].active = false;
    holds[*worst].reject_reason = format_mg("residual %.2f mg is %.1f sigma of its noise",
                                            1000.0 * st.residual[*worst], worst_t) +
                                  format_mg(" (limit %.1f)", o.reject_sigmas);
    --active;
    resolve(estimate, holds, spec, o, Loss::kNone);
    st = measure_holds(estimate.theta, holds, spec.free, spec.prior_or_null());
    estimate.scatter = st.scatter;
  }
  return {std::move(holds), std::move(estimate)};
}

RobustFit robust_fit(const std::vector<Hold>& holds, Estimate estimate, const FitSpec& spec,
                     const SolverOptions& o) {
  resolve(estimate, holds, spec, o, Loss::kHuber);
  estimate.scatter = measure_holds(estimate.theta, holds, spec.free, spec.prior_or_null()).scatter;
  RobustFit out;
  resolve(estimate, holds, spec, o, Loss::kHuber, &out.pass);
  out.estimate = std::move(estimate);
  return out;
}

CovarianceEstimate estimate_covariance(FitPass& pass, const std::vector<Hold>& holds,
                                       const Estimate& estimate, const FitSpec& spec) {
  // Tangent-space sizes of the blocks, in order: the covariance is one matrix over all of them.
  std::vector<Eigen::Index> sizes;
  for (double* b : pass.blocks)
    sizes.push_back(pass.problem->ParameterBlockTangentSize(b));
  Eigen::Index k = 0;
  for (auto s : sizes)
    k += s;
  CovarianceEstimate out;
  out.covariance = Eigen::MatrixXd::Zero(k, k);
  {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = 0;
    co.min_reciprocal_condition_number = 1e-12;
    co.apply_loss_function = true;
    co.num_threads = 1;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (std::size_t i = 0; i < pass.blocks.size(); ++i) {
      for (std::size_t j = i; j < pass.blocks.size(); ++j)
        pairs.emplace_back(pass.blocks[i], pass.blocks[j]);
    }
    if (covariance.Compute(pairs, pass.problem.get())) {
      out.determined = true;
      Eigen::Index oi = 0;
      for (std::size_t i = 0; i < pass.blocks.size(); ++i) {
        Eigen::Index oj = oi;
        for (std::size_t j = i; j < pass.blocks.size(); ++j) {
          Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(sizes[i],
                                                                                   sizes[j]);
          out.determined = out.determined && covariance.GetCovarianceBlockInTangentSpace(
                                                 pass.blocks[i], pass.blocks[j], c.data());
          out.covariance.block(oi, oj, sizes[i], sizes[j]) = c;
          out.covariance.block(oj, oi, sizes[j], sizes[i]) = c.transpose();
          oj += sizes[j];
        }
        oi += sizes[i];
      }
    }
  }
  const Eigen::MatrixXd info =
      information_matrix(estimate.theta, holds, estimate.sigma, spec.free, spec.prior_or_null());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(info);
  const double lmin = std::max(eig.eigenvalues().minCoeff(), 0.0);
  const double lmax = eig.eigenvalues().maxCoeff();
  out.condition_number =
      lmin > 0.0 ? std::sqrt(lmax / lmin) : std::numeric_limits<double>::infinity();
  if (!out.determined || !out.covariance.allFinite()) {
    out.determined = false;
    // A weak pseudo-prior of one unit (100 % scale, 1 g offset) per parameter.
    out.covariance = (info + Eigen::MatrixXd::Identity(info.rows(), info.cols())).inverse();
  }
  return out;
}

void write_estimate(Calibration& cal, const ParamVector& theta, const Eigen::MatrixXd& cov,
                    const InputFrame& frame, const FitSpec& spec) {
  cal.matrix = frame.matrix(theta);
  cal.bias = spec.model == Model::kPaper ? Eigen::Vector3d::Zero() : frame.bias(theta);
  const ParamVector out_scale = frame.output_scale();
  const auto& free = spec.free;
  const auto k = static_cast<Eigen::Index>(free.size());
  cal.parameter_names.clear();
  cal.prior_dominated.clear();
  cal.parameter_std.resize(k);
  cal.covariance.resize(k, k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const int pi = free[static_cast<std::size_t>(i)];
    cal.parameter_names.emplace_back(kParamNames[static_cast<std::size_t>(pi)]);
    for (Eigen::Index j = 0; j < k; ++j)
      cal.covariance(i, j) =
          cov(i, j) * out_scale(pi) * out_scale(free[static_cast<std::size_t>(j)]);
    cal.parameter_std(i) = std::sqrt(cal.covariance(i, i));
    if (spec.prior && spec.prior->has(pi) && std::sqrt(cov(i, i)) / spec.prior->std(pi) > 0.5)
      cal.prior_dominated.emplace_back(kParamNames[static_cast<std::size_t>(pi)]);
  }
}

void write_temperature(Calibration& cal, const ParamVector& theta, const Eigen::MatrixXd& cov,
                       const InputFrame& frame, const FitSpec& spec, const std::vector<Hold>& holds,
                       const std::vector<Orientation>& orientations, double reference_c) {
  if (!spec.temperature) {
    cal.temperature.reset();
    return;
  }
  TemperatureModel t;
  t.reference_c = reference_c;
  t.bias_per_c = frame.bias_per_c(theta);
  t.scale_per_c = k_vector(theta);
  for (const Hold& h : holds) {
    if (!h.active)
      continue;
    const double temp = orientations[h.input_index].temp_c;
    t.min_seen_c = std::isfinite(t.min_seen_c) ? std::min(t.min_seen_c, temp) : temp;
    t.max_seen_c = std::isfinite(t.max_seen_c) ? std::max(t.max_seen_c, temp) : temp;
  }
  const std::array<double, 3> e = predicted_mse_mg2(theta, spec.free, cov);
  if (std::all_of(e.begin(), e.end(), [](double v) { return std::isfinite(v); }))
    t.predicted_mse_mg2 = e;
  cal.temperature = t;
}

void write_records(Calibration& cal, const std::vector<Hold>& holds, const ParamVector& theta) {
  double ss = 0.0;
  double worst_mg = 0.0;
  std::size_t active = 0;
  for (const Hold& h : holds) {
    const double mg = 1000.0 * norm_residual(theta, h.q, h.dt);
    OrientationRecord& rec = cal.orientations[h.input_index];
    rec.residual_mg = mg;
    rec.rejected = !h.active;
    rec.reject_reason = h.reject_reason;
    if (h.active) {
      ss += mg * mg;
      worst_mg = std::max(worst_mg, std::abs(mg));
      ++active;
    }
  }
  cal.quality.residual_rms_mg = std::sqrt(ss / static_cast<double>(active));
  cal.quality.residual_max_mg = worst_mg;
}

NextBestPose next_best_guidance(const std::vector<Orientation>& orientations,
                                const std::vector<Hold>& holds, const Estimate& estimate,
                                const Eigen::MatrixXd& covariance, const InputFrame& frame,
                                const FitSpec& spec, const SolverOptions& o,
                                const ReachableCap* reachable) {
  std::vector<double> var[3];
  std::vector<double> samples;
  for (const auto& h : holds) {
    const auto& rec = orientations[h.input_index];
    for (int a = 0; a < 3; ++a)
      var[a].push_back(rec.variance(a) * frame.kappa * frame.kappa);
    samples.push_back(static_cast<double>(rec.samples));
  }
  const double n_next = o.next_best_samples > 0.0 ? o.next_best_samples : median(samples);
  Eigen::Matrix3d noise = Eigen::Matrix3d::Zero();
  for (int a = 0; a < 3; ++a)
    noise(a, a) = std::max(median(var[a]) / n_next, kMinResidualSigma * kMinResidualSigma) *
                  estimate.scatter * estimate.scatter;
  if (reachable)
    return next_best_orientation(
        estimate.theta, spec.free, covariance, noise, reachable->candidates,
        error_weight_over(estimate.theta, spec.free, reachable->directions));
  return next_best_orientation(estimate.theta, spec.free, covariance, noise,
                               o.next_best_candidates);
}

}  // namespace accelcal::calib
