#include "calib/hold_statistics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace accelcal::calib {

double norm_residual(const ParamVector& theta, const Eigen::Vector3d& q, double dt) {
  return corrected(theta, q, dt).norm() - 1.0;
}

double residual_sigma(const ParamVector& theta, const Hold& h) {
  const Eigen::Matrix3d n = scaled_n(theta, h.dt);
  const Eigen::Vector3d a = corrected(theta, h.q, h.dt);
  const double norm = a.norm();
  if (!(norm > 0.0))
    return kMinResidualSigma;
  const Eigen::Vector3d nu = n.transpose() * (a / norm);
  const double var = (nu.array().square() * h.mean_var.array()).sum();
  return std::max(std::sqrt(var), kMinResidualSigma);
}

namespace {
// Gradient of hold i's residual over the free parameters, divided by sigma.
Eigen::VectorXd weighted_row(const ParamVector& theta, const Hold& h, double sigma,
                             const std::vector<int>& free) {
  const Eigen::Vector3d d = corrected(theta, h.q, h.dt);
  const ParamVector grad = norm_residual_gradient(theta, d.normalized(), h.dt);
  Eigen::VectorXd row(static_cast<Eigen::Index>(free.size()));
  for (std::size_t j = 0; j < free.size(); ++j)
    row(static_cast<Eigen::Index>(j)) = grad(free[j]) / sigma;
  return row;
}

void add_prior(Eigen::MatrixXd& info, const std::vector<int>& free, const PriorTerms* prior) {
  if (!prior)
    return;
  for (std::size_t j = 0; j < free.size(); ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    info(jj, jj) += std::pow(prior->inv_std(free[j]), 2);
  }
}
}  // namespace

Eigen::MatrixXd information_matrix(const ParamVector& theta, const std::vector<Hold>& holds,
                                   const std::vector<double>& sigma, const std::vector<int>& free,
                                   const PriorTerms* prior) {
  const auto k = static_cast<Eigen::Index>(free.size());
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(k, k);
  for (std::size_t i = 0; i < holds.size(); ++i) {
    if (!holds[i].active)
      continue;
    const Eigen::VectorXd row = weighted_row(theta, holds[i], sigma[i], free);
    info += row * row.transpose();
  }
  add_prior(info, free, prior);
  return info;
}

HoldStatistics measure_holds(const ParamVector& theta, const std::vector<Hold>& holds,
                             const std::vector<int>& free, const PriorTerms* prior) {
  const std::size_t n = holds.size();
  const auto k = static_cast<Eigen::Index>(free.size());
  HoldStatistics st;
  st.residual.resize(n);
  st.sigma.resize(n);
  st.studentised.assign(n, 0.0);
  std::vector<Eigen::VectorXd> rows(n);
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(k, k);
  std::size_t active = 0;
  for (std::size_t i = 0; i < n; ++i) {
    st.residual[i] = norm_residual(theta, holds[i].q, holds[i].dt);
    st.sigma[i] = residual_sigma(theta, holds[i]);
    rows[i] = weighted_row(theta, holds[i], st.sigma[i], free);
    if (holds[i].active) {
      info += rows[i] * rows[i].transpose();
      ++active;
    }
  }
  add_prior(info, free, prior);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(info + 1e-12 * Eigen::MatrixXd::Identity(k, k));

  // Externally studentised: each hold is judged against the scatter of the others,
  // s_(i)^2 = (RSS - e_i^2 / (1 - h_i)) / (dof - 1), so one bad hold cannot inflate its own
  // yardstick (exact for a linear model, a close linearisation here).
  const double dof = static_cast<double>(active) - static_cast<double>(free.size());
  std::vector<double> h(n, 0.0);
  double rss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!holds[i].active)
      continue;
    h[i] = rows[i].dot(ldlt.solve(rows[i]));
    rss += std::pow(st.residual[i] / st.sigma[i], 2);
  }
  for (std::size_t i = 0; i < n; ++i) {
    // A hold the fit passes through (h ~ 1) cannot be tested against the others.
    if (!holds[i].active || h[i] > 0.98)
      continue;
    const double e2 = std::pow(st.residual[i] / st.sigma[i], 2) / (1.0 - h[i]);
    const double s2 = dof >= 2.0 ? std::max(1.0, (rss - e2) / (dof - 1.0)) : 1.0;
    st.studentised[i] = st.residual[i] / (st.sigma[i] * std::sqrt((1.0 - h[i]) * s2));
  }
  // Excess scatter only when the residuals exceed their noise significantly (RSS / dof more
  // than three of its standard deviations above 1), so clean data keep their own noise.
  if (dof >= 3.0) {
    const double reduced = rss / dof;
    if (reduced > 1.0 + 3.0 * std::sqrt(2.0 / dof))
      st.scatter = std::sqrt(reduced);
  }
  return st;
}

std::size_t count_distinct(const ParamVector& theta, const std::vector<Hold>& holds,
                           double angle_deg) {
  const double cos_limit = std::cos(angle_deg * std::numbers::pi / 180.0);
  std::vector<Eigen::Vector3d> centres;
  for (const auto& h : holds) {
    if (!h.active)
      continue;
    const Eigen::Vector3d u = corrected(theta, h.q, h.dt).normalized();
    const bool known = std::any_of(centres.begin(), centres.end(),
                                   [&](const Eigen::Vector3d& c) { return c.dot(u) >= cos_limit; });
    if (!known)
      centres.push_back(u);
  }
  return centres.size();
}

}  // namespace accelcal::calib
