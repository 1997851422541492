#include "calib/model_selection.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace accelcal::calib {

FitSpec without_cross_axis(const FitSpec& spec) {
  FitSpec six = spec;
  const auto cross = [](int j) {
    return j == kNIndex[0][1] || j == kNIndex[0][2] || j == kNIndex[1][2];
  };
  six.free.erase(std::remove_if(six.free.begin(), six.free.end(), cross), six.free.end());
  return six;
}

RobustFit fit_six_terms(const std::vector<Hold>& holds, const Estimate& nine,
                        const FitSpec& six_spec, const SolverOptions& o) {
  ParamVector start = nine.theta;
  for (const int j : {kNIndex[0][1], kNIndex[0][2], kNIndex[1][2]})
    start(j) = 0.0;
  Estimate six = fit_from_starts(holds, {start}, six_spec, o);
  six.iterations += nine.iterations;
  return robust_fit(holds, std::move(six), six_spec, o);
}

namespace {

// The robust stage's objective with its weights fixed: sum over the active holds of
// Huber(r_i / sigma_i) plus the prior's squares, minimised over the free parameters by
// Gauss-Newton with Huber's IRLS weights and the exact gradient of |a| at each reading. From the
// all-holds optimum one hold less moves the minimum a little: a few steps converge it (to 1e-10),
// so the refit is exact (not a linearised downdate) and costs O(holds) per step with no ceres
// problem to build. False when it does not converge.
bool refit(ParamVector& theta, const std::vector<Hold>& holds, const std::vector<double>& sigma,
           const FitSpec& spec, double huber) {
  const auto k = static_cast<Eigen::Index>(spec.free.size());
  constexpr int kMaxSteps = 100;  // IRLS converges linearly where a residual is beyond Huber
  for (int step = 0; step < kMaxSteps; ++step) {
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(k, k);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(k);
    Eigen::VectorXd row(k);
    for (std::size_t i = 0; i < holds.size(); ++i) {
      if (!holds[i].active)
        continue;
      const Eigen::Vector3d a = corrected(theta, holds[i].q, holds[i].dt);
      const double norm = a.norm();
      if (!(norm > 0.0))
        return false;
      const double r = (norm - 1.0) / sigma[i];
      // correction_jacobian at the unnormalised a is da/dtheta at this very reading.
      const ParamVector grad =
          correction_jacobian(theta, a, holds[i].dt).transpose() * (a / (norm * sigma[i]));
      for (Eigen::Index j = 0; j < k; ++j)
        row(j) = grad(spec.free[static_cast<std::size_t>(j)]);
      const double w = std::abs(r) <= huber ? 1.0 : huber / std::abs(r);
      h.noalias() += w * row * row.transpose();
      g.noalias() += w * r * row;
    }
    if (spec.prior) {
      for (Eigen::Index j = 0; j < k; ++j) {
        const int pj = spec.free[static_cast<std::size_t>(j)];
        const double inv = spec.prior->inv_std(pj);
        h(j, j) += inv * inv;
        g(j) += inv * inv * (theta(pj) - spec.prior->mean(pj));
      }
    }
    const Eigen::VectorXd delta = h.ldlt().solve(-g);
    if (!delta.allFinite())
      return false;
    for (Eigen::Index j = 0; j < k; ++j)
      theta(spec.free[static_cast<std::size_t>(j)]) += delta(j);
    if (delta.lpNorm<Eigen::Infinity>() < 1e-10)
      return theta.allFinite();
  }
  return false;
}

}  // namespace

std::vector<int> direction_groups(const ParamVector& theta, const std::vector<Hold>& holds,
                                  double angle_deg) {
  const double cos_limit = std::cos(angle_deg * std::numbers::pi / 180.0);
  std::vector<Eigen::Vector3d> centres;
  std::vector<int> group(holds.size(), -1);
  for (std::size_t i = 0; i < holds.size(); ++i) {
    if (!holds[i].active)
      continue;
    const Eigen::Vector3d u = corrected(theta, holds[i].q, holds[i].dt).normalized();
    for (std::size_t c = 0; c < centres.size() && group[i] < 0; ++c) {
      if (centres[c].dot(u) >= cos_limit)
        group[i] = static_cast<int>(c);
    }
    if (group[i] < 0) {
      group[i] = static_cast<int>(centres.size());
      centres.push_back(u);
    }
  }
  return group;
}

LeaveOneOut leave_one_out(const std::vector<Hold>& holds, const std::vector<int>& groups,
                          const Estimate& estimate, const FitSpec& spec, const SolverOptions& o) {
  LeaveOneOut out;
  std::vector<Hold> fold = holds;
  const int n_groups = groups.empty() ? 0 : *std::max_element(groups.begin(), groups.end()) + 1;
  double ss = 0.0;
  std::size_t predicted = 0;
  for (int g = 0; g < n_groups; ++g) {
    for (std::size_t i = 0; i < fold.size(); ++i)
      fold[i].active = holds[i].active && groups[i] != g;
    ParamVector theta = estimate.theta;
    const bool solved = refit(theta, fold, estimate.sigma, spec, o.huber_sigmas);
    ++out.folds;
    double fold_ss = 0.0;
    std::size_t fold_n = 0;
    for (std::size_t i = 0; i < fold.size(); ++i) {
      if (groups[i] != g)
        continue;
      const double r = norm_residual(theta, fold[i].q, fold[i].dt);
      fold_ss += 1e6 * r * r;
      ++fold_n;
    }
    if (!solved || !std::isfinite(fold_ss)) {
      ++out.failed;
      continue;
    }
    ss += fold_ss;
    predicted += fold_n;
  }
  out.rms_mg = predicted > 0 ? std::sqrt(ss / static_cast<double>(predicted))
                             : std::numeric_limits<double>::infinity();
  return out;
}

ModelSelection choose_model(std::size_t distinct, const LeaveOneOut* six, const LeaveOneOut* nine) {
  ModelSelection m;
  if (six == nullptr || nine == nullptr) {
    m.kept = Model::kFull;
    m.reason = fmt::format(
        "{} distinct orientations, fewer than {}: the datasheet priors decide the cross-axis "
        "terms (9 terms estimated)",
        distinct, kMinDistinctForSelection);
    return m;
  }
  m.folds = nine->folds;
  m.loo_rms_mg_6 = six->rms_mg;
  m.loo_rms_mg_9 = nine->rms_mg;
  const bool nine_ok = nine->failed == 0 && std::isfinite(nine->rms_mg);
  const bool nine_better = nine_ok && nine->rms_mg <= kClearlyBetterRatio * six->rms_mg;
  m.kept = nine_better ? Model::kFull : Model::kBiasScale;
  if (nine_better) {
    m.reason = fmt::format(
        "cross-axis terms kept: leave-one-direction-out RMS of |a|-g {:.3f} mg with them, "
        "{:.3f} mg without ({} folds)",
        nine->rms_mg, six->rms_mg, nine->folds);
  } else if (!nine_ok) {
    m.reason = fmt::format(
        "cross-axis terms dropped: {} of {} leave-one-direction-out folds with them did not "
        "solve",
        nine->failed, nine->folds);
  } else {
    m.reason = fmt::format(
        "cross-axis terms dropped: leave-one-direction-out RMS of |a|-g {:.3f} mg with them is "
        "not {:.0f} % below {:.3f} mg without ({} folds)",
        nine->rms_mg, 100.0 * (1.0 - kClearlyBetterRatio), six->rms_mg, nine->folds);
  }
  return m;
}

}  // namespace accelcal::calib
